//! The exponential integrator (ETDRK4) for `W` robots at once: each lane's modal decomposition
//! (from a mass matrix of the lanes) and friction stay scalar (in the lane's own [`Data`]), each
//! of a substep's four stages is one [`hybrid_lanes`] sweep for all lanes, and the limits'
//! impulse responses are solved on the lanes.

use super::limits::finish_substep_lanes;
use super::mass::{lane_mass_matrix, mass_matrix_lanes};
use super::robot::{LaneResults, LaneRobot, position_rows, present};
use super::simd::{Lanes, Width};
use super::{LaneData, hybrid_lanes};
use crate::data::BaseMotion;
use crate::error::DynamicsError;
use crate::exponential::{MAX_DOF as N, Modes, exponential_update_lanes};
use crate::integrate::{Drive, Integrator, StepOptions, end_step, prepare_advance, stage_input};
use crate::model::Model;

/// [`crate::advance`] under the exponential integrator for up to `W` robots at once (lane `l`
/// steps `robots[l]`; `None` leaves the lane idle), `lanes` a work space of
/// [`LaneData::for_chains`] at least as long as every chain. Each robot's result
/// equals its own scalar `advance` up to rounding and is the same bits for any `W` and whatever
/// the other robots are, so a robot stepped alone (`W` = 1) and in any group agree bit for bit.
/// A robot's failure is its own: when the lanes fail (a singular inertia, a non-finite position,
/// in a stage's sweep or the factorisation for the decompositions), every robot of the group is
/// stepped again alone from its state before. The error
/// is the group's: bad options, more than `W` robots, a base that moves, a robot that does not
/// fit the lanes, lanes for chains longer than [`crate::exponential::MAX_DOF`] (nothing has
/// moved then).
pub fn advance_lanes<const W: usize>(
    lanes: &mut LaneData<W>,
    robots: &mut [Option<LaneRobot<'_>>],
    opts: &StepOptions,
) -> Result<LaneResults<W>, DynamicsError>
where
    Lanes<W>: Width,
{
    if robots.len() > W || opts.integrator != Integrator::Exponential {
        return Err(DynamicsError::BadOption("advance_lanes: at most W robots, under the exponential integrator"));
    }
    if lanes.nv > N {
        return Err(DynamicsError::BadOption("advance_lanes: lanes for chains of at most 8 bodies"));
    }
    for (l, r) in present(robots) {
        if r.drive.base(r.state.t) != BaseMotion::FIXED {
            return Err(DynamicsError::BadOption("advance_lanes: the lanes' base is fixed"));
        }
        if r.model.nv() > N || r.state.q.len() != r.model.nv() || r.state.qd.len() != r.model.nv() {
            return Err(DynamicsError::BadOption("advance_lanes: at most 8 dofs, a state of the robot's length"));
        }
        lanes.load_chain(l, r.model, true)?;
    }
    // The states to step again from if a group sweep fails (copied: nothing allocated).
    let mut starts = [(0.0, [0.0; N], [0.0; N]); W];
    for (l, r) in present(robots) {
        let n = r.model.nv();
        starts[l].0 = r.state.t;
        starts[l].1[..n].copy_from_slice(&r.state.q);
        starts[l].2[..n].copy_from_slice(&r.state.qd);
    }
    let idle = Modes::default();
    let all: [bool; W] = std::array::from_fn(|l| robots.get(l).is_some_and(Option::is_some));
    if let Ok(results) = advance_group(lanes, robots, opts, all, &idle) {
        lanes.check_lanes([true; W]);
        return Ok(results);
    }
    let mut results: LaneResults<W> = std::array::from_fn(|_| Ok(()));
    for l in (0..W).filter(|&l| all[l]) {
        if let Some(r) = robots[l].as_mut() {
            let (n, (t, q, qd)) = (r.model.nv(), &starts[l]);
            r.state.t = *t;
            r.state.q.copy_from_slice(&q[..n]);
            r.state.qd.copy_from_slice(&qd[..n]);
        }
        let only: [bool; W] = std::array::from_fn(|m| m == l);
        let alone = advance_group(lanes, robots, opts, only, &idle);
        results[l] = alone.and_then(|mut r| std::mem::replace(&mut r[l], Ok(())));
    }
    lanes.check_lanes([true; W]);
    Ok(results)
}

/// The advance of the robots marked in `chosen` (loaded in their lanes), the others left alone
/// (their lanes swept with the `idle` modes).
fn advance_group<const W: usize>(
    lanes: &mut LaneData<W>,
    robots: &mut [Option<LaneRobot<'_>>],
    opts: &StepOptions,
    chosen: [bool; W],
    idle: &Modes,
) -> Result<LaneResults<W>, DynamicsError>
where
    Lanes<W>: Width,
{
    let mut results: LaneResults<W> = std::array::from_fn(|_| Ok(()));
    let mut damped = [false; W];
    for (l, r) in present(robots).filter(|&(l, _)| chosen[l]) {
        match prepare_advance(r.model, r.data, r.state, r.effort, r.drive, opts) {
            Ok(needs_modes) => damped[l] = needs_modes,
            Err(e) => results[l] = Err(e),
        }
    }
    if damped.iter().any(|&d| d) {
        decompose_lanes(lanes, robots, [chosen, damped], &mut results)?;
    }
    for _ in 0..opts.substeps {
        let active: [bool; W] = std::array::from_fn(|l| chosen[l] && results[l].is_ok());
        lanes.check_lanes(active);
        substep_lanes(lanes, robots, &active, opts.dt, idle)?;
        for (_, r) in present(robots).filter(|&(l, _)| active[l]) {
            end_step(r.data, r.state, r.drive, opts.dt);
        }
        finish_substep_lanes(lanes, robots, &active, &mut results, opts.dt);
    }
    Ok(results)
}

/// Each `damped` robot's modal decomposition at the state its step starts from, its mass matrix
/// from the lanes (which the first stage's sweep then reuses); a robot whose decomposition fails
/// gets the error. The lanes' rows hold the positions of every `chosen` robot that steps on
/// (zeros elsewhere), as the first stage has them. Fails for the group when the lanes do.
fn decompose_lanes<const W: usize>(
    lanes: &mut LaneData<W>,
    robots: &mut [Option<LaneRobot<'_>>],
    [chosen, damped]: [[bool; W]; 2],
    results: &mut LaneResults<W>,
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    let rows = lanes.nv;
    let stepping: [bool; W] = std::array::from_fn(|l| chosen[l] && results[l].is_ok());
    let q_rows = position_rows(robots, &stepping);
    // Checked as the first stage checks them, so that its sweep reuses this factorisation.
    lanes.check_lanes(stepping);
    let mut mass_rows = [[0.0; W]; N * N];
    mass_matrix_lanes(lanes, &q_rows[..rows], &mut mass_rows[..rows * rows])?;
    for (l, r) in present(robots).filter(|&(l, _)| damped[l]) {
        let n = r.model.nv();
        let mut mass = [0.0; N * N];
        lane_mass_matrix(r.model, &mass_rows[..rows * rows], rows, l, &mut mass[..n * n]);
        results[l] = r.data.scratch.exp.decompose(r.model, &mass[..n * n]);
    }
    Ok(())
}

/// The dynamics of one exponential substep of length `h` for the `active` robots, the other
/// lanes with the `idle` modes.
fn substep_lanes<const W: usize>(
    lanes: &mut LaneData<W>,
    robots: &mut [Option<LaneRobot<'_>>],
    active: &[bool; W],
    h: f64,
    idle: &Modes,
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    let (mut q, mut qd) = ([[0.0; N]; W], [[0.0; N]; W]);
    for (l, r) in present(robots).filter(|&(l, _)| active[l]) {
        let n = r.model.nv();
        q[l][..n].copy_from_slice(&r.state.q);
        qd[l][..n].copy_from_slice(&r.state.qd);
        r.data.scratch.exp.prepare(h);
    }
    let mut modes: [&Modes; W] = [idle; W];
    let robot = |l: usize| robots.get(l).and_then(Option::as_ref).filter(|_| active[l]);
    for l in 0..W {
        if let Some(r) = robot(l) {
            modes[l] = &r.data.scratch.exp;
        }
    }
    let starts: [f64; W] = std::array::from_fn(|l| robot(l).map_or(0.0, |r| r.state.t));
    let models: [Option<&Model>; W] = std::array::from_fn(|l| robot(l).map(|r| r.model));
    let efforts: [&[f64]; W] = std::array::from_fn(|l| robot(l).map_or(&[][..], |r| &r.data.scratch.effort[..]));
    let drives: [Option<&dyn Drive>; W] = std::array::from_fn(|l| robot(l).map(|r| r.drive));
    let mut last = [[0.0; N]; W];
    exponential_update_lanes(modes, h, &mut q, &mut qd, |q, qd, s, out| {
        let stage = StageLanes { models: &models, efforts: &efforts, drives: &drives };
        stage.accelerations(lanes, [starts, [s * h; W]], q, qd, out)?;
        last = *out;
        Ok(())
    })?;
    for (l, r) in present(robots).filter(|&(l, _)| active[l]) {
        let n = r.model.nv();
        r.state.q.copy_from_slice(&q[l][..n]);
        r.state.qd.copy_from_slice(&qd[l][..n]);
        r.data.qdd.copy_from_slice(&last[l][..n]);
    }
    Ok(())
}

/// What a stage of the lanes needs of each robot (`None`: an idle lane).
struct StageLanes<'s, 'a, const W: usize> {
    models: &'s [Option<&'a Model>; W],
    efforts: &'s [&'a [f64]; W],
    drives: &'s [Option<&'a dyn Drive>; W],
}

impl<const W: usize> StageLanes<'_, '_, W>
where
    Lanes<W>: Width,
{
    /// Every lane's accelerations at time `start + offset` and `(q, qd)` into `out` (the
    /// prescribed entries of `q`, `qd` overwritten by the drives'), by one lane sweep.
    fn accelerations(
        &self,
        lanes: &mut LaneData<W>,
        [start, offset]: [[f64; W]; 2],
        q: &mut [[f64; N]; W],
        qd: &mut [[f64; N]; W],
        out: &mut [[f64; N]; W],
    ) -> Result<(), DynamicsError> {
        let rows = lanes.nv;
        let (mut q_rows, mut qd_rows, mut u_rows) = ([[0.0; W]; N], [[0.0; W]; N], [[0.0; W]; N]);
        for l in 0..W {
            let (Some(model), Some(drive)) = (self.models[l], self.drives[l]) else { continue };
            let n = model.nv();
            let mut u = [0.0; N];
            stage_input(
                model,
                self.efforts[l],
                start[l] + offset[l],
                &mut q[l][..n],
                &mut qd[l][..n],
                drive,
                &mut u[..n],
            );
            for i in 0..model.n_bodies() {
                if let Some(k) = model.dof_of(i) {
                    (q_rows[i][l], qd_rows[i][l], u_rows[i][l]) = (q[l][k], qd[l][k], u[k]);
                }
            }
        }
        let mut qdd_rows = [[0.0; W]; N];
        hybrid_lanes(lanes, &q_rows[..rows], &qd_rows[..rows], &u_rows[..rows], &mut qdd_rows[..rows])?;
        for l in 0..W {
            let Some(model) = self.models[l] else { continue };
            for i in 0..model.n_bodies() {
                if let Some(k) = model.dof_of(i) {
                    out[l][k] = qdd_rows[i][l];
                }
            }
        }
        Ok(())
    }
}
