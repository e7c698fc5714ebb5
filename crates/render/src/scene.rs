//! What a picture of a robot holds, in world coordinates: the thesis's links (blue), joints
//! (green: cylinders for revolute, blocks for prismatic), tool (red), base, floor grid, and on
//! demand the MDH frames and the IMUs.

use aaria_dynamics::glam::DVec3;
use aaria_dynamics::{Data, JointKind, Model};
use aaria_imu::Mount;
use aaria_robot::RobotDescription;

/// Colours, sRGB.
pub mod colour {
    /// Links.
    pub const LINK: [u8; 3] = [40, 90, 220];
    /// Joints.
    pub const JOINT: [u8; 3] = [30, 170, 60];
    /// The tool (and payload).
    pub const TOOL: [u8; 3] = [220, 30, 30];
    /// The base and the offset to the first joint.
    pub const BASE: [u8; 3] = [110, 110, 120];
    /// IMUs.
    pub const IMU: [u8; 3] = [245, 160, 20];
    /// Frame axes x, y, z.
    pub const AXES: [[u8; 3]; 3] = [[230, 40, 40], [40, 180, 40], [40, 80, 240]];
    /// Floor grid.
    pub const GRID: [u8; 3] = [200, 200, 205];
    /// Background.
    pub const BACKGROUND: [u8; 3] = [245, 245, 248];
}

/// How a segment ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cap {
    /// Round (rods, cylinders seen from the side).
    Round,
    /// Square (blocks).
    Square,
}

/// One thing to draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A thick segment from `a` to `b` of `width` m.
    Segment {
        /// Start, world frame, m.
        a: DVec3,
        /// End, world frame, m.
        b: DVec3,
        /// Thickness, m (0: one pixel).
        width: f64,
        /// Colour.
        colour: [u8; 3],
        /// End caps.
        cap: Cap,
    },
    /// A ball of `radius` m at `centre`.
    Ball {
        /// World frame, m.
        centre: DVec3,
        /// m.
        radius: f64,
        /// Colour.
        colour: [u8; 3],
    },
}

/// What to draw besides the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Extras {
    /// The MDH frame of every joint (x red, y green, z blue).
    pub frames: bool,
    /// The IMUs.
    pub imus: bool,
}

/// Links thinner than this are drawn this thick, m.
const MIN_LINK: f64 = 0.02;

/// The shapes of `robot` at the pose in `data` (after forward kinematics of `model`), with its
/// IMU `mounts` when `extras.imus`.
pub fn robot_shapes(
    robot: &RobotDescription,
    model: &Model,
    data: &Data,
    mounts: &[Mount],
    extras: Extras,
) -> Vec<Shape> {
    let mut shapes = floor_grid(reach(robot).min(1.5));
    let base_width = 0.06;
    shapes.push(Shape::Segment {
        a: DVec3::new(0.0, 0.0, -0.04),
        b: DVec3::ZERO,
        width: 2.5 * base_width,
        colour: colour::BASE,
        cap: Cap::Square,
    });
    let mut previous = DVec3::ZERO;
    for (i, joint) in model.joints().iter().enumerate() {
        let x = data.world_m_body[i];
        let (origin, axis_x, axis_z) = (x.trans, x.rot.x_axis, x.rot.z_axis);
        let desc = &robot.joints[i];
        let (width, radius) = desc.link.map_or((0.04, 0.02), |l| (l.width.max(l.height), l.radius));
        let start_of_d = origin - desc.d * axis_z;
        let offset_colour = if i == 0 { colour::BASE } else { colour::LINK };
        push_segment(&mut shapes, previous, start_of_d, width.max(MIN_LINK), offset_colour, Cap::Round);
        push_segment(&mut shapes, start_of_d, origin, (2.0 * radius).max(MIN_LINK), colour::LINK, Cap::Round);
        let next_a = robot.joints.get(i + 1).map_or(robot.tool.map_or(0.0, |t| t.a), |j| j.a);
        let rod_end = origin + next_a * axis_x;
        push_segment(&mut shapes, origin, rod_end, width.max(MIN_LINK), colour::LINK, Cap::Round);
        let (half, cap) = match joint.kind {
            JointKind::Prismatic => (1.2 * width, Cap::Square),
            _ => (1.0 * width, Cap::Round),
        };
        push_segment(
            &mut shapes,
            origin - half * axis_z,
            origin + half * axis_z,
            1.6 * width.max(MIN_LINK),
            colour::JOINT,
            cap,
        );
        if extras.frames {
            for (k, axis) in [x.rot.x_axis, x.rot.y_axis, x.rot.z_axis].into_iter().enumerate() {
                shapes.push(Shape::Segment {
                    a: origin,
                    b: origin + FRAME_AXIS_LENGTH * axis,
                    width: FRAME_AXIS_WIDTH,
                    colour: colour::AXES[k],
                    cap: Cap::Round,
                });
            }
        }
        previous = rod_end;
    }
    let tool = data.world_m_tool.trans;
    push_segment(&mut shapes, previous, tool, MIN_LINK, colour::LINK, Cap::Round);
    let payload = robot.payload.map_or(0.0, |p| p.mass);
    shapes.push(Shape::Ball { centre: tool, radius: 0.03 + 0.02 * payload.min(4.0).sqrt(), colour: colour::TOOL });
    if extras.imus {
        for m in mounts {
            let x = data.world_m_body[m.body];
            shapes.push(Shape::Ball { centre: x.transform_point(m.position), radius: IMU_RADIUS, colour: colour::IMU });
        }
    }
    shapes
}

/// Length and width of a drawn MDH frame axis, m (long and thick enough to read beside a link).
const FRAME_AXIS_LENGTH: f64 = 0.15;
const FRAME_AXIS_WIDTH: f64 = 0.012;
/// Radius of a drawn IMU, m: larger than a link's half-width, so a sensor on a link shows.
const IMU_RADIUS: f64 = 0.035;

/// The reach task's target as the pictures draw it: a purple ball of 3.5 cm radius at `centre`
/// (world frame, m).
pub fn target_ball(centre: DVec3) -> Shape {
    Shape::Ball { centre, radius: 0.035, colour: [150, 60, 200] }
}

/// The default camera ([`Camera::framing`]) that fits all of `shapes` in the picture.
pub fn framing(shapes: &[Shape]) -> crate::Camera {
    let (centre, radius) = bounds(shapes);
    crate::Camera::framing(centre, radius)
}

/// Centre and radius of a sphere around every robot shape (the floor grid left out), m.
pub fn bounds(shapes: &[Shape]) -> (DVec3, f64) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for shape in shapes {
        match *shape {
            Shape::Segment { colour: c, .. } if c == colour::GRID => {}
            Shape::Segment { a, b, width, .. } => {
                lo = lo.min(a.min(b) - 0.5 * width);
                hi = hi.max(a.max(b) + 0.5 * width);
            }
            Shape::Ball { centre, radius, .. } => {
                lo = lo.min(centre - radius);
                hi = hi.max(centre + radius);
            }
        }
    }
    if !lo.is_finite() {
        return (DVec3::ZERO, 0.5);
    }
    (0.5 * (lo + hi), 0.5 * (hi - lo).length())
}

fn push_segment(shapes: &mut Vec<Shape>, a: DVec3, b: DVec3, width: f64, colour: [u8; 3], cap: Cap) {
    if a.distance(b) > 1e-9 {
        shapes.push(Shape::Segment { a, b, width, colour, cap });
    }
}

/// Reach of a robot: the sum of its offsets, m (the size of its workspace).
pub fn reach(robot: &RobotDescription) -> f64 {
    let joints: f64 =
        robot.joints.iter().map(|j| j.a.abs() + j.d.abs() + j.limits.map_or(0.0, |l| l[1].abs()).min(1.0)).sum();
    let tool = robot.tool.map_or(0.0, |t| t.a.abs() + t.d.abs());
    (joints + tool).max(0.2)
}

/// A square grid on the floor (z = 0) of half-size `reach`.
fn floor_grid(reach: f64) -> Vec<Shape> {
    let lines = 8;
    let half = reach.max(0.2);
    (0..=lines)
        .flat_map(|k| {
            let s = -half + 2.0 * half * f64::from(k) / f64::from(lines);
            [
                Shape::Segment {
                    a: DVec3::new(s, -half, 0.0),
                    b: DVec3::new(s, half, 0.0),
                    width: 0.0,
                    colour: colour::GRID,
                    cap: Cap::Square,
                },
                Shape::Segment {
                    a: DVec3::new(-half, s, 0.0),
                    b: DVec3::new(half, s, 0.0),
                    width: 0.0,
                    colour: colour::GRID,
                    cap: Cap::Square,
                },
            ]
        })
        .collect()
}
