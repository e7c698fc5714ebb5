//! Time stepping: semi-implicit Euler, RK4 and the exponential integrator with substeps, hybrid actuation, a moving base,
//! implicit viscous damping, impulse-based Coulomb friction and inelastic position limits.
//!
//! One physics step of length `h` is split (operator splitting):
//! 1. *dynamics* — the rigid-body dynamics under the held efforts, viscous damping, gravity, the
//!    base motion and the prescribed joints, by the chosen integrator. Damping is made implicit by
//!    adding inertia on the diagonal of `M` inside ABA: semi-implicit Euler adds `h·b` (backward
//!    Euler in the damping, as MuJoCo's implicit damping); RK4 adds only what a joint needs for
//!    `h·b/D <= 2` (`D` its articulated inertia), so damping that the step resolves keeps full RK4
//!    accuracy and damping too fast for it stays stable, with its steady state `qd = tau/b` exact.
//! 2. *friction* — Coulomb friction as impulses bounded by `friction·h`, which hold a joint whose
//!    other forces are below the friction and only ever remove kinetic energy;
//! 3. *limits* — every joint past a position limit is put back on it, then each still moving
//!    outward has that velocity removed by an inelastic impulse at the corrected positions,
//!    which only removes kinetic energy.

use crate::aba::{Armature, Sweep, sweep_unchecked};
use crate::crba::crba;
use crate::data::{BaseMotion, Data, Rk4Work};
use crate::error::{DynamicsError, check_len};
use crate::exponential::exponential_update;
use crate::impulses::{apply_friction, enforce_limits};
use crate::kinematics::check_data;
use crate::model::Model;
pub use crate::state::State;

/// The integration scheme of the conservative phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Integrator {
    /// Symplectic (semi-implicit) Euler: `qd += h·qdd; q += h·qd`.
    SemiImplicitEuler,
    /// Classical fourth-order Runge–Kutta.
    #[default]
    Rk4,
    /// Exponential (ETDRK4): viscous damping integrated exactly, everything else to fourth
    /// order; accurate under damping as stiff as `h·b/I ≫ 1` (see [`crate::exponential`]).
    Exponential,
}

impl Integrator {
    /// The names the integrators go by in specs and arguments (`semi_implicit_euler` is read as
    /// `euler` too).
    pub const NAMES: [&'static str; 3] = ["exponential", "rk4", "euler"];

    /// The name of the integrator (in [`Integrator::NAMES`]).
    pub fn name(self) -> &'static str {
        match self {
            Self::Exponential => "exponential",
            Self::Rk4 => "rk4",
            Self::SemiImplicitEuler => "euler",
        }
    }
}

/// A name that is not one of [`Integrator::NAMES`] (the name given).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown integrator `{0}`, expected one of `exponential`, `rk4`, `euler`")]
pub struct UnknownIntegrator(pub String);

impl std::str::FromStr for Integrator {
    type Err = UnknownIntegrator;

    /// The integrator of a name in [`Integrator::NAMES`] (or `semi_implicit_euler`): the one
    /// parser of integrator names, for specs and arguments alike.
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        match name {
            "exponential" => Ok(Self::Exponential),
            "rk4" => Ok(Self::Rk4),
            "euler" | "semi_implicit_euler" => Ok(Self::SemiImplicitEuler),
            _ => Err(UnknownIntegrator(name.to_string())),
        }
    }
}

/// What the world prescribes during a step, as functions of time `t` (s).
pub trait Drive {
    /// Motion of the base at time `t`.
    fn base(&self, _t: f64) -> BaseMotion {
        BaseMotion::FIXED
    }

    /// Writes the prescribed position, velocity and acceleration of every motion-controlled joint
    /// at time `t` into `q`, `qd`, `qdd` (indexed by degree of freedom). Other entries must be left
    /// alone.
    fn prescribed(&self, _t: f64, _q: &mut [f64], _qd: &mut [f64], _qdd: &mut [f64]) {}

    /// Efforts that vary within a step (a known input such as a torque profile): replaces the
    /// held efforts in `effort` (N·m or N, by degree of freedom, before saturation) with their
    /// values at time `t` and returns true; the default keeps the held efforts (returns false).
    /// The integrators then see the input at each stage time instead of a zero-order hold.
    fn effort(&self, _t: f64, _effort: &mut [f64]) -> bool {
        false
    }
}

/// A fixed base and no prescribed joints.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoDrive;

impl Drive for NoDrive {}

/// Most physics steps one call of [`step`] takes (`StepOptions::substeps`): tens of
/// milliseconds of work at most, so a caller that looks at a stop flag between calls answers
/// Ctrl-C promptly.
pub const MAX_SUBSTEPS: usize = 10_000;
const _: () = assert!(MAX_SUBSTEPS == 10_000, "the BadOption message states the bound");

/// Settings of [`step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOptions {
    /// Physics step, s.
    pub dt: f64,
    /// Physics steps per call (the efforts are held over all of them).
    pub substeps: usize,
    /// Scheme of the conservative phase.
    pub integrator: Integrator,
}

impl Default for StepOptions {
    fn default() -> Self {
        Self { dt: 1e-3, substeps: 1, integrator: Integrator::Rk4 }
    }
}

/// Advances `state` by `substeps · dt` with the actuator efforts `effort` (N·m or N, length `nv`;
/// entries of motion-controlled joints are ignored) held constant and saturated at each joint's
/// effort limit. On return `data.qdd` holds the accelerations and `data.tau` the actuator efforts
/// (those a motion-controlled joint needs, passive forces included) at the final state.
pub fn step(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    effort: &[f64],
    drive: &dyn Drive,
    opts: &StepOptions,
) -> Result<(), DynamicsError> {
    advance(model, data, state, effort, drive, opts)?;
    evaluate_state(model, data, state, drive)
}

/// [`step`] without the evaluation at the final state: `data.qdd` and `data.tau` are left as the
/// integrator's last stage had them. For callers that evaluate the state themselves (under new
/// efforts) or not at all; saves one dynamics sweep per call.
pub fn advance(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    effort: &[f64],
    drive: &dyn Drive,
    opts: &StepOptions,
) -> Result<(), DynamicsError> {
    begin_advance(model, data, state, effort, drive, opts)?;
    for _ in 0..opts.substeps {
        let h = opts.dt;
        match opts.integrator {
            Integrator::SemiImplicitEuler => euler_step(model, data, state, drive, h)?,
            Integrator::Rk4 => rk4_step(model, data, state, drive, h)?,
            Integrator::Exponential => exponential_step(model, data, state, drive, h)?,
        }
        finish_substep(model, data, state, h, opts.integrator)?;
    }
    Ok(())
}

/// What [`advance`] does before its substeps: checks the inputs, holds the saturated efforts in
/// `data`, puts the prescribed joints where the drive has them and, for the exponential
/// integrator, decomposes the damping operator frozen over the call.
pub(crate) fn begin_advance(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    effort: &[f64],
    drive: &dyn Drive,
    opts: &StepOptions,
) -> Result<(), DynamicsError> {
    if prepare_advance(model, data, state, effort, drive, opts)? {
        // The damping operator, frozen over this call's substeps.
        data.lend(
            |s| &mut s.exp,
            |data, modes| crba(model, data, &state.q).and_then(|mass| modes.decompose(model, mass)),
        )?;
    }
    Ok(())
}

/// [`begin_advance`] but the decomposition: true when the exponential integrator needs the mass
/// matrix at `state.q` for [`crate::exponential::Modes::decompose`] (a damped robot).
pub(crate) fn prepare_advance(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    effort: &[f64],
    drive: &dyn Drive,
    opts: &StepOptions,
) -> Result<bool, DynamicsError> {
    check_data(model, data)?;
    let n = model.nv();
    check_len("effort", effort, n)?;
    check_len("q", &state.q, n)?;
    check_len("qd", &state.qd, n)?;
    if !(opts.dt > 0.0 && opts.dt.is_finite()) || opts.substeps == 0 || opts.substeps > MAX_SUBSTEPS {
        return Err(DynamicsError::BadOption("dt must be > 0 and finite and substeps from 1 to 10 000"));
    }
    saturate(model, effort, &mut data.scratch.effort);
    apply_prescribed(drive, state.t, state, &mut data.scratch.u);
    if opts.integrator == Integrator::Exponential {
        return data.scratch.exp.begin(model);
    }
    Ok(false)
}

/// What follows the dynamics of a substep of length `h`: Coulomb friction, position limits, and
/// the check that the state is finite.
pub(crate) fn finish_substep(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    h: f64,
    integrator: Integrator,
) -> Result<(), DynamicsError> {
    apply_friction(model, data, state, h, friction_weight(integrator))?;
    enforce_limits(model, data, state)?;
    check_finite(state)
}

/// How much of a substep's friction velocity change moves the positions: a constant friction
/// force over the step moves q by h·Δqd (Euler's position update uses the new velocity) or
/// ½·h·Δqd (exact integration, as RK4).
pub(crate) fn friction_weight(integrator: Integrator) -> f64 {
    if integrator == Integrator::SemiImplicitEuler { 1.0 } else { 0.5 }
}

/// [`DynamicsError::Diverged`] unless the state is finite.
pub(crate) fn check_finite(state: &State) -> Result<(), DynamicsError> {
    if !(state.q.iter().all(|x| x.is_finite()) && state.qd.iter().all(|x| x.is_finite())) {
        return Err(DynamicsError::Diverged { t: state.t });
    }
    Ok(())
}

/// Sets the actuator efforts (saturated at the limits) that [`evaluate_state`] uses.
pub fn set_effort(model: &Model, data: &mut Data, effort: &[f64]) -> Result<(), DynamicsError> {
    check_data(model, data)?;
    check_len("effort", effort, model.nv())?;
    saturate(model, effort, &mut data.scratch.effort);
    Ok(())
}

fn saturate(model: &Model, effort: &[f64], out: &mut [f64]) {
    for (i, j) in model.joints.iter().enumerate() {
        if let Some(k) = model.dof_of(i) {
            out[k] = effort[k].clamp(-j.effort_limit, j.effort_limit);
        }
    }
}

fn apply_prescribed(drive: &dyn Drive, t: f64, state: &mut State, qdd: &mut [f64]) {
    drive.prescribed(t, &mut state.q, &mut state.qd, qdd);
}

/// Accelerations at `(t, q, qd)` into `out`, viscous damping included and made implicit by
/// `armature`; prescribed entries of `q` and `qd` are overwritten with the drive's values at `t`.
fn stage_accel(
    model: &Model,
    data: &mut Data,
    t: f64,
    q: &mut [f64],
    qd: &mut [f64],
    drive: &dyn Drive,
    armature: Armature,
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    data.base = drive.base(t);
    data.lend(
        |s| &mut s.u,
        |data, u| {
            stage_input(model, &data.scratch.effort, t, q, qd, drive, u);
            sweep_unchecked(model, data, q, qd, u, Sweep { hybrid: true, bias: true, armature })
        },
    )?;
    out.copy_from_slice(&data.qdd);
    Ok(())
}

/// The hybrid-dynamics input of a stage at `(t, q, qd)` into `u`: per free dof its net effort
/// (the held `effort`, or the drive's saturated one, minus viscous damping), per prescribed dof
/// its acceleration; the prescribed entries of `q` and `qd` are overwritten with the drive's.
pub(crate) fn stage_input(
    model: &Model,
    effort: &[f64],
    t: f64,
    q: &mut [f64],
    qd: &mut [f64],
    drive: &dyn Drive,
    u: &mut [f64],
) {
    u.copy_from_slice(effort);
    let varying = drive.effort(t, u);
    for (i, j) in model.joints.iter().enumerate() {
        if let Some(k) = model.dof_of(i) {
            let effort = if varying { u[k].clamp(-j.effort_limit, j.effort_limit) } else { u[k] };
            u[k] = effort - j.damping * qd[k];
        }
    }
    drive.prescribed(t, q, qd, u);
}

/// Ends a step of length `h`: the time advances and the prescribed joints take their values at it.
pub(crate) fn end_step(data: &mut Data, state: &mut State, drive: &dyn Drive, h: f64) {
    state.t += h;
    apply_prescribed(drive, state.t, state, &mut data.scratch.u);
}

fn euler_step(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    drive: &dyn Drive,
    h: f64,
) -> Result<(), DynamicsError> {
    data.lend(
        |s| &mut s.rhs,
        |data, qdd| {
            let t = state.t;
            stage_accel(model, data, t, &mut state.q, &mut state.qd, drive, Armature::ImplicitDamping(h), qdd)?;
            for k in 0..model.nv() {
                state.qd[k] += h * qdd[k];
                state.q[k] += h * state.qd[k];
            }
            Ok::<(), DynamicsError>(())
        },
    )?;
    end_step(data, state, drive, h);
    Ok(())
}

fn exponential_step(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    drive: &dyn Drive,
    h: f64,
) -> Result<(), DynamicsError> {
    let t = state.t;
    data.lend(
        |s| &mut s.exp,
        |data, modes| {
            exponential_update(modes, h, &mut state.q, &mut state.qd, |q, qd, s, out| {
                stage_accel(model, data, t + s * h, q, qd, drive, Armature::None, out)
            })
        },
    )?;
    end_step(data, state, drive, h);
    Ok(())
}

fn rk4_step(model: &Model, data: &mut Data, state: &mut State, drive: &dyn Drive, h: f64) -> Result<(), DynamicsError> {
    data.lend(|s| &mut s.rk4, |data, work| rk4_update(model, data, state, drive, h, work))?;
    end_step(data, state, drive, h);
    Ok(())
}

/// RK4's update of `state` over `h` (the time and the prescribed joints are `end_step`'s).
fn rk4_update(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    drive: &dyn Drive,
    h: f64,
    work: &mut Rk4Work,
) -> Result<(), DynamicsError> {
    let n = model.nv();
    let Rk4Work { k_q: kq, k_qd: kqd, q, qd } = work;
    let fractions = [0.0, 0.5, 0.5, 1.0];
    for s in 0..4 {
        for k in 0..n {
            let (dq, dqd) = if s == 0 { (0.0, 0.0) } else { (kq[s - 1][k], kqd[s - 1][k]) };
            q[k] = state.q[k] + fractions[s] * h * dq;
            qd[k] = state.qd[k] + fractions[s] * h * dqd;
        }
        let t = state.t + fractions[s] * h;
        stage_accel(model, data, t, q, qd, drive, Armature::StiffDamping(h), &mut kqd[s])?;
        kq[s].copy_from_slice(qd);
    }
    for k in 0..n {
        state.q[k] += h / 6.0 * (kq[0][k] + 2.0 * (kq[1][k] + kq[2][k]) + kq[3][k]);
        state.qd[k] += h / 6.0 * (kqd[0][k] + 2.0 * (kqd[1][k] + kqd[2][k]) + kqd[3][k]);
    }
    Ok(())
}

/// Hybrid dynamics at `state` under the saturated efforts of the last [`step`] (or of
/// [`set_effort`]) with passive forces acting: accelerations into `data.qdd`, actuator efforts
/// (the given ones, and those the prescribed joints need) into `data.tau`.
pub fn evaluate_state(
    model: &Model,
    data: &mut Data,
    state: &mut State,
    drive: &dyn Drive,
) -> Result<(), DynamicsError> {
    check_data(model, data)?;
    data.base = drive.base(state.t);
    data.lend(
        |s| &mut s.rhs,
        |data, passive| {
            crate::passive::passive_forces(model, &state.qd, passive);
            data.lend(
                |s| &mut s.u,
                |data, u| {
                    for k in 0..model.nv() {
                        u[k] = data.scratch.effort[k] + passive[k];
                    }
                    drive.prescribed(state.t, &mut state.q, &mut state.qd, u);
                    let sweep = Sweep { hybrid: true, bias: true, armature: Armature::None };
                    sweep_unchecked(model, data, &state.q, &state.qd, u, sweep)
                },
            )?;
            for k in 0..model.nv() {
                data.tau[k] -= passive[k];
            }
            Ok(())
        },
    )
}
