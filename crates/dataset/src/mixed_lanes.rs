//! Up to four episodes of any structure at once, stepped by the dynamics' group entry
//! ([`aaria_dynamics::advance_group`]): under the exponential integrator each substep's stages
//! of all of them one sweep of the SIMD lanes (an absent joint a lane held still, the joint types
//! per lane), under the others robot by robot, with their IMUs, motion-controlled joints, gravity
//! compensation, friction and limits. A robot's bits are the same alone and in any group, so an
//! episode's record does not depend on which episodes share its lanes, nor on the threads.

use super::episode::{CopyRun, Episode, EpisodeContext, integration_calls};
use aaria_dynamics::{GroupWork, Integrator, LANES, LaneRobot, advance_group};

/// True when `episode` can run on these lanes: the exponential integrator, a serial chain of at
/// most [`aaria_robot::MAX_DOF`] bodies (every generated robot is one).
pub(super) fn qualifies(ctx: &EpisodeContext<'_>, episode: &Episode) -> bool {
    let model = episode.model();
    let chain = model.joints().iter().enumerate().all(|(i, j)| j.parent == i.checked_sub(1));
    ctx.setup.simulation.integrator == Integrator::Exponential && chain && model.n_bodies() <= aaria_robot::MAX_DOF
}

/// Records copy by copy the `group` (1 to [`LANES`] episodes) into `outs`; returns per member
/// whether it diverged.
pub(super) fn record_group(ctx: &EpisodeContext<'_>, group: &[&Episode], outs: &mut [&mut [f32]]) -> Vec<bool> {
    let mut work = GroupWork::default();
    let mut diverged = vec![false; group.len()];
    for c in 0..ctx.dataset.copies.len() {
        let mut runs: Vec<CopyRun<'_>> = group.iter().map(|e| CopyRun::new(ctx, e, c)).collect();
        record_copy(ctx, &mut work, &mut runs, outs, &mut diverged);
    }
    diverged
}

/// One copy of every member: a sample per control step, then the step on the lanes (one call
/// for the control step when the efforts are the profiles', else one per substep with the
/// gravity compensation updated). A member that diverges is marked and left out from then on
/// (its later samples stay as they are: zero).
fn record_copy(
    ctx: &EpisodeContext<'_>,
    work: &mut GroupWork,
    runs: &mut [CopyRun<'_>],
    outs: &mut [&mut [f32]],
    diverged: &mut [bool],
) {
    let width = ctx.channels.channels.len();
    let (calls, opts) = integration_calls(ctx);
    let mut ended = vec![false; runs.len()];
    for i in 0..ctx.samples {
        for ((run, out), end) in runs.iter_mut().zip(outs.iter_mut()).zip(ended.iter_mut()) {
            if !*end {
                *end = run.sample(ctx, i, &mut out[i * width..(i + 1) * width]).is_err();
            }
        }
        for s in 0..calls {
            if s > 0 {
                runs.iter_mut().zip(&ended).filter(|(_, e)| !**e).for_each(|(r, _)| r.hold_effort(ctx));
            }
            let mut robots: [Option<LaneRobot<'_>>; LANES] = Default::default();
            for ((slot, run), _) in robots.iter_mut().zip(runs.iter_mut()).zip(&ended).filter(|(_, e)| !**e) {
                *slot = Some(run.lane_robot());
            }
            let results = advance_group(work, &mut robots, &opts);
            for (e, r) in ended.iter_mut().zip(results) {
                *e |= r.is_err();
            }
        }
    }
    for (d, e) in diverged.iter_mut().zip(ended) {
        *d |= e;
    }
}
