//! The concrete robot JSON: one modified-DH row per joint, SI units and radians.
//!
//! ```json
//! {"gravity": [0, 0, -9.81],
//!  "joints": [{"type": "revolute", "alpha": 0.0, "a": 0.0, "theta": 0.0, "d": 0.1,
//!              "mass": 2.0, "com": [0.1, 0, 0], "inertia": [[0.01,0,0],[0,0.02,0],[0,0,0.02]],
//!              "damping": 0.0}],
//!  "tool": {"a": 0.3}}
//! ```
//!
//! Row `i` holds Craig's `(alpha_{i-1}, a_{i-1}, theta_i, d_i)`; `com` is in frame `i` and
//! `inertia` is about the COM in frame `i`'s axes. Instead of `mass`/`com`/`inertia` a joint may
//! give `link` geometry (density and cross-section), from which they are computed.

use crate::error::SpecError;
use aaria_dynamics::glam::{DMat3, DVec3};
use aaria_dynamics::{Actuation, BodyInertia, Joint, JointKind, LinkGeometry, MdhRow, Model, Tool, geometric_link};
use serde::{Deserialize, Serialize};

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// A whole robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    /// Gravity in the world (= base) frame, m/s².
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// The joints, base to tool (1 to 64; the randomiser draws 1 to 6).
    pub joints: Vec<JointDescription>,
    /// The tool frame after the last joint, as one more MDH row.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<ToolDescription>,
    /// A payload rigidly held at the tool.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<PayloadDescription>,
}

/// Joint type, as the JSON names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointType {
    /// Rotation about z.
    Revolute,
    /// Translation along z.
    Prismatic,
    /// Rigid.
    Fixed,
}

/// How the joint is driven, as the JSON names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Control {
    /// Torque (revolute) or force (prismatic) controlled.
    #[default]
    Torque,
    /// Motion controlled: follows a prescribed trajectory.
    Motion,
}

/// One joint: its MDH row, the body it moves and its passive properties.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDescription {
    /// `revolute`, `prismatic` or `fixed`.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// `torque` (default) or `motion`.
    #[serde(default, skip_serializing_if = "is_default_control")]
    pub control: Control,
    /// Twist about the previous x axis, rad.
    #[serde(default)]
    pub alpha: f64,
    /// Offset along the previous x axis, m.
    #[serde(default)]
    pub a: f64,
    /// Rotation about z at q = 0, rad.
    #[serde(default)]
    pub theta: f64,
    /// Offset along z at q = 0, m.
    #[serde(default)]
    pub d: f64,
    /// Mass of the body, kg (with `com` and `inertia`; or give `link`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Centre of mass in the joint frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<[f64; 3]>,
    /// Inertia about the COM in the joint frame's axes, kg·m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<[[f64; 3]; 3]>,
    /// Geometry to compute mass, COM and inertia from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link: Option<LinkDescription>,
    /// Viscous damping, N·m·s/rad or N·s/m.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub damping: f64,
    /// Coulomb friction, N·m or N.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub friction: f64,
    /// Actuator effort limit, N·m or N (none if absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort_limit: Option<f64>,
    /// Position limits `[lower, upper]`, rad or m (none if absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<[f64; 2]>,
}

fn is_default_control(c: &Control) -> bool {
    *c == Control::Torque
}

/// Link geometry as the thesis builds it: a rod of rectangular section along the link's x axis
/// (the `a` of the next row or of the tool) and a cylinder along its z axis (the row's `d`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkDescription {
    /// Density, kg/m³.
    pub density: f64,
    /// Rod section width (along y), m.
    pub width: f64,
    /// Rod section height (along z), m.
    pub height: f64,
    /// Cylinder radius, m.
    pub radius: f64,
}

/// The tool frame after the last joint: `Rx(alpha)·Tx(a)·Rz(theta)·Tz(d)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ToolDescription {
    /// rad.
    #[serde(default)]
    pub alpha: f64,
    /// m.
    #[serde(default)]
    pub a: f64,
    /// rad.
    #[serde(default)]
    pub theta: f64,
    /// m.
    #[serde(default)]
    pub d: f64,
}

/// A payload held at the tool.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadDescription {
    /// kg.
    pub mass: f64,
    /// Centre of mass in the tool frame, m.
    #[serde(default)]
    pub com: [f64; 3],
    /// Inertia about the COM in the tool frame's axes, kg·m² (a point mass if absent).
    #[serde(default)]
    pub inertia: [[f64; 3]; 3],
}

fn mat3(m: &[[f64; 3]; 3]) -> DMat3 {
    // JSON rows → glam columns.
    DMat3::from_cols_array_2d(m).transpose()
}

fn finite(path: &str, values: &[f64]) -> Result<(), SpecError> {
    if values.iter().all(|v| v.is_finite()) { Ok(()) } else { Err(SpecError::invalid(path, "must be finite")) }
}

impl RobotDescription {
    /// Parses the JSON text; errors name the offending field.
    pub fn from_json(text: &str) -> Result<Self, SpecError> {
        crate::from_json_text(text)
    }

    /// The JSON text (explicit fields only; defaults left out).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a robot description always serialises")
    }

    /// The tool row (identity if none).
    fn tool_row(&self) -> ToolDescription {
        self.tool.unwrap_or_default()
    }

    /// Validates the description and builds the dynamics model.
    pub fn to_model(&self) -> Result<Model, SpecError> {
        finite("gravity", &self.gravity)?;
        if self.joints.is_empty() || self.joints.len() > aaria_dynamics::MAX_BODIES {
            return Err(SpecError::invalid("joints", format!("need 1 to {} joints", aaria_dynamics::MAX_BODIES)));
        }
        let joints = (0..self.joints.len()).map(|i| self.joint(i)).collect::<Result<Vec<_>, _>>()?;
        let t = self.tool_row();
        finite("tool", &[t.alpha, t.a, t.theta, t.d])?;
        let tool = Tool { body: joints.len() - 1, placement: MdhRow::new(t.alpha, t.a, t.theta, t.d).placement() };
        let payload = self.payload_inertia()?;
        let g = DVec3::from_array(self.gravity);
        let model = Model::new(joints, g, Some(tool), payload).map_err(|e| match e {
            aaria_dynamics::ModelError::Invalid { field, reason } => SpecError::invalid(field, reason),
            e @ aaria_dynamics::ModelError::Size(_) => SpecError::invalid("joints", e.to_string()),
        })?;
        check_not_singular(&model)?;
        Ok(model)
    }

    fn payload_inertia(&self) -> Result<BodyInertia, SpecError> {
        let Some(p) = &self.payload else { return Ok(BodyInertia::ZERO) };
        finite("payload.mass", &[p.mass])?;
        finite("payload.com", &p.com)?;
        finite("payload.inertia", p.inertia.as_flattened())?;
        let b = BodyInertia::new(p.mass, DVec3::from_array(p.com), mat3(&p.inertia));
        b.validate().map_err(|e| SpecError::invalid("payload", e.to_string()))?;
        Ok(b)
    }

    fn joint(&self, i: usize) -> Result<Joint, SpecError> {
        let jd = &self.joints[i];
        let path = |f: &str| format!("joints[{i}].{f}");
        for (name, v) in [
            ("alpha", jd.alpha),
            ("a", jd.a),
            ("theta", jd.theta),
            ("d", jd.d),
            ("damping", jd.damping),
            ("friction", jd.friction),
        ] {
            finite(&path(name), &[v])?;
        }
        let kind = match jd.kind {
            JointType::Revolute => JointKind::Revolute,
            JointType::Prismatic => JointKind::Prismatic,
            JointType::Fixed => JointKind::Fixed,
        };
        let row = MdhRow::new(jd.alpha, jd.a, jd.theta, jd.d);
        let mut joint = Joint::new(kind, row.placement());
        joint.parent = i.checked_sub(1);
        joint.actuation = match jd.control {
            Control::Torque => Actuation::Effort,
            Control::Motion => Actuation::Motion,
        };
        joint.body = self.body_inertia(i, kind, &row)?;
        joint.damping = jd.damping;
        joint.friction = jd.friction;
        if let Some(e) = jd.effort_limit {
            if e.is_nan() || e < 0.0 {
                return Err(SpecError::invalid(path("effort_limit"), format!("must be >= 0, got {e}")));
            }
            joint.effort_limit = e;
        }
        if let Some(l) = jd.limits {
            joint.limits = l;
        }
        Ok(joint)
    }

    fn body_inertia(&self, i: usize, kind: JointKind, row: &MdhRow) -> Result<BodyInertia, SpecError> {
        let jd = &self.joints[i];
        let path = |f: &str| format!("joints[{i}].{f}");
        match (&jd.link, jd.mass) {
            (Some(_), Some(_)) => {
                Err(SpecError::invalid(path("link"), "give either link geometry or mass/com/inertia, not both"))
            }
            (Some(link), None) => {
                for (name, v) in
                    [("density", link.density), ("width", link.width), ("height", link.height), ("radius", link.radius)]
                {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(SpecError::invalid(
                            path(&format!("link.{name}")),
                            format!("must be finite and >= 0, got {v}"),
                        ));
                    }
                }
                let next_a = self.joints.get(i + 1).map_or(self.tool_row().a, |n| n.a);
                let g = LinkGeometry {
                    density: link.density,
                    rod_width: link.width,
                    rod_height: link.height,
                    cylinder_radius: link.radius,
                };
                Ok(geometric_link(kind, row, next_a, &g))
            }
            (None, mass) => {
                let mass = mass.unwrap_or(0.0);
                let com = jd.com.unwrap_or([0.0; 3]);
                let inertia = jd.inertia.unwrap_or([[0.0; 3]; 3]);
                finite(&path("mass"), &[mass])?;
                finite(&path("com"), &com)?;
                finite(&path("inertia"), inertia.as_flattened())?;
                Ok(BodyInertia::new(mass, DVec3::from_array(com), mat3(&inertia)))
            }
        }
    }
}

/// Smallest Cholesky pivot of the mass matrix relative to its largest diagonal entry: below it
/// a joint moves (almost) nothing compared with the rest, and its accelerations are noise.
const MIN_RELATIVE_PIVOT: f64 = 1e-12;

/// Smallest Cholesky pivot of the mass matrix, kg·m² or kg: a millimetre-scale link of a gram
/// has about 1e-9.
const MIN_PIVOT: f64 = 1e-15;

/// A joint that moves no mass makes the mass matrix singular, one that moves almost none (a link
/// of length 1e-300) makes it so ill-conditioned that its accelerations overflow; refuse such a
/// robot up front.
fn check_not_singular(model: &Model) -> Result<(), SpecError> {
    let mut data = aaria_dynamics::Data::new(model);
    let q = vec![0.0; model.nv()];
    let n = model.nv();
    let mut m =
        aaria_dynamics::crba(model, &mut data, &q).map_err(|e| SpecError::invalid("joints", e.to_string()))?.to_vec();
    let largest = (0..n).map(|k| m[k * n + k]).fold(0.0, f64::max);
    let joint_of = |dof: usize| (0..model.n_bodies()).find(|&b| model.dof_of(b) == Some(dof)).unwrap_or(dof);
    let singular = |dof: usize| {
        let message = "this joint moves no mass or inertia (or next to none): the mass matrix is singular";
        SpecError::invalid(format!("joints[{}]", joint_of(dof)), message)
    };
    aaria_dynamics::cholesky_in_place(&mut m, n).map_err(|e| match e {
        aaria_dynamics::DynamicsError::Singular { dof, .. } => singular(dof),
        other => SpecError::invalid("joints", other.to_string()),
    })?;
    match (0..n).find(|&k| {
        let pivot = m[k * n + k] * m[k * n + k];
        pivot < MIN_PIVOT || pivot < MIN_RELATIVE_PIVOT * largest
    }) {
        Some(dof) => Err(singular(dof)),
        None => Ok(()),
    }
}
