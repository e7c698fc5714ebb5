//! The motors between an effort command and a joint: a DC motor's torque–speed line, read from a
//! spec's `excitation.no_load_speed`, which the dataset generator and the environments of the
//! active identification task apply alike.
//!
//! ```json
//! "excitation": {"no_load_speed": {"revolute": 6.283, "prismatic": 1.0}}
//! ```
//!
//! A joint commanded `e` receives `e − (E/ω₀)·qd`: `E` is the action section's effort scale of
//! the joint's kind (the motor's stall effort), `ω₀` the kind's no-load speed (rad/s or m/s). A
//! joint driven at `E` with nothing to move runs at `ω₀`. The back-EMF term is linear in `qd`, so
//! it is simulated as extra joint damping `E/ω₀` (exactly, inside the integrator); what the joint
//! receives is the command less that term.

use crate::error::SpecError;
use crate::setup::ActionConfig;
use crate::{MAX_DOF, SpecFile};
use aaria_dynamics::{Actuation, JointKind, Model};
use serde::Deserialize;

/// The motors' no-load speeds by joint kind; infinite (the default) for an ideal effort source.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoLoadSpeed {
    /// Revolute joints, rad/s.
    pub revolute: f64,
    /// Prismatic joints, m/s.
    pub prismatic: f64,
}

impl Default for NoLoadSpeed {
    fn default() -> Self {
        Self { revolute: f64::INFINITY, prismatic: f64::INFINITY }
    }
}

impl NoLoadSpeed {
    /// Reads `value` (the `excitation.no_load_speed` object) and checks every speed is > 0.
    pub fn from_value(value: &serde_json::Value) -> Result<Self, SpecError> {
        let speeds =
            Self::deserialize(value).map_err(|e| SpecError::invalid("excitation.no_load_speed", e.to_string()))?;
        for (name, v) in [("revolute", speeds.revolute), ("prismatic", speeds.prismatic)] {
            if v.is_nan() || v <= 0.0 {
                return Err(SpecError::invalid(format!("excitation.no_load_speed.{name}"), "must be > 0"));
            }
        }
        Ok(speeds)
    }

    /// The `excitation.no_load_speed` of a spec file, `None` when it has none.
    pub fn from_file(file: &SpecFile) -> Result<Option<Self>, SpecError> {
        let Some(excitation) = file.document().get("excitation") else { return Ok(None) };
        let object = excitation.as_object().ok_or_else(|| SpecError::invalid("excitation", "must be an object"))?;
        object.get("no_load_speed").map(Self::from_value).transpose()
    }

    /// By dof of `model`, the back-EMF coefficient `E/ω₀` of the motor driving it (N·m·s/rad or
    /// N·s/m); 0 for a motion-controlled joint or an ideal effort source.
    pub fn back_emf(&self, action: &ActionConfig, model: &Model) -> [f64; MAX_DOF] {
        std::array::from_fn(|k| {
            if k >= model.nv() || model.joint_of_dof(k).actuation == Actuation::Motion {
                return 0.0;
            }
            match model.joint_of_dof(k).kind {
                JointKind::Prismatic => action.prismatic_effort / self.prismatic,
                _ => action.revolute_effort / self.revolute,
            }
        })
    }
}

/// `model` with `extra[k]` (N·m·s/rad or N·s/m) added to the damping of dof `k`'s joint.
pub fn with_added_damping(model: Model, extra: &[f64; MAX_DOF]) -> Result<Model, SpecError> {
    if extra.iter().all(|&b| b == 0.0) {
        return Ok(model);
    }
    let mut joints = model.joints().to_vec();
    for (body, joint) in joints.iter_mut().enumerate() {
        if let Some(k) = model.dof_of(body) {
            joint.damping += extra[k];
        }
    }
    Model::new(joints, model.gravity(), Some(model.tool()), model.payload())
        .map_err(|e| SpecError::invalid("excitation.no_load_speed", e.to_string()))
}
