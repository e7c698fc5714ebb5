//! Preallocated work space for the algorithms: one `Data` per model and thread.

use crate::inertia::SymMat6;
use crate::model::Model;
use crate::spatial::{Force, Motion, Transform};
use glam::DVec3;

/// Motion of the robot's base (the frame the first joints are placed in).
///
/// The base may move on a prescribed trajectory; a fixed base is [`BaseMotion::FIXED`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseMotion {
    /// `world_m_base`.
    pub pose: Transform,
    /// Spatial velocity of the base, in base coordinates.
    pub velocity: Motion,
    /// Spatial acceleration of the base, in base coordinates (gravity not included).
    pub acceleration: Motion,
}

impl Default for BaseMotion {
    fn default() -> Self {
        Self::FIXED
    }
}

impl BaseMotion {
    /// A base at rest at the world origin.
    pub const FIXED: Self = Self { pose: Transform::IDENTITY, velocity: Motion::ZERO, acceleration: Motion::ZERO };

    /// Builds a base motion from classical world-frame quantities: pose, angular velocity ω
    /// (rad/s), velocity of the base origin (m/s), angular acceleration (rad/s²) and classical
    /// acceleration of the base origin (m/s²).
    pub fn from_world(pose: Transform, omega: DVec3, velocity: DVec3, alpha: DVec3, acceleration: DVec3) -> Self {
        let rt = pose.rot.transpose();
        let (w, v) = (rt * omega, rt * velocity);
        let (dw, a) = (rt * alpha, rt * acceleration);
        // Spatial acceleration = classical acceleration of the origin − ω × v.
        Self { pose, velocity: Motion::new(w, v), acceleration: Motion::new(dw, a - w.cross(v)) }
    }
}

/// Work space and results of the algorithms. Create it with [`Data::new`] for one model; the
/// algorithms check sizes at entry and never allocate.
#[derive(Clone, Debug)]
pub struct Data {
    /// Motion of the base; set it before calling an algorithm (default: fixed at the origin).
    pub base: BaseMotion,
    /// Per body: `parent_m_body` at the last `q`.
    pub parent_m_body: Vec<Transform>,
    /// Per body: `world_m_body` at the last `q`.
    pub world_m_body: Vec<Transform>,
    /// `world_m_tool` at the last `q`.
    pub world_m_tool: Transform,
    /// Per body: spatial velocity in body coordinates.
    pub v: Vec<Motion>,
    /// Per body: spatial acceleration in body coordinates. After RNEA it includes the fictitious
    /// upward acceleration that stands for gravity; after [`crate::forward_accelerations`] it does not.
    pub a: Vec<Motion>,
    /// Per body: force transmitted from the parent (RNEA) in body coordinates.
    pub f: Vec<Force>,
    /// Joint accelerations (length `nv`).
    pub qdd: Vec<f64>,
    /// Joint efforts (length `nv`).
    pub tau: Vec<f64>,
    /// Joint-space mass matrix, row-major `nv × nv` (from [`crate::crba`]).
    pub mass_matrix: Vec<f64>,
    /// Inertial-parameter regressor, row-major `nv × (10·n_bodies)` (from [`crate::regressor`];
    /// empty until its first call).
    pub regressor: Vec<f64>,
    pub(crate) ia: Vec<SymMat6>,
    /// Per body, world coordinates (ABA): joint axis, velocity, acceleration.
    pub(crate) axis: Vec<Motion>,
    pub(crate) ov: Vec<Motion>,
    pub(crate) oa: Vec<Motion>,
    pub(crate) pa: Vec<Force>,
    pub(crate) c: Vec<Motion>,
    pub(crate) u_col: Vec<Force>,
    pub(crate) d_inv: Vec<f64>,
    pub(crate) u: Vec<f64>,
    pub(crate) scratch: Scratch,
}

/// Buffers of length `nv` used by the integrators and the passive-force solves.
#[derive(Clone, Debug)]
pub(crate) struct Scratch {
    pub(crate) qd: Vec<f64>,
    pub(crate) u: Vec<f64>,
    pub(crate) effort: Vec<f64>,
    pub(crate) rhs: Vec<f64>,
    pub(crate) impulse: Vec<f64>,
    pub(crate) response: Vec<f64>,
    pub(crate) column: Vec<f64>,
    /// Per dof, which limit it was put back on at the end of the last substep.
    pub(crate) snapped: Vec<Snap>,
    pub(crate) rk4: Rk4Work,
    pub(crate) exp: crate::exponential::Modes,
}

/// RK4's work space: the four stages' slopes of `q` and `qd` and the stage state.
#[derive(Clone, Debug, Default)]
pub(crate) struct Rk4Work {
    pub(crate) k_q: [Vec<f64>; 4],
    pub(crate) k_qd: [Vec<f64>; 4],
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
}

impl Data {
    /// Allocates the work space for `model`.
    pub fn new(model: &Model) -> Self {
        let mut data = Self::empty();
        data.fit(model);
        data
    }

    /// A work space that fits no model yet (see [`Data::fit`]); allocates nothing.
    pub fn empty() -> Self {
        Self {
            base: BaseMotion::FIXED,
            parent_m_body: Vec::new(),
            world_m_body: Vec::new(),
            world_m_tool: Transform::IDENTITY,
            v: Vec::new(),
            a: Vec::new(),
            f: Vec::new(),
            qdd: Vec::new(),
            tau: Vec::new(),
            mass_matrix: Vec::new(),
            regressor: Vec::new(),
            ia: Vec::new(),
            axis: Vec::new(),
            ov: Vec::new(),
            oa: Vec::new(),
            pa: Vec::new(),
            c: Vec::new(),
            u_col: Vec::new(),
            d_inv: Vec::new(),
            u: Vec::new(),
            scratch: Scratch {
                qd: Vec::new(),
                u: Vec::new(),
                effort: Vec::new(),
                rhs: Vec::new(),
                impulse: Vec::new(),
                response: Vec::new(),
                column: Vec::new(),
                snapped: Vec::new(),
                rk4: Rk4Work::default(),
                exp: crate::exponential::Modes::default(),
            },
        }
    }

    /// Makes this work space what [`Data::new`] gives for `model` (sizes and values, the base
    /// fixed at the origin, no regressor), reusing its buffers: it allocates only to grow past
    /// the largest model it has fitted. One work space then serves models of any size in turn
    /// (one per thread), and what a call computes never depends on the model before.
    pub fn fit(&mut self, model: &Model) {
        self.fit_sizes(model.n_bodies(), model.nv());
    }

    /// Grows this work space's buffers to serve models of up to `bodies` bodies and `dofs`
    /// degrees of freedom without allocating (all but the regressor's, which only the
    /// identification code fills). Its contents are then those of an unfitted space:
    /// [`Data::fit`] it to a model before use.
    pub fn reserve(&mut self, bodies: usize, dofs: usize) {
        self.fit_sizes(bodies, dofs);
    }

    /// [`Data::fit`] by sizes: `nb` bodies, `nv` degrees of freedom.
    fn fit_sizes(&mut self, nb: usize, nv: usize) {
        fn refill<T: Clone>(buffer: &mut Vec<T>, len: usize, value: T) {
            buffer.clear();
            buffer.resize(len, value);
        }
        self.base = BaseMotion::FIXED;
        self.world_m_tool = Transform::IDENTITY;
        for x in [&mut self.parent_m_body, &mut self.world_m_body] {
            refill(x, nb, Transform::IDENTITY);
        }
        for m in [&mut self.v, &mut self.a, &mut self.axis, &mut self.ov, &mut self.oa, &mut self.c] {
            refill(m, nb, Motion::ZERO);
        }
        for f in [&mut self.f, &mut self.pa, &mut self.u_col] {
            refill(f, nb, Force::ZERO);
        }
        refill(&mut self.ia, nb, SymMat6::ZERO);
        let s = &mut self.scratch;
        for x in [&mut self.d_inv, &mut self.u] {
            refill(x, nb, 0.0);
        }
        for x in [&mut self.qdd, &mut self.tau, &mut s.qd, &mut s.u, &mut s.effort, &mut s.rhs, &mut s.impulse] {
            refill(x, nv, 0.0);
        }
        refill(&mut s.column, nv, 0.0);
        refill(&mut s.snapped, nv, Snap::None);
        let rk4 = &mut s.rk4;
        for x in rk4.k_q.iter_mut().chain(rk4.k_qd.iter_mut()).chain([&mut rk4.q, &mut rk4.qd]) {
            refill(x, nv, 0.0);
        }
        for x in [&mut self.mass_matrix, &mut s.response] {
            refill(x, nv * nv, 0.0);
        }
        self.regressor.clear();
        s.exp = crate::exponential::Modes::default();
    }

    /// Runs `f` with the scratch buffer `pick` chooses lent out of this work space, so that `f`
    /// can use both at once; the buffer is put back whatever `f` returns (an early `?` in `f`
    /// cannot lose it).
    pub(crate) fn lend<B: Default, T>(
        &mut self,
        pick: fn(&mut Scratch) -> &mut B,
        f: impl FnOnce(&mut Data, &mut B) -> T,
    ) -> T {
        let mut buffer = std::mem::take(pick(&mut self.scratch));
        let out = f(self, &mut buffer);
        *pick(&mut self.scratch) = buffer;
        out
    }

    /// True when this work space was made for a model of this size.
    pub fn fits(&self, model: &Model) -> bool {
        self.v.len() == model.n_bodies() && self.qdd.len() == model.nv()
    }
}

/// Which limit a joint was put back on at the end of a substep, if any.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) enum Snap {
    #[default]
    None,
    Lower,
    Upper,
}
