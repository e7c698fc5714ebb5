//! A robot as MJCF (MuJoCo) and URDF (ROS, Pinocchio, Isaac): the same bodies, masses, COMs,
//! inertias, joint axes and types, damping, friction, limits, effort limits and gravity.
//!
//! Both are written from the dynamics [`Model`], so they describe exactly what Aaria simulates:
//! body `i` is `link{i+1}` with its frame at joint `i`'s frame (`q = 0`), its joint `joint{i+1}`
//! about (or along) that frame's z axis; the payload is merged into the body that carries the
//! tool (as the model has it), and the tool frame is a `tool` site (MJCF) or a massless `tool`
//! link on a fixed joint (URDF). Numbers are written in the shortest form that reads back to the
//! same `f64`. Not exported: motion control (every movable joint gets a torque motor), the IMUs.

use aaria_dynamics::glam::{DMat3, DQuat, DVec3};
use aaria_dynamics::{BodyInertia, JointKind, Model, Transform};
use std::fmt::Write;

/// Position limits written to URDF where Aaria has none (URDF requires them on prismatic joints).
const UNLIMITED: f64 = 1e9;

/// A number in the shortest text that reads back to the same `f64`, with an exponent only for
/// very small or large magnitudes.
struct Num(f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x == 0.0 || (1e-4..1e9).contains(&x.abs()) { write!(f, "{x}") } else { write!(f, "{x:e}") }
    }
}

fn vec3(v: DVec3) -> String {
    format!("{} {} {}", Num(v.x), Num(v.y), Num(v.z))
}

/// `w x y z` of a rotation matrix (MuJoCo's order).
fn quat(r: &DMat3) -> String {
    let q = DQuat::from_mat3(r).normalize();
    format!("{} {} {} {}", Num(q.w), Num(q.x), Num(q.y), Num(q.z))
}

/// URDF's roll-pitch-yaw of `r = Rz(yaw)·Ry(pitch)·Rx(roll)`, exact also at pitch = ±π/2.
fn rpy(r: &DMat3) -> DVec3 {
    let m = |row: usize, col: usize| r.col(col)[row];
    let cos_pitch = m(0, 0).hypot(m(1, 0));
    let pitch = (-m(2, 0)).atan2(cos_pitch);
    if cos_pitch > 1e-9 {
        DVec3::new(m(2, 1).atan2(m(2, 2)), pitch, m(1, 0).atan2(m(0, 0)))
    } else {
        DVec3::new((-m(1, 2)).atan2(m(1, 1)), pitch, 0.0)
    }
}

fn name(body: usize) -> String {
    format!("link{}", body + 1)
}

fn is_movable(kind: JointKind) -> bool {
    kind != JointKind::Fixed
}

/// The robot as an MJCF document; `timestep` (s) and MuJoCo's RK4 integrator in `<option>`.
pub fn to_mjcf(model: &Model, timestep: f64) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "<mujoco model=\"aaria\">");
    let _ = writeln!(out, "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"false\"/>");
    let _ = writeln!(
        out,
        "  <option timestep=\"{}\" gravity=\"{}\" integrator=\"RK4\"/>",
        Num(timestep),
        vec3(model.gravity())
    );
    let _ = writeln!(out, "  <worldbody>");
    for root in (0..model.n_bodies()).filter(|&i| model.joints()[i].parent.is_none()) {
        write_mjcf_body(model, root, 4, &mut out);
    }
    let _ = writeln!(out, "  </worldbody>\n  <actuator>");
    for (i, joint) in model.joints().iter().enumerate().filter(|(_, j)| is_movable(j.kind)) {
        let limit = joint.effort_limit;
        let range = if limit.is_finite() {
            format!(" ctrllimited=\"true\" ctrlrange=\"{} {}\"", Num(-limit), Num(limit))
        } else {
            " ctrllimited=\"false\"".to_string()
        };
        let _ = writeln!(out, "    <motor name=\"motor{}\" joint=\"joint{}\" gear=\"1\"{range}/>", i + 1, i + 1);
    }
    let _ = writeln!(out, "  </actuator>\n</mujoco>");
    out
}

fn write_mjcf_body(model: &Model, body: usize, indent: usize, out: &mut String) {
    let pad = " ".repeat(indent);
    let joint = &model.joints()[body];
    let p = &joint.placement;
    let _ = writeln!(out, "{pad}<body name=\"{}\" pos=\"{}\" quat=\"{}\">", name(body), vec3(p.trans), quat(&p.rot));
    if is_movable(joint.kind) {
        let kind = if joint.kind == JointKind::Revolute { "hinge" } else { "slide" };
        let [lo, hi] = joint.limits;
        let range = if lo.is_finite() || hi.is_finite() {
            format!(" limited=\"true\" range=\"{} {}\"", Num(lo.max(-UNLIMITED)), Num(hi.min(UNLIMITED)))
        } else {
            " limited=\"false\"".to_string()
        };
        let _ = writeln!(
            out,
            "{pad}  <joint name=\"joint{}\" type=\"{kind}\" axis=\"0 0 1\" damping=\"{}\" frictionloss=\"{}\"{range}/>",
            body + 1,
            Num(joint.damping),
            Num(joint.friction)
        );
    }
    let inertia = model.body_inertia(body);
    if inertia.mass > 0.0 {
        let _ = writeln!(
            out,
            "{pad}  <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{}\"/>",
            vec3(inertia.com),
            Num(inertia.mass),
            full_inertia(inertia)
        );
    }
    let children: Vec<usize> = (0..model.n_bodies()).filter(|&c| model.joints()[c].parent == Some(body)).collect();
    // A visual capsule from the frame to each child's (or the tool's) origin; no contacts, no mass.
    let tool = model.tool();
    let ends = children
        .iter()
        .map(|&c| model.joints()[c].placement.trans)
        .chain((tool.body == body).then_some(tool.placement.trans));
    for end in ends.filter(|e| e.length() > 1e-9) {
        let _ = writeln!(
            out,
            "{pad}  <geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"0.02\" contype=\"0\" conaffinity=\"0\" group=\"1\"/>",
            vec3(end)
        );
    }
    if tool.body == body {
        let _ = writeln!(
            out,
            "{pad}  <site name=\"tool\" pos=\"{}\" quat=\"{}\"/>",
            vec3(tool.placement.trans),
            quat(&tool.placement.rot)
        );
    }
    for child in children {
        write_mjcf_body(model, child, indent + 2, out);
    }
    let _ = writeln!(out, "{pad}</body>");
}

/// `[ixx, iyy, izz, ixy, ixz, iyz]` about the COM, in the body's axes.
fn inertia_entries(b: &BodyInertia) -> [Num; 6] {
    let i = |r: usize, c: usize| Num(b.inertia.col(c)[r]);
    [i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2)]
}

/// `ixx iyy izz ixy ixz iyz` (MJCF's `fullinertia`).
fn full_inertia(b: &BodyInertia) -> String {
    let [xx, yy, zz, xy, xz, yz] = inertia_entries(b);
    format!("{xx} {yy} {zz} {xy} {xz} {yz}")
}

/// The robot as a URDF document: a massless `base` link, `link1…` and a `tool` link.
pub fn to_urdf(model: &Model) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>");
    let g = model.gravity();
    let _ = writeln!(out, "<!-- gravity (m/s², world frame = base): {} -->", vec3(g));
    let _ = writeln!(out, "<robot name=\"aaria\">\n  <link name=\"base\"/>");
    for body in 0..model.n_bodies() {
        write_urdf_link(model, body, &mut out);
    }
    let tool = model.tool();
    let _ = writeln!(out, "  <link name=\"tool\"/>");
    write_origin_joint(&mut out, "tool_joint", "fixed", &name(tool.body), "tool", &tool.placement, "");
    let _ = writeln!(out, "</robot>");
    out
}

fn write_urdf_link(model: &Model, body: usize, out: &mut String) {
    let inertia = model.body_inertia(body);
    let [xx, yy, zz, xy, xz, yz] = inertia_entries(inertia);
    let _ = writeln!(out, "  <link name=\"{}\">", name(body));
    if inertia.mass > 0.0 {
        let _ = writeln!(
            out,
            "    <inertial>\n      <origin xyz=\"{}\" rpy=\"0 0 0\"/>\n      <mass value=\"{}\"/>\n      <inertia ixx=\"{xx}\" ixy=\"{xy}\" ixz=\"{xz}\" iyy=\"{yy}\" iyz=\"{yz}\" izz=\"{zz}\"/>\n    </inertial>",
            vec3(inertia.com),
            Num(inertia.mass),
        );
    }
    let _ = writeln!(out, "  </link>");
    let joint = &model.joints()[body];
    let parent = joint.parent.map_or("base".to_string(), name);
    let [lo, hi] = joint.limits;
    let effort = Num(if joint.effort_limit.is_finite() { joint.effort_limit } else { UNLIMITED });
    let velocity = Num(UNLIMITED);
    let (kind, limit) = match joint.kind {
        JointKind::Fixed => ("fixed", String::new()),
        JointKind::Revolute if !(lo.is_finite() || hi.is_finite()) => {
            ("continuous", format!("\n    <limit effort=\"{effort}\" velocity=\"{velocity}\"/>"))
        }
        kind => (
            if kind == JointKind::Revolute { "revolute" } else { "prismatic" },
            format!(
                "\n    <limit effort=\"{effort}\" velocity=\"{velocity}\" lower=\"{}\" upper=\"{}\"/>",
                Num(lo.max(-UNLIMITED)),
                Num(hi.min(UNLIMITED))
            ),
        ),
    };
    let extra = if joint.kind == JointKind::Fixed {
        String::new()
    } else {
        format!(
            "\n    <axis xyz=\"0 0 1\"/>{limit}\n    <dynamics damping=\"{}\" friction=\"{}\"/>",
            joint.damping, joint.friction
        )
    };
    write_origin_joint(out, &format!("joint{}", body + 1), kind, &parent, &name(body), &joint.placement, &extra);
}

fn write_origin_joint(
    out: &mut String,
    joint: &str,
    kind: &str,
    parent: &str,
    child: &str,
    at: &Transform,
    extra: &str,
) {
    let _ = writeln!(
        out,
        "  <joint name=\"{joint}\" type=\"{kind}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    <origin xyz=\"{}\" rpy=\"{}\"/>{extra}\n  </joint>",
        vec3(at.trans),
        vec3(rpy(&at.rot))
    );
}

#[cfg(test)]
mod tests {
    use super::rpy;
    use aaria_dynamics::glam::DMat3;

    #[test]
    fn rpy_gives_the_rotation_back_also_at_gimbal_lock() {
        for (roll, pitch, yaw) in [
            (0.3, -1.1, 2.0),
            (1.2, std::f64::consts::FRAC_PI_2, 0.0),
            (-0.4, -std::f64::consts::FRAC_PI_2, 0.0),
            (3.0, 0.2, -3.0),
        ] {
            let r = DMat3::from_rotation_z(yaw) * DMat3::from_rotation_y(pitch) * DMat3::from_rotation_x(roll);
            let a = rpy(&r);
            let back = DMat3::from_rotation_z(a.z) * DMat3::from_rotation_y(a.y) * DMat3::from_rotation_x(a.x);
            assert!((back - r).to_cols_array().iter().all(|d| d.abs() < 1e-12), "{roll} {pitch} {yaw}: {a:?}");
        }
    }
}
