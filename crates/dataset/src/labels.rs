//! The float labels of an episode: the sampled DH table and the bodies' inertial properties.

use super::layout::LabelLayout;
use aaria_dynamics::{JointKind, Model};
use aaria_robot::RobotDescription;

/// Writes the float labels of `robot` (see [`LabelLayout::new`]) into `floats`; the IMU
/// positions are written by the caller. Per-joint arrays are indexed by joint row.
pub(super) fn write_float_labels(robot: &RobotDescription, model: &Model, labels: &LabelLayout, floats: &mut [f64]) {
    let mut put = |name: &str, k: usize, v: f64| floats[labels.get(name).offset + k] = v;
    for (k, (jd, joint)) in robot.joints.iter().zip(model.joints()).enumerate() {
        let next_a = robot.joints.get(k + 1).map_or(robot.tool.map_or(0.0, |t| t.a), |j| j.a);
        let body = &joint.body;
        put("alpha", k, jd.alpha);
        put("a", k, jd.a);
        put("theta", k, jd.theta);
        put("d", k, jd.d);
        put("length", k, next_a.abs());
        put("mass", k, body.mass);
        for i in 0..3 {
            put("com", 3 * k + i, body.com[i]);
            for j in 0..3 {
                // Row-major, as the robot JSON writes inertia.
                put("inertia", 9 * k + 3 * i + j, body.inertia.col(j)[i]);
            }
        }
        let axis_inertia = match joint.kind {
            JointKind::Revolute => body.inertia.z_axis.z + body.mass * (body.com.x.powi(2) + body.com.y.powi(2)),
            _ => body.mass,
        };
        put("axis_inertia", k, axis_inertia);
        put("density", k, jd.link.map_or(0.0, |l| l.density));
        put("damping", k, jd.damping);
        put("friction", k, jd.friction);
    }
    let tool = robot.tool.unwrap_or_default();
    for (i, v) in [tool.alpha, tool.a, tool.theta, tool.d].into_iter().enumerate() {
        put("tool", i, v);
    }
    let payload = robot.payload;
    put("payload_mass", 0, payload.map_or(0.0, |p| p.mass));
    for i in 0..3 {
        put("payload_com", i, payload.map_or(0.0, |p| p.com[i]));
        put("gravity", i, robot.gravity[i]);
    }
}
