//! The one entry that steps a group of robots: [`advance_group`] integrates up to [`LANES`]
//! robots over one call of their step options and [`evaluate_group`] evaluates them at their
//! states, each choosing how — the exponential integrator's SIMD lanes for every serial chain
//! that fits them (four lanes for a group, one for a robot alone: the same bits either way), the
//! scalar engine for every other robot and integrator — and owning the fallbacks: a robot that
//! fails in the lanes is stepped again alone there ([`advance_lanes`]), a group the lanes refuse
//! is stepped robot by robot by the scalar engine. The environments and the dataset generator
//! step through here. Robots of one structure whose efforts are known functions of time (the
//! dataset's torque-only episodes) can instead be stepped as a [`StructureGroup`].

mod structure;
pub use structure::StructureGroup;

use crate::error::DynamicsError;
use crate::exponential::MAX_DOF;
use crate::integrate::{Integrator, StepOptions, advance, evaluate_state};
use crate::lanes::{LANES, LaneData, LaneResults, LaneRobot, Lanes, Width, advance_lanes, evaluate_lanes};

/// The lane work spaces of group steps: for a group of [`LANES`] and for one robot alone, one
/// per chain length (a sweep costs its rows, so a group's is its longest robot's). Made once
/// (for the thread, the generator's group): a step allocates nothing.
pub struct GroupWork {
    four: [LaneData<LANES>; MAX_DOF + 1],
    one: [LaneData<1>; MAX_DOF + 1],
}

impl Default for GroupWork {
    fn default() -> Self {
        Self { four: std::array::from_fn(LaneData::for_chains), one: std::array::from_fn(LaneData::for_chains) }
    }
}

impl std::fmt::Debug for GroupWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GroupWork").finish_non_exhaustive()
    }
}

/// Integrates each present robot of `robots` (`None`: no robot in that slot) over one call of
/// `opts` from its state, under its held efforts and drive, as [`advance`] does; returns each
/// robot's result (a failure, a divergence, is its own). Under the exponential integrator the
/// robots run on the lanes (module docs); under the others, and for robots the lanes refuse (a
/// moving base, a chain longer than [`MAX_DOF`]), by the scalar [`advance`].
pub fn advance_group(
    work: &mut GroupWork,
    robots: &mut [Option<LaneRobot<'_>>; LANES],
    opts: &StepOptions,
) -> LaneResults<LANES> {
    if opts.integrator == Integrator::Exponential {
        let lanes = |work: &mut GroupWork, robots: &mut [Option<LaneRobot<'_>>; LANES]| {
            on_lanes(work, robots, |four, rs| advance_lanes(four, rs, opts), |one, rs| advance_lanes(one, rs, opts))
        };
        if let Some(results) = lanes(work, robots) {
            return results;
        }
    }
    each_alone(robots, |r| advance(r.model, r.data, r.state, r.effort, r.drive, opts))
}

/// Evaluates each present robot at its state under the saturated efforts of its last step, as
/// [`evaluate_state`] does: accelerations into its `data.qdd`, actuator efforts into its
/// `data.tau`. Under the exponential integrator (`integrator`, the group's) the lanes evaluate
/// the robots they can ([`evaluate_lanes`]); the scalar sweep every other.
pub fn evaluate_group(
    work: &mut GroupWork,
    robots: &mut [Option<LaneRobot<'_>>; LANES],
    integrator: Integrator,
) -> LaneResults<LANES> {
    if integrator == Integrator::Exponential
        && let Some(results) = on_lanes(work, robots, evaluate_lanes, evaluate_lanes)
    {
        return results;
    }
    each_alone(robots, |r| evaluate_state(r.model, r.data, r.state, r.drive))
}

/// `four` of the group on the four lanes, or `one` on one lane when a single robot is present;
/// `None` when the lanes refuse the group (nothing has moved then).
fn on_lanes(
    work: &mut GroupWork,
    robots: &mut [Option<LaneRobot<'_>>; LANES],
    four: impl FnOnce(&mut LaneData<LANES>, &mut [Option<LaneRobot<'_>>]) -> Result<LaneResults<LANES>, DynamicsError>,
    one: impl FnOnce(&mut LaneData<1>, &mut [Option<LaneRobot<'_>>]) -> Result<LaneResults<1>, DynamicsError>,
) -> Option<LaneResults<LANES>>
where
    Lanes<LANES>: Width,
{
    let bodies = robots.iter().flatten().map(|r| r.model.n_bodies()).max()?;
    if bodies > MAX_DOF {
        return None;
    }
    let mut present = (0..LANES).filter(|&l| robots[l].is_some());
    if let (Some(l), None) = (present.next(), present.next()) {
        let [result] = one(&mut work.one[bodies], &mut robots[l..=l]).ok()?;
        return Some(std::array::from_fn(|k| if k == l { result.clone() } else { Ok(()) }));
    }
    four(&mut work.four[bodies], robots).ok()
}

/// `f` of each present robot, one after the other.
fn each_alone(
    robots: &mut [Option<LaneRobot<'_>>; LANES],
    mut f: impl FnMut(&mut LaneRobot<'_>) -> Result<(), DynamicsError>,
) -> LaneResults<LANES> {
    std::array::from_fn(|l| robots[l].as_mut().map_or(Ok(()), &mut f))
}
