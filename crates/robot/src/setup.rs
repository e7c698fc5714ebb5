//! How a robot is driven and integrated: the `simulation` and `action` sections of a spec file,
//! which the environments and the dataset generator read alike.
//!
//! ```json
//! "simulation": {"dt": 0.001, "substeps": 10, "integrator": "rk4", "duration": 5.0},
//! "action": {"revolute_effort": 20.0, "prismatic_effort": 100.0, "gravity_compensation": true}
//! ```

use crate::error::SpecError;
use aaria_dynamics::Integrator;
use serde::Deserialize;

/// Settings of the physics.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationConfig {
    /// Physics step, s.
    pub dt: f64,
    /// Physics steps per control step.
    pub substeps: usize,
    /// `rk4` or `euler`.
    #[serde(with = "integrator_name")]
    pub integrator: Integrator,
    /// Episode length, s (truncation).
    pub duration: f64,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        Self { dt: 1e-3, substeps: 10, integrator: Integrator::Exponential, duration: 5.0 }
    }
}

mod integrator_name {
    use aaria_dynamics::Integrator;
    use serde::{Deserialize, Deserializer};

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Integrator, D::Error> {
        let name = String::deserialize(d)?;
        name.parse::<Integrator>().map_err(|_| {
            serde::de::Error::custom(crate::error::unknown_message("integrator", &name, &Integrator::NAMES))
        })
    }
}

/// How actions in [-1, 1] become joint efforts.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActionConfig {
    /// Torque at action 1 of a revolute joint, N·m.
    pub revolute_effort: f64,
    /// Force at action 1 of a prismatic joint, N.
    pub prismatic_effort: f64,
    /// Add the gravity torques g(q) to the commanded efforts (as most robot controllers do).
    pub gravity_compensation: bool,
    /// Bandwidth ω of a motion-controlled joint's critically damped approach to its target, rad/s.
    pub motion_bandwidth: f64,
    /// Half range of a motion-controlled revolute joint's targets (within its limits), rad.
    pub revolute_range: f64,
    /// Half range of a motion-controlled prismatic joint's targets (within its limits), m.
    pub prismatic_range: f64,
    /// How an action entry sets a motion-controlled joint's target.
    pub motion_targets: MotionTargets,
    /// Target change at action 1 of a revolute joint under relative targets, rad.
    pub revolute_step: f64,
    /// Target change at action 1 of a prismatic joint under relative targets, m.
    pub prismatic_step: f64,
}

/// How an action entry sets a motion-controlled joint's position target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MotionTargets {
    /// -1 and 1 are the ends of the joint's target range.
    #[default]
    Absolute,
    /// The target is the joint's position plus the action times the step (within the range);
    /// action 0 holds the joint where it is.
    Relative,
}

impl Default for ActionConfig {
    fn default() -> Self {
        Self {
            revolute_effort: 20.0,
            prismatic_effort: 100.0,
            gravity_compensation: true,
            motion_bandwidth: 10.0,
            revolute_range: std::f64::consts::PI,
            prismatic_range: 0.5,
            motion_targets: MotionTargets::Absolute,
            revolute_step: 0.2,
            prismatic_step: 0.05,
        }
    }
}

/// The most control steps an episode may have (records, histories and observations are sized by
/// it: a duration of 1e9 s would otherwise ask for terabytes).
pub const MAX_EPISODE_STEPS: usize = 1_000_000;

/// The `simulation` and `action` sections of a spec file (the rest is ignored here).
#[derive(Clone, Copy, Debug, PartialEq, Default, Deserialize)]
#[serde(default)]
pub struct Setup {
    /// Physics settings.
    pub simulation: SimulationConfig,
    /// Action scaling and motion control.
    pub action: ActionConfig,
}

impl Setup {
    /// Reads the `simulation` and `action` sections of a spec file (JSON text); errors name the
    /// field.
    pub fn from_spec(spec: &str) -> Result<Self, SpecError> {
        Self::from_file(&crate::SpecFile::parse(spec)?)
    }

    /// Reads the `simulation` and `action` sections of a parsed spec file and checks them.
    pub fn from_file(file: &crate::SpecFile) -> Result<Self, SpecError> {
        let setup: Self = file.read()?;
        setup.validate()?;
        Ok(setup)
    }

    /// Checks the ranges serde cannot: positive steps, a duration of at least one control step,
    /// finite non-negative efforts, positive motion-control settings.
    pub fn validate(&self) -> Result<(), SpecError> {
        let s = &self.simulation;
        if !(s.dt.is_finite() && s.dt > 0.0) {
            return Err(SpecError::invalid("simulation.dt", "must be finite and > 0"));
        }
        if s.substeps == 0 || s.substeps > aaria_dynamics::MAX_SUBSTEPS {
            let message =
                format!("must be from 1 to {} (physics steps per control step)", aaria_dynamics::MAX_SUBSTEPS);
            return Err(SpecError::invalid("simulation.substeps", message));
        }
        if !(s.duration.is_finite() && s.duration >= s.dt * s.substeps as f64) {
            return Err(SpecError::invalid("simulation.duration", "must be finite and at least one control step"));
        }
        if self.episode_steps() > MAX_EPISODE_STEPS {
            let message = format!("at most {MAX_EPISODE_STEPS} control steps (dt · substeps) per episode");
            return Err(SpecError::invalid("simulation.duration", message));
        }
        for (name, v) in [
            ("action.revolute_effort", self.action.revolute_effort),
            ("action.prismatic_effort", self.action.prismatic_effort),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(SpecError::invalid(name, "must be finite and >= 0"));
            }
        }
        for (name, v) in [
            ("action.motion_bandwidth", self.action.motion_bandwidth),
            ("action.revolute_range", self.action.revolute_range),
            ("action.prismatic_range", self.action.prismatic_range),
            ("action.revolute_step", self.action.revolute_step),
            ("action.prismatic_step", self.action.prismatic_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SpecError::invalid(name, "must be finite and > 0"));
            }
        }
        Ok(())
    }

    /// Control step, s.
    pub fn control_dt(&self) -> f64 {
        self.simulation.dt * self.simulation.substeps as f64
    }

    /// Control steps per episode.
    pub fn episode_steps(&self) -> usize {
        (self.simulation.duration / self.control_dt()).round().max(1.0) as usize
    }
}
