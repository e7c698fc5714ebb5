//! Forward and hybrid dynamics of several robots at once in SIMD lanes.
//!
//! The same world-convention ABA as [`crate::aba`], written on lane types (structure of arrays);
//! the scalar path is the reference it is tested against. The base is fixed at the world origin.
//! Two ways to fill the lanes: [`LaneData::set_lanes`] loads robots of one structure (states of
//! one robot, or four robots that differ only in their numbers: the dataset's lanes), and
//! [`LaneData::load_chain`] loads any serial chains, each lane's joints of its own kind and
//! actuation and its chain padded with absent bodies (the environments' lanes, [`hybrid_lanes`]).
//! A lane's result is the same bits whatever the other lanes hold and for any lane count `W`,
//! so a robot stepped alone (`W` = 1) and in a group of four give the same trajectory. On x86-64
//! CPUs with AVX2 the four-lane sweep runs in a build for them, chosen at run time.

mod evaluate;
mod integrate;
mod limits;
mod mass;
mod robot;
mod simd;
mod spatial;
mod step;
mod sweep;
mod vec3;

use crate::error::{DynamicsError, check_len};
use crate::model::{Actuation, Model};
pub use evaluate::evaluate_lanes;
pub use integrate::advance_lanes;
pub use robot::{LaneResults, LaneRobot};
use simd::L;
pub use simd::{Lanes, Width};
use spatial::{S6, Sym6};
pub use step::{damped_net_lanes, euler_step_lanes};
use sweep::{BodyPlan, LaneJoint};
use vec3::{M3, V3};

/// Number of robots stepped together.
pub const LANES: usize = 4;

/// Work space of the lane kernels for `W` robots (one per thread).
#[derive(Clone, Debug)]
pub struct LaneData<const W: usize>
where
    Lanes<W>: Width,
{
    rot: Vec<M3<W>>,
    trans: Vec<V3<W>>,
    axis: Vec<S6<W>>,
    v: Vec<S6<W>>,
    c: Vec<S6<W>>,
    /// Per body, its rigid inertia (world frame) and its articulated inertia.
    rigid: Vec<Sym6<W>>,
    ia: Vec<Sym6<W>>,
    pa: Vec<S6<W>>,
    u_col: Vec<S6<W>>,
    d_inv: Vec<L<W>>,
    u: Vec<L<W>>,
    a: Vec<S6<W>>,
    lanes_in: [Vec<L<W>>; 3],
    qdd: Vec<L<W>>,
    nv: usize,
    /// Per body: its parent, input row and per-lane joint kind and role.
    plan: Vec<BodyPlan<W>>,
    /// Per body, per lane: the joint placement in the parent (rotation, translation).
    rot0: Vec<M3<W>>,
    trans0: Vec<V3<W>>,
    /// Per body, per lane: mass, centre of mass and inertia about it, in the body frame.
    mass: Vec<L<W>>,
    com: Vec<V3<W>>,
    inertia: Vec<M3<W>>,
    /// Per body, per lane: extra inertia on the joint's diagonal (implicit damping).
    armature: Vec<L<W>>,
    gravity: V3<W>,
    /// Per lane, the model [`LaneData::load_chain`] last loaded (its id) and how (`hybrid`):
    /// loading it again changes nothing and is skipped. `None` after anything else wrote the lane.
    loaded: [Option<(u64, bool)>; W],
    /// The positions (per input row) the placements and articulated inertias were last
    /// computed at: a sweep at the same positions (bit for bit) reuses them while `factored`.
    factored_at: Vec<L<W>>,
    /// The placements and articulated inertias hold for `factored_at`; cleared whenever the
    /// robots, their plan or their armature change.
    factored: bool,
    /// The lanes whose singular articulated inertia is an error (the others' results are not
    /// read: a lane loaded with a robot that is not being stepped), and those the factorisation
    /// was checked for.
    checked: [bool; W],
    factored_checked: [bool; W],
}

/// The four-lane work space of [`aba_lanes`] and [`aba_batch`].
pub type BatchData = LaneData<LANES>;

impl<const W: usize> LaneData<W>
where
    Lanes<W>: Width,
{
    fn with_bodies(nb: usize, nv: usize) -> Self {
        Self {
            rot: vec![M3::default(); nb],
            trans: vec![V3::ZERO; nb],
            axis: vec![S6::ZERO; nb],
            v: vec![S6::ZERO; nb],
            c: vec![S6::ZERO; nb],
            rigid: vec![Sym6::default(); nb],
            ia: vec![Sym6::default(); nb],
            pa: vec![S6::ZERO; nb],
            u_col: vec![S6::ZERO; nb],
            d_inv: vec![L::ZERO; nb],
            u: vec![L::ZERO; nb],
            a: vec![S6::ZERO; nb],
            lanes_in: [vec![L::ZERO; nv], vec![L::ZERO; nv], vec![L::ZERO; nv]],
            qdd: vec![L::ZERO; nv],
            nv,
            plan: (0..nb).map(|i| absent_body(i.checked_sub(1))).collect(),
            rot0: vec![M3::splat(glam::DMat3::IDENTITY); nb],
            trans0: vec![V3::ZERO; nb],
            mass: vec![L::ZERO; nb],
            com: vec![V3::ZERO; nb],
            inertia: vec![M3::default(); nb],
            armature: vec![L::ZERO; nb],
            gravity: V3::ZERO,
            loaded: [None; W],
            factored_at: vec![L::ZERO; nv],
            factored: false,
            checked: [true; W],
            factored_checked: [false; W],
        }
    }

    /// Forgets the factorisation: the robots, their plan or their armature changed.
    fn forget_factorisation(&mut self) {
        self.factored = false;
    }

    /// Only the `lanes` marked report a singular articulated inertia until the next call (every
    /// lane by default): the others hold robots that are not being stepped, whose results are
    /// not read, and must not fail the sweep of those that are.
    pub(super) fn check_lanes(&mut self, lanes: [bool; W]) {
        self.checked = lanes;
    }

    /// Allocates the work space for `model`, every lane holding it.
    pub fn new(model: &Model) -> Self {
        let mut data = Self::with_bodies(model.n_bodies(), model.nv());
        data.set_plan(model);
        data.set_numbers(model, &[model; W]);
        data
    }

    /// Loads `W` robots into the lanes: every one must have the structure of the model this
    /// work space was made for (joint kinds, parents); their placements, inertias and gravity
    /// may differ. Then [`aba_lanes`] computes all of them at once.
    pub fn set_lanes(&mut self, structure: &Model, models: [&Model; W]) -> Result<(), DynamicsError> {
        let same = |m: &Model| {
            m.n_bodies() == structure.n_bodies()
                && m.nv() == structure.nv()
                && m.joints.iter().zip(&structure.joints).all(|(a, b)| a.kind == b.kind && a.parent == b.parent)
        };
        if self.nv != structure.nv() || self.v.len() != structure.n_bodies() || !models.iter().all(|m| same(m)) {
            return Err(DynamicsError::WrongData);
        }
        self.set_plan(structure);
        self.set_numbers(structure, &models);
        self.armature.fill(L::ZERO);
        self.loaded = [None; W];
        self.forget_factorisation();
        Ok(())
    }

    /// Every lane the structure of `model`, every movable joint free.
    fn set_plan(&mut self, model: &Model) {
        for (i, j) in model.joints.iter().enumerate() {
            let lane = LaneJoint { kind: Some(j.kind), prescribed: false };
            self.plan[i] = BodyPlan::new(j.parent, model.dof_of(i), [lane; W]);
        }
    }

    fn set_numbers(&mut self, structure: &Model, models: &[&Model; W]) {
        let lanes = |f: &dyn Fn(&Model) -> glam::DVec3| -> V3<W> { V3::from_lanes(models.map(f)) };
        for i in 0..structure.n_bodies() {
            self.rot0[i] = M3::from_lanes(models.map(|m| m.joints[i].placement.rot));
            self.trans0[i] = lanes(&|m| m.joints[i].placement.trans);
            self.mass[i] = L::new(models.map(|m| m.body_inertia(i).mass));
            self.com[i] = lanes(&|m| m.body_inertia(i).com);
            self.inertia[i] = M3::from_lanes(models.map(|m| m.body_inertia(i).inertia));
        }
        self.gravity = lanes(&|m| m.gravity);
    }

    /// Extra inertia on the diagonal of each degree of freedom, per lane (`armature[k][lane]`,
    /// kg·m² or kg): `h·damping` makes viscous damping implicit over a step `h`.
    pub fn set_armature(&mut self, structure: &Model, armature: &[[f64; W]]) -> Result<(), DynamicsError> {
        check_len("armature", armature.as_flattened(), W * structure.nv())?;
        self.loaded = [None; W];
        self.forget_factorisation();
        for i in 0..structure.n_bodies() {
            self.armature[i] = structure.dof_of(i).map_or(L::ZERO, |k| L::new(armature[k]));
        }
        Ok(())
    }
}
/// Forward dynamics of the four robots loaded by [`BatchData::set_lanes`]: per degree of freedom
/// `k`, `q[k]`, `qd[k]`, `tau[k]` (net efforts) and the result `qdd[k]` hold one value per lane.
/// Lanes do not interact: a lane's result is the same whatever the other lanes hold.
pub fn aba_lanes(
    structure: &Model,
    data: &mut BatchData,
    q: &[[f64; LANES]],
    qd: &[[f64; LANES]],
    tau: &[[f64; LANES]],
    qdd: &mut [[f64; LANES]],
) -> Result<(), DynamicsError> {
    let n = structure.nv();
    if data.nv != n || data.v.len() != structure.n_bodies() {
        return Err(DynamicsError::WrongData);
    }
    sweep_rows(data, [("q", q), ("qd", qd), ("tau", tau)], qdd, true)
}

/// Rigid-body forward dynamics of `rows` states of one robot on a fixed base: `q`, `qd`, `tau`
/// and `qdd` are row-major `rows × nv`. Equal to [`crate::aba`] row by row up to rounding.
pub fn aba_batch(
    model: &Model,
    data: &mut BatchData,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<(), DynamicsError> {
    let n = model.nv();
    if data.nv != n || data.v.len() != model.n_bodies() {
        return Err(DynamicsError::WrongData);
    }
    let rows = q.len() / n.max(1);
    for (what, s) in [("q", q), ("qd", qd), ("tau", tau)] {
        check_len(what, s, rows * n)?;
    }
    check_len("qdd", qdd, rows * n)?;
    for first in (0..rows).step_by(LANES) {
        // Row starts of the four lanes; a short last chunk repeats its last row.
        let starts: [usize; LANES] = std::array::from_fn(|lane| (first + lane).min(rows - 1) * n);
        for (dst, src) in data.lanes_in.iter_mut().zip([q, qd, tau]) {
            let lanes = starts.map(|s| &src[s..s + n]);
            for (k, d) in dst.iter_mut().enumerate() {
                *d = L::new([lanes[0][k], lanes[1][k], lanes[2][k], lanes[3][k]]);
            }
        }
        sweep(data, true)?;
        for lane in 0..LANES.min(rows - first) {
            for k in 0..n {
                qdd[(first + lane) * n + k] = data.qdd[k].to_array()[lane];
            }
        }
    }
    Ok(())
}

/// The positions' part of the sweep (placements, articulated inertias) unless the last sweep
/// was at the same positions, bit for bit, and nothing changed since; then the rest. With
/// `bias` false, velocities and gravity are left out: the accelerations answer the efforts
/// (or prescribed accelerations) of `lanes_in[2]` alone.
fn sweep<const W: usize>(data: &mut LaneData<W>, bias: bool) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    run_passes(data, Some(bias))
}

/// Only the positions' part of [`sweep`] (reused as it would be): the placements, joint axes
/// and rigid and articulated inertias at `lanes_in[0]`.
fn factorise<const W: usize>(data: &mut LaneData<W>) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    run_passes(data, None)
}

/// The positions' part unless it holds already, then with `solve` = `Some(bias)` the rest of
/// the sweep.
fn run_passes<const W: usize>(data: &mut LaneData<W>, solve: Option<bool>) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    let same_bits = |a: &L<W>, b: &L<W>| a.0.iter().zip(&b.0).all(|(x, y)| x.to_bits() == y.to_bits());
    let at_same = data.factored_at.iter().zip(&data.lanes_in[0]).all(|(a, b)| same_bits(a, b));
    let checked_then = data.checked.iter().zip(&data.factored_checked).all(|(&now, &then)| !now || then);
    let factored = data.factored && at_same && checked_then;
    // Unset while the positions' part runs: a failure leaves nothing to reuse.
    data.factored = false;
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has the features the function is compiled for (checked just above).
        return unsafe { sweep_avx2(data, factored, solve) };
    }
    sweep_generic(data, factored, solve)
}

/// The sweep compiled for AVX2: the lane operations inline into 256-bit instructions, and a
/// single lane gets SSE4.1 rounding (a libm call per angle without); no FMA contraction, so
/// the bits are those of every other build.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sweep_avx2<const W: usize>(
    data: &mut LaneData<W>,
    factored: bool,
    solve: Option<bool>,
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    sweep_generic(data, factored, solve)
}

#[inline(always)]
fn sweep_generic<const W: usize>(
    data: &mut LaneData<W>,
    factored: bool,
    solve: Option<bool>,
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    if !factored {
        sweep::placements(data);
        sweep::articulated_inertias(data)?;
        data.factored_at.copy_from_slice(&data.lanes_in[0]);
        data.factored_checked = data.checked;
    }
    data.factored = true;
    let Some(bias) = solve else { return Ok(()) };
    if bias {
        sweep::velocities(data);
        sweep::backward_pass(data);
    } else {
        sweep::impulse_backward_pass(data);
    }
    sweep::accelerations(data, bias);
    Ok(())
}

/// A body that no lane has (yet): no joint, no mass.
fn absent_body<const W: usize>(parent: Option<usize>) -> BodyPlan<W> {
    BodyPlan::new(parent, None, [LaneJoint { kind: None, prescribed: false }; W])
}

impl<const W: usize> LaneData<W>
where
    Lanes<W>: Width,
{
    /// Work space for serial chains of at most `bodies` bodies (body `i`'s parent is `i − 1`),
    /// every lane empty until [`LaneData::load_chain`]. Inputs and outputs have one row per body.
    pub fn for_chains(bodies: usize) -> Self {
        let mut data = Self::with_bodies(bodies, bodies);
        for (i, plan) in data.plan.iter_mut().enumerate() {
            plan.input = Some(i);
        }
        data
    }

    /// Loads `model`, a serial chain of at most [`LaneData::for_chains`]' bodies, into `lane`;
    /// the bodies past its own are absent. With `hybrid`, its motion-controlled joints follow the
    /// prescribed accelerations of [`hybrid_lanes`]; otherwise every movable joint is free.
    /// Returns [`DynamicsError::WrongData`] for a model that does not fit. Loading the model the
    /// lane already holds the same way (the same [`Model::new`] result or a clone of it) costs
    /// nothing: an environment's robot stays in its lane from step to step.
    pub fn load_chain(&mut self, lane: usize, model: &Model, hybrid: bool) -> Result<(), DynamicsError> {
        let nb = model.n_bodies();
        let chain = model.joints.iter().enumerate().all(|(i, j)| j.parent == i.checked_sub(1));
        if lane >= W || nb > self.plan.len() || !chain || self.nv != self.plan.len() {
            return Err(DynamicsError::WrongData);
        }
        if self.loaded[lane] == Some((model.id, hybrid)) {
            return Ok(());
        }
        self.loaded[lane] = Some((model.id, hybrid));
        self.forget_factorisation();
        for (i, plan) in self.plan.iter_mut().enumerate() {
            let joint = model.joints.get(i);
            let prescribed = hybrid && joint.is_some_and(|j| j.actuation == Actuation::Motion);
            *plan = plan.with_lane(lane, LaneJoint { kind: joint.map(|j| j.kind), prescribed });
            let set = |x: &mut L<W>, v: f64| x.0[lane] = v;
            let set3 = |x: &mut V3<W>, v: glam::DVec3| set3_lane(x, lane, v);
            let set33 = |x: &mut M3<W>, m: glam::DMat3| {
                for (c, v) in x.c.iter_mut().zip([m.x_axis, m.y_axis, m.z_axis]) {
                    set3(c, v);
                }
            };
            let (rot, trans) =
                joint.map_or((glam::DMat3::IDENTITY, glam::DVec3::ZERO), |j| (j.placement.rot, j.placement.trans));
            set33(&mut self.rot0[i], rot);
            set3(&mut self.trans0[i], trans);
            let body = (i < nb).then(|| model.body_inertia(i));
            set(&mut self.mass[i], body.map_or(0.0, |b| b.mass));
            set3(&mut self.com[i], body.map_or(glam::DVec3::ZERO, |b| b.com));
            set33(&mut self.inertia[i], body.map_or(glam::DMat3::ZERO, |b| b.inertia));
            set(&mut self.armature[i], 0.0);
        }
        set3_lane(&mut self.gravity, lane, model.gravity);
        Ok(())
    }
}

fn set3_lane<const W: usize>(x: &mut V3<W>, lane: usize, v: glam::DVec3)
where
    Lanes<W>: Width,
{
    (x.x.0[lane], x.y.0[lane], x.z.0[lane]) = (v.x, v.y, v.z);
}

/// Hybrid dynamics of the chains loaded by [`LaneData::load_chain`]: per body row `i` and lane
/// `l`, `q[i][l]`, `qd[i][l]` the joint's position and velocity and `u[i][l]` its net effort
/// (N·m or N) if it is free or its prescribed acceleration (rad/s² or m/s²) if it is
/// motion-controlled; `qdd[i][l]` the result (0 for fixed and absent joints). Rows past a lane's
/// own bodies are ignored. Each lane equals [`crate::hybrid_dynamics`] of its robot up to
/// rounding, and is the same bits for any `W` and whatever the other lanes hold.
pub fn hybrid_lanes<const W: usize>(
    data: &mut LaneData<W>,
    q: &[[f64; W]],
    qd: &[[f64; W]],
    u: &[[f64; W]],
    qdd: &mut [[f64; W]],
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    check_chains(data)?;
    sweep_rows(data, [("q", q), ("qd", qd), ("u", u)], qdd, true)
}

/// The joints' velocity responses to impulses on the chains loaded by [`LaneData::load_chain`]
/// at positions `q` (as [`hybrid_lanes`]): per body row `i` and lane `l`, `impulse[i][l]` an
/// impulse on a free joint (N·m·s or N·s; 0 on motion-controlled, fixed and absent rows, whose
/// joints are held) and `dqd[i][l]` the velocity change it causes (rad/s or m/s): the
/// bias-free hybrid dynamics, without gravity or velocities. At the positions of the last
/// sweep it costs only the solve: a unit impulse gives a column of the free joints' inverse
/// mass matrix for the price of one pass out and back.
pub(crate) fn impulse_response_lanes<const W: usize>(
    data: &mut LaneData<W>,
    q: &[[f64; W]],
    impulse: &[[f64; W]],
    dqd: &mut [[f64; W]],
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    check_chains(data)?;
    sweep_rows(data, [("q", q), ("qd", q), ("impulse", impulse)], dqd, false)
}

/// [`DynamicsError::WrongData`] unless `data` was made by [`LaneData::for_chains`].
fn check_chains<const W: usize>(data: &LaneData<W>) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    let n = data.plan.len();
    if data.nv != n || data.plan.iter().enumerate().any(|(i, p)| p.input != Some(i)) {
        return Err(DynamicsError::WrongData);
    }
    Ok(())
}

/// Checks that the three named lane inputs (one row of `W` values per input row of `data`) and
/// `qdd` have `data`'s rows, loads the inputs, sweeps (with velocities and gravity if `bias`)
/// and writes the accelerations to `qdd`.
fn sweep_rows<const W: usize>(
    data: &mut LaneData<W>,
    inputs: [(&'static str, &[[f64; W]]); 3],
    qdd: &mut [[f64; W]],
    bias: bool,
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    let rows = data.nv;
    for (what, s) in inputs {
        check_len(what, s.as_flattened(), W * rows)?;
    }
    check_len("qdd", qdd.as_flattened(), W * rows)?;
    for (dst, (_, src)) in data.lanes_in.iter_mut().zip(inputs) {
        for (d, s) in dst.iter_mut().zip(src) {
            *d = L::new(*s);
        }
    }
    sweep(data, bias)?;
    for (out, x) in qdd.iter_mut().zip(&data.qdd) {
        *out = x.to_array();
    }
    Ok(())
}
