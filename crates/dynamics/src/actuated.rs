//! Dynamics in terms of the actuators: the efforts a joint's actuator applies, with the joints'
//! passive forces (viscous damping, Coulomb friction; see [`passive_forces`]) acting as well.
//! The rigid-body algorithms ([`crate::aba`], [`crate::rnea`], [`crate::hybrid_dynamics`]) take
//! the *net* joint effort; these take and give the *actuator* effort, which is what a robot's
//! motors apply and what its torque sensors read. Efforts are N·m (revolute) or N (prismatic),
//! indexed by degree of freedom; nothing here allocates.

use crate::aba::{aba, hybrid_dynamics};
use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::lanes::{BatchData, LANES, aba_batch};
use crate::model::{Actuation, MAX_BODIES, Model};
use crate::passive::passive_forces;
use crate::rnea::rnea;

/// Net joint efforts `net = effort + passive(qd)` of every degree of freedom (`qd`, `effort`,
/// `net` of length `nv`): what the rigid-body algorithms take.
pub fn net_efforts(model: &Model, qd: &[f64], effort: &[f64], net: &mut [f64]) {
    passive_forces(model, qd, net);
    for (x, e) in net.iter_mut().zip(effort) {
        *x += e;
    }
}

/// Forward dynamics under actuator efforts: `qdd = ABA(q, qd, effort + passive(qd))`, every joint
/// free (rad/s² or m/s², length `nv`).
pub fn actuated_forward<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    effort: &[f64],
) -> Result<&'a [f64], DynamicsError> {
    let n = model.nv();
    check_len("qd", qd, n)?;
    check_len("tau", effort, n)?;
    let mut net = [0.0; MAX_BODIES];
    net_efforts(model, qd, effort, &mut net[..n]);
    aba(model, data, q, qd, &net[..n])
}

/// Inverse dynamics in actuator efforts: the efforts the actuators must apply for `qdd` at
/// `(q, qd)`, `RNEA(q, qd, qdd) − passive(qd)` (length `nv`, in `data.tau`).
pub fn actuated_inverse<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'a [f64], DynamicsError> {
    rnea(model, data, q, qd, qdd)?;
    let mut passive = [0.0; MAX_BODIES];
    let passive = &mut passive[..model.nv()];
    passive_forces(model, qd, passive);
    for (t, p) in data.tau.iter_mut().zip(passive.iter()) {
        *t -= p;
    }
    Ok(&data.tau)
}

/// Hybrid dynamics in actuator efforts: `u` holds the actuator effort of each effort-controlled
/// joint and the prescribed acceleration of each motion-controlled one. On return `data.qdd`
/// holds every joint's acceleration and `data.tau` every joint's actuator effort (the given
/// ones, and those the motion-controlled joints need against their passive forces).
pub fn actuated_hybrid(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], u: &[f64]) -> Result<(), DynamicsError> {
    let n = model.nv();
    check_len("qd", qd, n)?;
    check_len("u", u, n)?;
    let (mut net, mut passive) = ([0.0; MAX_BODIES], [0.0; MAX_BODIES]);
    passive_forces(model, qd, &mut passive[..n]);
    let effort_controlled = |k: usize| model.joint_of_dof(k).actuation == Actuation::Effort;
    for k in 0..n {
        net[k] = if effort_controlled(k) { u[k] + passive[k] } else { u[k] };
    }
    hybrid_dynamics(model, data, q, qd, &net[..n])?;
    for k in 0..n {
        data.tau[k] = if effort_controlled(k) { u[k] } else { data.tau[k] - passive[k] };
    }
    Ok(())
}

/// [`actuated_forward`] of `rows` states of one robot on a fixed base, four at a time in the SIMD
/// lanes of [`aba_batch`]: `q`, `qd`, `effort` and `qdd` are row-major `rows × nv`. Equal to
/// [`actuated_forward`] row by row up to rounding; a row's result does not depend on the others.
pub fn actuated_forward_batch(
    model: &Model,
    data: &mut BatchData,
    q: &[f64],
    qd: &[f64],
    effort: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    if n == 0 {
        return Ok(());
    }
    let rows = q.len() / n;
    for (what, s) in [("q", q), ("qd", qd), ("tau", effort)] {
        check_len(what, s, rows * n)?;
    }
    check_len("qdd", qdd, rows * n)?;
    let mut net = [0.0; LANES * MAX_BODIES];
    for first in (0..rows).step_by(LANES) {
        let span = first * n..(first + LANES).min(rows) * n;
        let net = &mut net[..span.len()];
        for ((x, v), e) in
            net.chunks_exact_mut(n).zip(qd[span.clone()].chunks_exact(n)).zip(effort[span.clone()].chunks_exact(n))
        {
            net_efforts(model, v, e, x);
        }
        aba_batch(model, data, &q[span.clone()], &qd[span.clone()], net, &mut qdd[span])?;
    }
    Ok(())
}

/// The partial derivatives of [`actuated_inverse`] at `(q, qd, qdd)`: those of
/// [`crate::rnea_derivatives`] with the viscous damping on the diagonal of `dtau_dqd` (Coulomb
/// friction `friction·sign(q̇)` is flat off `q̇ = 0` and jumps at it: its derivative is taken as
/// 0 everywhere). Row-major `nv × nv` each (row: the effort; column: the variable). Leaves the
/// mass matrix (`∂τ/∂q̈`) in `data.mass_matrix`.
pub fn actuated_inverse_derivatives(
    model: &Model,
    data: &mut Data,
    x: (&[f64], &[f64], &[f64]),
    dtau_dq: &mut [f64],
    dtau_dqd: &mut [f64],
) -> Result<(), DynamicsError> {
    crate::rnea_derivatives(model, data, x, dtau_dq, dtau_dqd)?;
    let n = model.nv();
    for (i, j) in model.joints.iter().enumerate() {
        if let Some(k) = model.dof_of(i) {
            dtau_dqd[k * n + k] += j.damping;
        }
    }
    Ok(())
}

/// The partial derivatives of [`actuated_forward`] at `(q, qd, effort)`: `dqdd_dq`, `dqdd_dqd`
/// and `dqdd_deffort` (= M⁻¹), row-major `nv × nv` each (row: the acceleration; column: the
/// variable). From the inverse dynamics at the accelerations `qdd` the efforts give,
/// `∂q̈/∂x = −M⁻¹ ∂τ/∂x` for `x` = `q`, `q̇` ([`actuated_inverse_derivatives`]: damping included,
/// Coulomb friction's derivative taken as 0), as Pinocchio's `computeABADerivatives` does.
/// Leaves the accelerations in `data.qdd`.
pub fn actuated_forward_derivatives(
    model: &Model,
    data: &mut Data,
    (q, qd, effort): (&[f64], &[f64], &[f64]),
    [dqdd_dq, dqdd_dqd, dqdd_deffort]: [&mut [f64]; 3],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    check_len("dqdd_deffort", dqdd_deffort, n * n)?;
    let mut qdd = [0.0; MAX_BODIES];
    qdd[..n].copy_from_slice(actuated_forward(model, data, q, qd, effort)?);
    // The inverse derivatives leave the mass matrix in data.mass_matrix.
    actuated_inverse_derivatives(model, data, (q, qd, &qdd[..n]), dqdd_dq, dqdd_dqd)?;
    crate::cholesky_in_place(&mut data.mass_matrix, n)?;
    // Column j of each: M⁻¹ times −∂τ/∂q_j, −∂τ/∂q̇_j and the unit vector e_j.
    dqdd_deffort.fill(0.0);
    for j in 0..n {
        dqdd_deffort[j * n + j] = 1.0;
    }
    for (target, sign) in [(dqdd_dq, -1.0), (dqdd_dqd, -1.0), (dqdd_deffort, 1.0)] {
        solve_columns(&data.mass_matrix, n, target, sign);
    }
    data.qdd.copy_from_slice(&qdd[..n]);
    Ok(())
}

/// Replaces every column `x` of `target` (row-major, `n` rows) with `M⁻¹·(sign·x)`, `factor`
/// the Cholesky factor of `M` (`n × n`).
fn solve_columns(factor: &[f64], n: usize, target: &mut [f64], sign: f64) {
    let width = target.len() / n.max(1);
    let mut column = [0.0; MAX_BODIES];
    for j in 0..width {
        for k in 0..n {
            column[k] = sign * target[k * width + j];
        }
        crate::cholesky_solve(factor, n, &mut column[..n]);
        for k in 0..n {
            target[k * width + j] = column[k];
        }
    }
}

/// The derivatives of [`actuated_inverse`] at `(q, qd, qdd)` with respect to the standard
/// inertial parameters ([`crate::inertial_parameters`]) and the joints' viscous damping:
/// `dtau_dparameters`, row-major `nv × 10·n_bodies` (the [`crate::regressor`]: the efforts are
/// linear in the parameters), and `dtau_ddamping`, `nv × nv` (`diag(q̇)`, by degree of freedom).
pub fn actuated_inverse_parameter_derivatives(
    model: &Model,
    data: &mut Data,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    dtau_dparameters: &mut [f64],
    dtau_ddamping: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    check_len("dtau_dparameters", dtau_dparameters, n * crate::PARAMS_PER_BODY * model.n_bodies())?;
    check_len("dtau_ddamping", dtau_ddamping, n * n)?;
    dtau_dparameters.copy_from_slice(crate::regressor(model, data, q, qd, qdd)?);
    dtau_ddamping.fill(0.0);
    for k in 0..n {
        dtau_ddamping[k * n + k] = qd[k];
    }
    Ok(())
}

/// The derivatives of [`actuated_forward`] at `(q, qd, effort)` with respect to the standard
/// inertial parameters and the joints' damping: `dqdd_dparameters = −M⁻¹·Y(q, q̇, q̈)`
/// (row-major `nv × 10·n_bodies`) and `dqdd_ddamping = −M⁻¹·diag(q̇)` (`nv × nv`), at the
/// accelerations `q̈` the efforts give (left in `data.qdd`).
pub fn actuated_forward_parameter_derivatives(
    model: &Model,
    data: &mut Data,
    (q, qd, effort): (&[f64], &[f64], &[f64]),
    dqdd_dparameters: &mut [f64],
    dqdd_ddamping: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    let mut qdd = [0.0; MAX_BODIES];
    qdd[..n].copy_from_slice(actuated_forward(model, data, q, qd, effort)?);
    actuated_inverse_parameter_derivatives(model, data, (q, qd, &qdd[..n]), dqdd_dparameters, dqdd_ddamping)?;
    crate::crba(model, data, q)?;
    crate::cholesky_in_place(&mut data.mass_matrix, n)?;
    for target in [dqdd_dparameters, dqdd_ddamping] {
        solve_columns(&data.mass_matrix, n, target, -1.0);
    }
    data.qdd.copy_from_slice(&qdd[..n]);
    Ok(())
}

/// The partial derivatives of [`actuated_hybrid`] at `(q, qd, u)` (`u`: the actuator effort of
/// each effort-controlled joint, the prescribed acceleration of each motion-controlled one), in
/// `out`: `[dqdd_dq, dqdd_dqd, dqdd_du, dtau_dq, dtau_dqd, dtau_du]`, each row-major `nv × nv`
/// (row: the output of a degree of freedom, column: the variable). For the free joints `f` and
/// the prescribed `p`, with `A_x` the derivatives of [`actuated_inverse`] at the accelerations
/// the hybrid dynamics give: `∂q̈_f/∂x = −M_ff⁻¹ A_x,f` (`x` = `q`, `q̇`), `∂q̈_f/∂u_f = M_ff⁻¹`,
/// `∂q̈_f/∂u_p = −M_ff⁻¹ M_fp`, `∂q̈_p/∂u_p = 1`; `τ_f = u_f`; `∂τ_p = A_x,p + M_pf ∂q̈_f` (and
/// `+ M_pp` in `u_p`). Coulomb friction's derivative is taken as 0. Allocates its work space.
pub fn actuated_hybrid_derivatives(
    model: &Model,
    data: &mut Data,
    (q, qd, u): (&[f64], &[f64], &[f64]),
    out: [&mut [f64]; 6],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    for (name, m) in ["dqdd_dq", "dqdd_dqd", "dqdd_du", "dtau_dq", "dtau_dqd", "dtau_du"].iter().zip(&out) {
        check_len(name, m, n * n)?;
    }
    actuated_hybrid(model, data, q, qd, u)?;
    let (qdd, tau) = (data.qdd.clone(), data.tau.clone());
    let [dqdd_dq, dqdd_dqd, dqdd_du, dtau_dq, dtau_dqd, dtau_du] = out;
    // A_q and A_qd into the efforts' blocks; the mass matrix is left in data.mass_matrix.
    actuated_inverse_derivatives(model, data, (q, qd, &qdd), dtau_dq, dtau_dqd)?;
    let free = FreeBlock::new(model, data.mass_matrix.clone())?;
    free.accelerations([&*dtau_dq, &*dtau_dqd], [dqdd_dq, dqdd_dqd, dqdd_du]);
    free.efforts([&*dqdd_dq, &*dqdd_dqd, &*dqdd_du], [dtau_dq, dtau_dqd, dtau_du]);
    data.qdd.copy_from_slice(&qdd);
    data.tau.copy_from_slice(&tau);
    Ok(())
}

/// The free (effort-controlled) degrees of freedom of a hybrid-dynamics call, the mass matrix
/// and the Cholesky factor of its free block `M_ff`.
struct FreeBlock {
    n: usize,
    free: Vec<bool>,
    index: Vec<usize>,
    mass: Vec<f64>,
    factor: Vec<f64>,
}

impl FreeBlock {
    fn new(model: &Model, mass: Vec<f64>) -> Result<Self, DynamicsError> {
        let n = model.nv();
        let free: Vec<bool> = (0..n).map(|k| model.joint_of_dof(k).actuation == Actuation::Effort).collect();
        let index: Vec<usize> = (0..n).filter(|&k| free[k]).collect();
        let mut factor: Vec<f64> =
            index.iter().flat_map(|&a| index.iter().map(move |&b| (a, b))).map(|(a, b)| mass[a * n + b]).collect();
        crate::cholesky_in_place(&mut factor, index.len())?;
        Ok(Self { n, free, index, mass, factor })
    }

    /// `column[f] = M_ff⁻¹ rhs(f)` on the free dofs; the others left as they are.
    fn solve(&self, rhs: impl Fn(usize) -> f64, column: &mut [f64]) {
        let mut free_part = [0.0; MAX_BODIES];
        let free_part = &mut free_part[..self.index.len()];
        for (x, &k) in free_part.iter_mut().zip(&self.index) {
            *x = rhs(k);
        }
        crate::cholesky_solve(&self.factor, self.index.len(), free_part);
        for (&k, &v) in self.index.iter().zip(free_part.iter()) {
            column[k] = v;
        }
    }

    /// The accelerations' derivatives from `A_q`, `A_qd`: free rows `−M_ff⁻¹ A_x,f`, and in `u`
    /// `M_ff⁻¹` (free columns) or `−M_ff⁻¹ M_fp` with 1 at the prescribed dof (prescribed ones).
    fn accelerations(&self, [a_q, a_qd]: [&[f64]; 2], [dq, dqd, du]: [&mut [f64]; 3]) {
        let n = self.n;
        let mut column = vec![0.0; n];
        for j in 0..n {
            for (source, target) in [(a_q, &mut *dq), (a_qd, &mut *dqd)] {
                column.fill(0.0);
                self.solve(|k| -source[k * n + j], &mut column);
                (0..n).for_each(|k| target[k * n + j] = column[k]);
            }
            column.fill(0.0);
            if self.free[j] {
                self.solve(|k| f64::from(u8::from(k == j)), &mut column);
            } else {
                self.solve(|k| -self.mass[k * n + j], &mut column);
                column[j] = 1.0;
            }
            (0..n).for_each(|k| du[k * n + j] = column[k]);
        }
    }

    /// The efforts' derivatives: the given efforts of the free joints (identity in `u`), and for
    /// the prescribed ones `A_x,p + M_pf ∂q̈_f/∂x` (`+ M_pp` in `u_p`), `A_x` already in `dq`, `dqd`.
    fn efforts(&self, [qdd_q, qdd_qd, qdd_u]: [&[f64]; 3], [dq, dqd, du]: [&mut [f64]; 3]) {
        let n = self.n;
        for k in 0..n {
            for j in 0..n {
                let coupled = |d: &[f64]| self.index.iter().map(|&m| self.mass[k * n + m] * d[m * n + j]).sum::<f64>();
                if self.free[k] {
                    dq[k * n + j] = 0.0;
                    dqd[k * n + j] = 0.0;
                    du[k * n + j] = f64::from(u8::from(k == j));
                } else {
                    dq[k * n + j] += coupled(qdd_q);
                    dqd[k * n + j] += coupled(qdd_qd);
                    du[k * n + j] = coupled(qdd_u) + if self.free[j] { 0.0 } else { self.mass[k * n + j] };
                }
            }
        }
    }
}
