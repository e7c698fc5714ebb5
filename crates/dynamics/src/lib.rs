//! # aaria-dynamics
//!
//! Exact rigid-body dynamics of open-chain manipulators, built from modified Denavit–Hartenberg
//! tables or any rigid joint placement.
//!
//! - [`Model`] is immutable; [`Data`] is the preallocated work space (one per thread).
//! - Algorithms: [`forward_kinematics`], [`forward_accelerations`], [`rnea`], [`aba`], [`crba`],
//!   [`hybrid_dynamics`], energies, the time stepper [`step`] and [`rollout`].
//! - The one entry that steps a group of robots, choosing the SIMD lanes or the scalar engine and
//!   owning the fallbacks: [`advance_group`], [`evaluate_group`] (what the environments and the
//!   dataset generator call).
//! - In actuator efforts, the joints' passive forces acting: [`actuated_forward`],
//!   [`actuated_inverse`], [`actuated_hybrid`] (and [`actuated_forward_batch`] on SIMD lanes).
//! - Derivatives: [`rnea_derivatives`], the analytic `∂τ/∂q` and `∂τ/∂q̇` of inverse dynamics;
//!   [`actuated_inverse_derivatives`] and [`actuated_forward_derivatives`] in actuator efforts;
//!   of the step: [`step_jacobian`], [`advance_with_tangents`] and the forward sensitivities of a
//!   rollout, [`rollout_sensitivities`] (state, efforts, inertial parameters, damping).
//! - Identification: the [`regressor`] `Y(q, qd, qdd)` with `Y · π = rnea(q, qd, qdd)`, linear in
//!   the standard inertial parameters π of [`inertial_parameters`] ([`PARAMS_PER_BODY`] per body).
//! - Frames and spatial conventions are documented once, in [`spatial`].
//!
//! ```
//! use aaria_dynamics::{Data, Joint, JointKind, MdhRow, Model, BodyInertia, aba, rnea};
//! use glam::{DMat3, DVec3};
//!
//! // A 1 m, 1 kg pendulum hanging from a horizontal axis (alpha = 90°).
//! let mut joint = Joint::new(JointKind::Revolute, MdhRow::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0).placement());
//! joint.body = BodyInertia::point_mass(1.0, DVec3::new(1.0, 0.0, 0.0));
//! let model = Model::new(vec![joint], DVec3::new(0.0, 0.0, -9.81), None, BodyInertia::ZERO).unwrap();
//! let mut data = Data::new(&model);
//! let qdd = aba(&model, &mut data, &[0.0], &[0.0], &[0.0]).unwrap()[0];
//! assert!((qdd + 9.81).abs() < 1e-12); // horizontal arm falls at g / L
//! let tau = rnea(&model, &mut data, &[0.0], &[0.0], &[qdd]).unwrap()[0];
//! assert!(tau.abs() < 1e-12);
//! ```

mod aba;
mod actuated;
mod crba;
mod data;
mod derivatives;
mod energy;
mod engine;
mod error;
pub mod exponential;
mod impulses;
mod inertia;
mod integrate;
mod kinematics;
mod lanes;
mod mdh;
mod model;
mod passive;
mod regressor;
mod rnea;
mod rollout;
mod sensitivity;
mod single_joint;
pub mod spatial;
mod state;

pub use aba::{aba, hybrid_dynamics};
pub use actuated::{
    actuated_forward, actuated_forward_batch, actuated_forward_derivatives, actuated_forward_parameter_derivatives,
    actuated_hybrid, actuated_hybrid_derivatives, actuated_inverse, actuated_inverse_derivatives,
    actuated_inverse_parameter_derivatives, net_efforts,
};
pub use crba::{cholesky_in_place, cholesky_solve, crba};
pub use data::{BaseMotion, Data};
pub use derivatives::rnea_derivatives;
pub use energy::{kinetic_energy, potential_energy};
pub use engine::{GroupWork, StructureGroup, advance_group, evaluate_group};
pub use error::DynamicsError;
pub use inertia::{BodyInertia, InertiaError, PARAMS_PER_BODY, SymMat6};
pub use integrate::{
    Drive, Integrator, MAX_SUBSTEPS, NoDrive, State, StepOptions, UnknownIntegrator, advance, evaluate_state,
    set_effort, step,
};
pub use kinematics::{forward_accelerations, forward_kinematics};
pub use lanes::{
    BatchData, LANES, LaneData, LaneResults, LaneRobot, Lanes, Width, aba_batch, aba_lanes, advance_lanes,
    damped_net_lanes, euler_step_lanes, evaluate_lanes, hybrid_lanes,
};
pub use mdh::{LinkGeometry, MdhRow, geometric_link};
pub use model::{Actuation, Joint, JointKind, MAX_BODIES, Model, ModelError, Tool};
pub use passive::passive_forces;
pub use regressor::{inertial_parameters, regressor};
pub use rnea::rnea;
pub use rollout::{Trajectory, rollout, rollout_until};
pub use sensitivity::{
    Columns, Sensitivities, SensitivityWork, Tangents, advance_with_tangents, rollout_sensitivities, step_jacobian,
};
pub use single_joint::SingleJoint;
pub use spatial::{Force, Motion, Transform};

pub use glam;
