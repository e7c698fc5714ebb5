//! URDF import: the serial chain of a URDF from a base link to a tip link, as a
//! [`RobotDescription`] whose MDH rows reproduce it exactly.
//!
//! Parsed with `urdf-rs` (openrr). The chain's movable joints — `revolute`, `continuous`,
//! `prismatic` — become the description's joints, in order; its `fixed` joints are folded away:
//! the links they attach are rigid parts of the body before them (mass, COM and inertia combined
//! exactly, as Pinocchio's URDF parser does). Links hanging off a chain link by fixed joints only
//! (sensors, flanges) are part of that body too; a side branch with a movable joint, the links
//! before the first movable joint (the base, fixed to the world) and everything past the tip are
//! not part of the robot. The tip link's frame becomes the tool frame.
//!
//! The MDH frames are built from the axis lines at `q = 0` ([`frames`]): every link's pose, and
//! so the dynamics, are the URDF's to rounding. The base link's frame is the MDH base frame. When
//! the first axis does not meet the base x axis at a right angle (one MDH row cannot reach it:
//! an arm whose first axis is off the base z axis), two massless `fixed` rows are put first that
//! place it exactly. A `<limit>` with `lower < upper` gives `limits`, a positive
//! `effort` gives `effort_limit`, `<dynamics>` gives `damping` (viscous) and `friction`
//! (Coulomb); `floating`, `planar` and `spherical` joints and `mimic` joints on the chain are
//! refused.

mod frames;
mod limits;
pub use limits::{MAX_URDF_BYTES, MAX_URDF_DEPTH};

use crate::description::{Control, JointDescription, JointType, RobotDescription, ToolDescription};
use crate::error::SpecError;
use aaria_dynamics::glam::{DMat3, DVec3};
use frames::{EPS, Frame, Line, closest, frame_on, row_between};
use std::collections::HashMap;
use urdf_rs::{Joint, JointType as UrdfJoint, Link};

/// The serial chain of the URDF `text` from link `base` (default: the root) to link `tip`
/// (default: the end of the chain with the most movable joints, when that end is unambiguous) as
/// a robot description (module docs). Errors name the URDF element at fault.
pub fn from_urdf(text: &str, base: Option<&str>, tip: Option<&str>) -> Result<RobotDescription, SpecError> {
    limits::check_size_and_depth(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| SpecError::invalid("urdf", e.to_string()))?;
    let tree = Tree::new(&robot)?;
    let base = match base {
        Some(name) => tree.link(name, "base")?.name.as_str(),
        None => tree.root()?,
    };
    let tip = match tip {
        Some(name) => tree.link(name, "tip")?.name.as_str(),
        None => tree.default_tip(base)?,
    };
    let path = tree.path(base, tip)?;
    let poses = tree.poses(base);
    let movable: Vec<&Joint> = path.iter().copied().filter(|j| is_movable(j)).collect();
    if movable.is_empty() {
        return Err(SpecError::invalid("urdf", format!("no movable joint between links {base:?} and {tip:?}")));
    }
    for j in &path {
        check_joint(j)?;
    }
    let lines = movable.iter().map(|j| axis_line(j, &poses)).collect::<Result<Vec<_>, _>>()?;
    let tip_frame = poses[tip];
    let chain = mdh_frames(&movable, &lines, &tip_frame)?;
    let bodies = tree.bodies(&path, tip);
    let mut joints: Vec<JointDescription> = chain.base.iter().map(fixed_row).collect();
    for (((j, row), frame), links) in movable.iter().zip(&chain.rows).zip(&chain.frames).zip(&bodies) {
        joints.push(joint_description(j, row, &lumped(links, &poses, frame)));
    }
    let t = chain.tool;
    let tool = Some(ToolDescription { alpha: t.alpha, a: t.a, theta: t.theta, d: t.d });
    Ok(RobotDescription { gravity: [0.0, 0.0, -9.81], joints, tool, payload: None })
}

fn is_movable(j: &Joint) -> bool {
    matches!(j.joint_type, UrdfJoint::Revolute | UrdfJoint::Continuous | UrdfJoint::Prismatic)
}

fn joint_path(j: &Joint) -> String {
    format!("urdf.joint[{:?}]", j.name)
}

/// Refuses the joints the description cannot hold.
fn check_joint(j: &Joint) -> Result<(), SpecError> {
    if matches!(j.joint_type, UrdfJoint::Floating | UrdfJoint::Planar | UrdfJoint::Spherical) {
        let reason = format!(
            "{:?} joints are not supported (serial chains of revolute, prismatic and fixed joints)",
            j.joint_type
        );
        return Err(SpecError::invalid(joint_path(j), reason.to_lowercase()));
    }
    if j.mimic.is_some() {
        return Err(SpecError::invalid(joint_path(j), "mimic joints are not supported"));
    }
    Ok(())
}

/// URDF's `rpy`: `Rz(yaw)·Ry(pitch)·Rx(roll)`.
fn rpy(r: &[f64; 3]) -> DMat3 {
    DMat3::from_rotation_z(r[2]) * DMat3::from_rotation_y(r[1]) * DMat3::from_rotation_x(r[0])
}

fn origin(pose: &urdf_rs::Pose) -> Frame {
    Frame { rot: rpy(&pose.rpy.0), origin: DVec3::from_array(pose.xyz.0) }
}

/// The axis of movable joint `j` at q = 0, base coordinates.
fn axis_line(j: &Joint, poses: &HashMap<&str, Frame>) -> Result<Line, SpecError> {
    let frame = poses[j.child.link.as_str()];
    let axis = DVec3::from_array(j.axis.xyz.0);
    if !(axis.is_finite() && axis.length() > EPS) {
        return Err(SpecError::invalid(joint_path(j), "axis must be a finite non-zero vector"));
    }
    Ok(Line { point: frame.origin, dir: (frame.rot * axis).normalize() })
}

/// The MDH view of a chain: the fixed rows that place the first axis (none when one row from the
/// base frame reaches it), the frames `F_1 … F_n` on the axes, their rows, and the tool row.
struct MdhChain {
    base: Vec<frames::Row>,
    frames: Vec<Frame>,
    rows: Vec<frames::Row>,
    tool: frames::Row,
}

/// Frames on the axes `lines` (of the joints `movable`) and the tool row to `tip`.
fn mdh_frames(movable: &[&Joint], lines: &[Line], tip: &Frame) -> Result<MdhChain, SpecError> {
    let lines = &snapped_lines(lines);
    let tip = &snapped_tip(tip, lines[lines.len() - 1].dir);
    let tip_line = Line { point: tip.origin, dir: tip.rot.z_axis };
    // The first normal's foot: the point of the first axis nearest the base x axis.
    let (first, x0) = (lines[0], Line { point: DVec3::ZERO, dir: DVec3::X });
    let foot = match first.dir.cross(x0.dir).length() > EPS {
        true => first.point + first.dir * closest(&first, &x0).0,
        false => first.point,
    };
    let (mut prev, mut foot, mut base) = (Frame::IDENTITY, foot, Vec::new());
    let second = lines.get(1).unwrap_or(&tip_line);
    if row_between(&prev, &frame_on(&first, second, foot, DVec3::X).0).is_err() {
        let (rows, placed) = frames::base_rows(&first);
        (prev, foot, base) = (placed, placed.origin, rows.to_vec());
    }
    let (mut rows, mut out) = (Vec::new(), Vec::new());
    for (k, line) in lines.iter().enumerate() {
        let next = lines.get(k + 1).unwrap_or(&tip_line);
        let (frame, next_foot) = frame_on(line, next, foot, prev.rot.x_axis);
        let row = row_between(&prev, &frame)
            .map_err(|e| SpecError::invalid(joint_path(movable[k]), format!("not reachable by an MDH row: {}", e.0)))?;
        rows.push(row);
        out.push(frame);
        (prev, foot) = (frame, next_foot);
    }
    let tool = row_between(&prev, tip).map_err(|e| SpecError::invalid("urdf.tip", e.0))?;
    let values = rows.iter().chain(&base).chain([&tool]).flat_map(|r| [r.alpha, r.a, r.theta, r.d]);
    if !values.into_iter().all(f64::is_finite) {
        return Err(SpecError::invalid("urdf", "the joint axes give no finite MDH rows (degenerate geometry)"));
    }
    Ok(MdhChain { base, frames: out, rows, tool })
}

/// The axes with each one made exactly parallel to the one before when it nearly is
/// ([`frames::PARALLEL_RAD`]), and to the base z axis for the first.
fn snapped_lines(lines: &[Line]) -> Vec<Line> {
    let mut out: Vec<Line> = Vec::with_capacity(lines.len());
    for line in lines {
        let reference = out.last().map_or(DVec3::Z, |l| l.dir);
        out.push(Line { point: line.point, dir: frames::snapped(line.dir, reference) });
    }
    out
}

/// The tip frame turned by at most [`frames::PARALLEL_RAD`] so that its z axis is exactly
/// parallel to the last axis when it nearly is.
fn snapped_tip(tip: &Frame, last: DVec3) -> Frame {
    let z = frames::snapped(tip.rot.z_axis, last);
    if z == tip.rot.z_axis {
        return *tip;
    }
    // x kept as near as it can be, perpendicular to the new z.
    let x = (tip.rot.x_axis - z * tip.rot.x_axis.dot(z)).normalize();
    Frame { rot: DMat3::from_cols(x, z.cross(x), z), origin: tip.origin }
}

/// A massless fixed joint of `row` (placing the first axis).
fn fixed_row(row: &frames::Row) -> JointDescription {
    JointDescription {
        kind: JointType::Fixed,
        control: Control::Torque,
        alpha: row.alpha,
        a: row.a,
        theta: row.theta,
        d: row.d,
        mass: Some(0.0),
        com: Some([0.0; 3]),
        inertia: Some([[0.0; 3]; 3]),
        link: None,
        damping: 0.0,
        friction: 0.0,
        effort_limit: None,
        limits: None,
    }
}

/// Mass, COM and inertia about the COM of `links` together, in `frame`'s coordinates.
struct Lumped {
    mass: f64,
    com: DVec3,
    inertia: DMat3,
}

fn lumped(links: &[&Link], poses: &HashMap<&str, Frame>, frame: &Frame) -> Lumped {
    let parts: Vec<(f64, DVec3, DMat3)> = links
        .iter()
        .map(|l| {
            let pose = poses[l.name.as_str()].compose(&origin(&l.inertial.origin));
            let i = &l.inertial.inertia;
            let local = DMat3::from_cols_array(&[i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz]);
            (l.inertial.mass.value, pose.origin, pose.rot * local * pose.rot.transpose())
        })
        .collect();
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let com = match mass > 0.0 {
        true => parts.iter().map(|p| p.1 * p.0).sum::<DVec3>() / mass,
        false => frame.origin,
    };
    let inertia = parts.iter().fold(DMat3::ZERO, |acc, (m, c, i)| {
        let r = *c - com;
        acc + *i + (DMat3::IDENTITY * r.length_squared() - outer(r, r)) * *m
    });
    let rt = frame.rot.transpose();
    Lumped { mass, com: frame.local_point(com), inertia: rt * inertia * frame.rot }
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

fn joint_description(j: &Joint, row: &frames::Row, body: &Lumped) -> JointDescription {
    let kind = if j.joint_type == UrdfJoint::Prismatic { JointType::Prismatic } else { JointType::Revolute };
    let limited = j.joint_type != UrdfJoint::Continuous && j.limit.lower < j.limit.upper;
    let dynamics = j.dynamics.as_ref();
    let symmetric = |m: DMat3| {
        let s = (m + m.transpose()) * 0.5;
        [s.row(0).to_array(), s.row(1).to_array(), s.row(2).to_array()]
    };
    JointDescription {
        kind,
        control: Control::Torque,
        alpha: row.alpha,
        a: row.a,
        theta: row.theta,
        d: row.d,
        mass: Some(body.mass),
        com: Some(body.com.to_array()),
        inertia: Some(symmetric(body.inertia)),
        link: None,
        damping: dynamics.map_or(0.0, |d| d.damping),
        friction: dynamics.map_or(0.0, |d| d.friction),
        effort_limit: (j.limit.effort > 0.0).then_some(j.limit.effort),
        limits: limited.then_some([j.limit.lower, j.limit.upper]),
    }
}

mod tree;
use tree::Tree;
