//! The immutable robot model: joints, bodies, tool and payload.

use crate::inertia::{BodyInertia, InertiaError};
use crate::spatial::{Motion, Transform};
use glam::{DMat3, DVec3};

/// How a joint moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about the joint frame's z axis; `q` in rad.
    Revolute,
    /// Translation along the joint frame's z axis; `q` in m.
    Prismatic,
    /// No motion; the body is welded to its parent.
    Fixed,
}

/// How a movable joint is driven.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Actuation {
    /// The joint effort is given (torque N·m or force N); the joint responds to it.
    #[default]
    Effort,
    /// The joint follows a prescribed position, velocity and acceleration; the effort it needs
    /// is computed (hybrid dynamics).
    Motion,
}

/// One joint and the body it carries.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// How the joint moves.
    pub kind: JointKind,
    /// How the joint is driven (ignored for fixed joints).
    pub actuation: Actuation,
    /// Index of the parent joint's body, or `None` for the base.
    pub parent: Option<usize>,
    /// `parent_m_joint` at `q = 0`: where the joint frame sits on the parent body.
    pub placement: Transform,
    /// Inertia of the body the joint moves, in the joint frame (payload not included).
    pub body: BodyInertia,
    /// Viscous damping, N·m·s/rad (revolute) or N·s/m (prismatic); joint force −damping·qd.
    pub damping: f64,
    /// Coulomb friction magnitude, N·m or N; opposes motion, holds the joint below it.
    pub friction: f64,
    /// Largest effort magnitude the actuator gives, N·m or N (`f64::INFINITY` for none).
    pub effort_limit: f64,
    /// Lower and upper position limits, rad or m (infinite for none).
    pub limits: [f64; 2],
}

impl Joint {
    /// A joint with the given kind and placement, a massless body, no damping, friction or limits.
    pub fn new(kind: JointKind, placement: Transform) -> Self {
        Self {
            kind,
            actuation: Actuation::Effort,
            parent: None,
            placement,
            body: BodyInertia::ZERO,
            damping: 0.0,
            friction: 0.0,
            effort_limit: f64::INFINITY,
            limits: [f64::NEG_INFINITY, f64::INFINITY],
        }
    }

    /// The motion subspace `S` of this joint in its own frame (zero for a fixed joint).
    #[inline]
    pub fn axis(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(DVec3::Z, DVec3::ZERO),
            JointKind::Prismatic => Motion::new(DVec3::ZERO, DVec3::Z),
            JointKind::Fixed => Motion::ZERO,
        }
    }

    /// `parent_m_joint` at joint position `q` (rad or m).
    #[inline]
    pub fn transform(&self, q: f64) -> Transform {
        let p = &self.placement;
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = q.sin_cos();
                let rot = DMat3::from_cols(
                    p.rot.x_axis * c + p.rot.y_axis * s,
                    p.rot.y_axis * c - p.rot.x_axis * s,
                    p.rot.z_axis,
                );
                Transform::new(rot, p.trans)
            }
            JointKind::Prismatic => Transform::new(p.rot, p.trans + p.rot.z_axis * q),
            JointKind::Fixed => *p,
        }
    }
}

/// Where a model is wrong; `field` is a JSON-style path such as `joints[2].damping`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A field has a value no real robot can have.
    #[error("{field}: {reason}")]
    Invalid {
        /// Path of the offending field.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The model has too many or too few joints.
    #[error("joints: {0}")]
    Size(String),
}

impl ModelError {
    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::Invalid { field: field.into(), reason: reason.into() }
    }
}

/// The tool frame, fixed to one body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tool {
    /// Index of the body that carries the tool.
    pub body: usize,
    /// `body_m_tool`.
    pub placement: Transform,
}

/// An immutable robot: a tree of joints in topological order (`parent < index`), gravity,
/// a tool frame and a payload at the tool.
#[derive(Clone, Debug)]
pub struct Model {
    /// Unique to the [`Model::new`] call that built it (its clones share it: a model never
    /// changes), so a work space can tell that it already holds this model.
    pub(crate) id: u64,
    pub(crate) joints: Vec<Joint>,
    pub(crate) gravity: DVec3,
    pub(crate) tool: Tool,
    pub(crate) payload: BodyInertia,
    /// Per body: index into `q`, or `usize::MAX` for a fixed joint.
    pub(crate) dof_index: Vec<usize>,
    /// Per degree of freedom: the body its joint moves.
    pub(crate) dof_body: Vec<usize>,
    /// The inertia of the body carrying the tool with the payload, in its joint frame (every
    /// other body's is its joint's `body`; see [`Model::body_inertia`]).
    pub(crate) tool_inertia: BodyInertia,
    pub(crate) nv: usize,
}

/// Largest number of bodies a model may have.
pub const MAX_BODIES: usize = 64;

/// The id of the next model built.
static NEXT_MODEL_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Models are equal when they describe the same robot, whichever call built them.
impl PartialEq for Model {
    fn eq(&self, other: &Self) -> bool {
        let Self { id: _, joints, gravity, tool, payload, dof_index, dof_body, tool_inertia, nv } = self;
        (joints, gravity, tool, payload, dof_index, dof_body, tool_inertia, nv)
            == (
                &other.joints,
                &other.gravity,
                &other.tool,
                &other.payload,
                &other.dof_index,
                &other.dof_body,
                &other.tool_inertia,
                &other.nv,
            )
    }
}

impl Model {
    /// Builds and validates a model. The tool defaults to the last body with an identity
    /// placement; gravity is a world-frame vector in m/s².
    pub fn new(
        joints: Vec<Joint>,
        gravity: DVec3,
        tool: Option<Tool>,
        payload: BodyInertia,
    ) -> Result<Self, ModelError> {
        if joints.is_empty() || joints.len() > MAX_BODIES {
            return Err(ModelError::Size(format!("need 1 to {MAX_BODIES} joints, got {}", joints.len())));
        }
        if !gravity.is_finite() {
            return Err(ModelError::invalid("gravity", "must be finite"));
        }
        let tool = tool.unwrap_or(Tool { body: joints.len() - 1, placement: Transform::IDENTITY });
        for (i, j) in joints.iter().enumerate() {
            validate_joint(i, j)?;
        }
        if tool.body >= joints.len() {
            return Err(ModelError::invalid("tool.body", "must name an existing body"));
        }
        validate_transform("tool", &tool.placement)?;
        payload.validate().map_err(|e| ModelError::invalid("payload", e.to_string()))?;
        let mut dof_index = Vec::with_capacity(joints.len());
        let mut nv = 0;
        for j in &joints {
            if j.kind == JointKind::Fixed {
                dof_index.push(usize::MAX);
            } else {
                dof_index.push(nv);
                nv += 1;
            }
        }
        let tool_inertia = joints[tool.body].body.combined(&payload.transformed(&tool.placement));
        let dof_body = (0..joints.len()).filter(|&b| dof_index[b] != usize::MAX).collect();
        let id = NEXT_MODEL_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Ok(Self { id, joints, gravity, tool, payload, dof_index, dof_body, tool_inertia, nv })
    }

    /// Number of bodies (movable and fixed joints).
    pub fn n_bodies(&self) -> usize {
        self.joints.len()
    }

    /// Number of degrees of freedom (length of `q`, `qd`, `tau`).
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// The joints, in topological order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Gravity in the world frame, m/s².
    pub fn gravity(&self) -> DVec3 {
        self.gravity
    }

    /// The tool frame.
    pub fn tool(&self) -> Tool {
        self.tool
    }

    /// The payload at the tool, in the tool frame.
    pub fn payload(&self) -> BodyInertia {
        self.payload
    }

    /// Index into `q` of body `i`'s joint, `None` for a fixed joint.
    pub fn dof_of(&self, body: usize) -> Option<usize> {
        let k = self.dof_index[body];
        (k != usize::MAX).then_some(k)
    }

    /// Inertia of body `i` including the payload when it carries the tool, in its joint frame.
    #[inline]
    pub fn body_inertia(&self, body: usize) -> &BodyInertia {
        if body == self.tool.body { &self.tool_inertia } else { &self.joints[body].body }
    }

    /// The joint driving degree of freedom `k` (`k < nv`; panics otherwise).
    pub fn joint_of_dof(&self, k: usize) -> &Joint {
        &self.joints[self.dof_body[k]]
    }
}

fn validate_transform(field: &str, t: &Transform) -> Result<(), ModelError> {
    if !(t.rot.is_finite() && t.trans.is_finite()) {
        return Err(ModelError::invalid(field, "placement must be finite"));
    }
    let err = (t.rot.transpose() * t.rot - DMat3::IDENTITY).to_cols_array().iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    if err > 1e-9 || t.rot.determinant() < 0.0 {
        return Err(ModelError::invalid(field, "placement rotation must be a proper rotation"));
    }
    Ok(())
}

fn validate_joint(i: usize, j: &Joint) -> Result<(), ModelError> {
    let path = |f: &str| format!("joints[{i}].{f}");
    if let Some(p) = j.parent
        && p >= i
    {
        return Err(ModelError::invalid(path("parent"), "parent must come before its child"));
    }
    validate_transform(&path("placement"), &j.placement)?;
    j.body.validate().map_err(|e| {
        let field = match e {
            InertiaError::Mass(_) => "mass",
            _ => "inertia",
        };
        ModelError::invalid(path(field), e.to_string())
    })?;
    let non_negative = |name: &str, v: f64| {
        if v.is_nan() || v < 0.0 || v == f64::NEG_INFINITY {
            Err(ModelError::invalid(path(name), format!("must be >= 0, got {v}")))
        } else {
            Ok(())
        }
    };
    non_negative("damping", j.damping)?;
    non_negative("friction", j.friction)?;
    non_negative("effort_limit", j.effort_limit)?;
    if !j.damping.is_finite() || !j.friction.is_finite() {
        return Err(ModelError::invalid(path("damping"), "damping and friction must be finite"));
    }
    let [lo, hi] = j.limits;
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return Err(ModelError::invalid(path("limits"), format!("need lower <= upper, got [{lo}, {hi}]")));
    }
    Ok(())
}
