//! What follows a substep's dynamics on the lanes: Coulomb friction (each robot alone), then
//! the position limits with their impulse responses on the lanes. The positions are put back on
//! their limits first, so the responses are at the positions the next sweep starts from: the
//! lanes factorise them once (placements and articulated inertias) and that factorisation is
//! reused by the next stage (or the step's end evaluation); each impulse costs only a solve.

use super::robot::{LaneResults, LaneRobot, dof_rows, position_rows, present};
use super::simd::{Lanes, Width};
use super::{LaneData, impulse_response_lanes};
use crate::error::DynamicsError;
use crate::exponential::MAX_DOF as N;
use crate::impulses::{apply_friction, moves_outward, snap_limits, stop_at_limit, stop_outward};
use crate::integrate::{Integrator, check_finite, friction_weight};

/// [`crate::integrate::finish_substep`] of the `active` robots (their results into `results`):
/// friction, limits, the check that the state is finite. Each robot's joints are stopped in
/// joint order as its scalar step does, each joint's response from the lanes (the same bits in
/// any group); a robot whose positions the lanes cannot factorise, by the scalar sweep.
pub(super) fn finish_substep_lanes<const W: usize>(
    lanes: &mut LaneData<W>,
    robots: &mut [Option<LaneRobot<'_>>],
    active: &[bool; W],
    results: &mut LaneResults<W>,
    h: f64,
) where
    Lanes<W>: Width,
{
    let weight = friction_weight(Integrator::Exponential);
    let mut snapped = [false; W];
    for (l, r) in present(robots).filter(|&(l, _)| active[l]) {
        results[l] = apply_friction(r.model, r.data, r.state, h, weight);
        if results[l].is_ok() {
            snapped[l] = snap_limits(r.model, r.state, &mut r.data.scratch.snapped);
        }
    }
    if snapped.contains(&true) {
        // The lanes the next sweep loads: the robots still stepping (a robot whose state is no
        // longer finite fails below, and must not fail the others' solve).
        let mut stepping = [false; W];
        for (l, r) in present(robots).filter(|&(l, _)| active[l] && results[l].is_ok()) {
            stepping[l] = check_finite(r.state).is_ok();
        }
        if stop_on_lanes(lanes, robots, &stepping).is_err() {
            // Each snapped robot alone, so that its result does not depend on the others; the
            // scalar sweep only for one whose own positions do not factorise.
            for l in (0..W).filter(|&l| snapped[l]) {
                let alone: [bool; W] = std::array::from_fn(|k| k == l && stepping[l]);
                if !stepping[l] || stop_on_lanes(lanes, robots, &alone).is_err() {
                    let r = robots[l].as_mut().expect("a snapped lane has a robot");
                    results[l] = stop_outward(r.model, r.data, r.state);
                }
            }
        }
    }
    for (l, r) in present(robots).filter(|&(l, _)| active[l]) {
        results[l] = std::mem::replace(&mut results[l], Ok(())).and_then(|()| check_finite(r.state));
    }
}

/// Stops the joints put back on a limit that still move outward, in rounds: in each, every lane
/// its next such joint (in joint order), by one impulse solve for all lanes at the `stepping`
/// robots' positions (the other lanes at zero, as the next sweep has them). An error (the
/// positions do not factorise) comes before any velocity has changed.
fn stop_on_lanes<const W: usize>(
    lanes: &mut LaneData<W>,
    robots: &mut [Option<LaneRobot<'_>>],
    stepping: &[bool; W],
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    lanes.check_lanes(*stepping);
    let rows = lanes.nv;
    let q = position_rows(robots, stepping);
    // Per lane, the body row the next round looks from.
    let mut next = [0usize; W];
    loop {
        let mut impulse = [[0.0; W]; N];
        let mut stopping = [None; W];
        for (l, r) in present(robots).filter(|&(l, _)| stepping[l]) {
            let snapped = &r.data.scratch.snapped;
            let found = dof_rows(r.model).find(|&(i, k)| i >= next[l] && moves_outward(r.state, k, snapped[k]));
            if let Some((i, k)) = found {
                impulse[i][l] = 1.0;
                stopping[l] = Some((i, k));
                next[l] = i + 1;
            }
        }
        if stopping.iter().all(Option::is_none) {
            return Ok(());
        }
        let mut dqd = [[0.0; W]; N];
        impulse_response_lanes(lanes, &q[..rows], &impulse[..rows], &mut dqd[..rows])?;
        for (l, r) in present(robots) {
            let Some((_, k)) = stopping[l] else { continue };
            let mut response = [0.0; N];
            for (i, j) in dof_rows(r.model) {
                response[j] = dqd[i][l];
            }
            stop_at_limit(r.state, k, &response[..r.model.nv()]);
        }
    }
}
