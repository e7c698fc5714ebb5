//! Sensors on a robot: the bodies' motion handed to the IMU crate, and the default mounts.

use crate::description::RobotDescription;
use crate::error::SpecError;
use aaria_dynamics::glam::{DMat3, DVec3};
use aaria_dynamics::{Data, DynamicsError, Model, forward_accelerations};
use aaria_imu::{BodyMotion, LinkBox, Mount, ideal_reading, mounts_at_distances, mounts_at_fractions};

/// Cross-section assumed for a link given by explicit inertia (no geometry), m.
pub const DEFAULT_SECTION: f64 = 0.04;

/// Where the default sensors go along each link.
#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// At these fractions of the link length (the thesis: 0.1, 0.4, 0.6, 0.9). The layout then
    /// scales with the link, which gives its length away to a learner.
    Fractions(Vec<f64>),
    /// At these distances from the joint, m, whatever the link length.
    Distances(Vec<f64>),
}

/// World-frame motion of body `i`, read from `data` after [`forward_accelerations`].
pub fn body_motion(data: &Data, i: usize) -> BodyMotion {
    let x = data.world_m_body[i];
    let (v, a) = (data.v[i], data.a[i]);
    BodyMotion {
        rotation: x.rot,
        origin: x.trans,
        angular_velocity: x.rot * v.ang,
        angular_acceleration: x.rot * a.ang,
        origin_acceleration: x.rot * a.classical_linear_acceleration(v),
    }
}

/// The rod of body `i` as a box for sensor placement: along ±x of the joint frame over the next
/// row's `a` (or the tool's). `None` when the body has no rod.
pub fn link_box(robot: &RobotDescription, i: usize) -> Option<LinkBox> {
    let next_a = robot.joints.get(i + 1).map_or(robot.tool.map_or(0.0, |t| t.a), |j| j.a);
    if next_a.abs() < 1e-12 {
        return None;
    }
    let (width, height) = robot.joints[i].link.map_or((DEFAULT_SECTION, DEFAULT_SECTION), |l| (l.width, l.height));
    let mut link = LinkBox::along_x(next_a.abs(), width, height);
    if next_a < 0.0 {
        link.rotation = DMat3::from_rotation_z(std::f64::consts::PI);
    }
    Some(link)
}

/// Mounts on every body that has a rod, placed by `placement`, each with a seeded misalignment
/// of 1σ `misalignment_sigma` rad.
pub fn default_mounts(
    robot: &RobotDescription,
    placement: &Placement,
    misalignment_sigma: f64,
    seed: u64,
) -> Result<Vec<Mount>, SpecError> {
    let mut mounts = Vec::new();
    for i in 0..robot.joints.len() {
        let Some(link) = link_box(robot, i) else { continue };
        let placed = match placement {
            Placement::Fractions(f) => mounts_at_fractions(i, &link, f, misalignment_sigma, seed),
            Placement::Distances(d) => mounts_at_distances(i, &link, d, misalignment_sigma, seed),
        };
        mounts.extend(
            placed.map_err(|e| SpecError::invalid(format!("joints[{i}].mounts.{}", e.field()), e.to_string()))?,
        );
    }
    mounts.shrink_to_fit(); // kept per env: no spare capacity
    Ok(mounts)
}

/// Ideal readings of `mounts` at the state `(q, qd, qdd)`: angular rate (rad/s) and specific force
/// (m/s²) in each sensor frame, written row by row into `rate` and `force` (each `3·mounts.len()`).
pub fn ideal_readings(
    model: &Model,
    data: &mut Data,
    state: [&[f64]; 3],
    mounts: &[Mount],
    rate: &mut [f64],
    force: &mut [f64],
) -> Result<(), DynamicsError> {
    let mut rows = rate.chunks_exact_mut(3).zip(force.chunks_exact_mut(3));
    each_ideal_reading(model, data, state, mounts, |_, w, a| {
        if let Some((r, f)) = rows.next() {
            w.write_to_slice(r);
            a.write_to_slice(f);
        }
    })
}

/// Ideal readings of `mounts` at the state `(q, qd, qdd)`, handed one at a time to
/// `reading(k, rate, specific_force)` for mount `k` (rad/s and m/s², sensor frame), without
/// keeping them.
pub fn each_ideal_reading(
    model: &Model,
    data: &mut Data,
    state: [&[f64]; 3],
    mounts: &[Mount],
    mut reading: impl FnMut(usize, DVec3, DVec3),
) -> Result<(), DynamicsError> {
    let [q, qd, qdd] = state;
    forward_accelerations(model, data, q, qd, qdd)?;
    let gravity: DVec3 = model.gravity();
    for (k, m) in mounts.iter().enumerate() {
        let (w, a) = ideal_reading(&body_motion(data, m.body), m, gravity);
        reading(k, w, a);
    }
    Ok(())
}
