//! Four episodes at once: robots of one structure stepped together as an
//! [`aaria_dynamics::StructureGroup`] (semi-implicit Euler with implicit damping on the SIMD
//! lanes, or the one-joint closed form under the exponential integrator), sampled here. Used for
//! every episode that qualifies ([`qualifies`]); lanes do not interact, so an episode's record
//! does not depend on which episodes share its lanes.

use super::episode::{Episode, EpisodeContext};
use aaria_dynamics::{DynamicsError, JointKind, LANES, StructureGroup};

/// True when `episode` can run as a structure group ([`StructureGroup::takes`]) and needs
/// nothing the group does not keep: no IMUs nor tool position, no gravity compensation.
pub(super) fn qualifies(ctx: &EpisodeContext<'_>, episode: &Episode) -> bool {
    StructureGroup::takes(episode.model(), ctx.setup.simulation.integrator)
        && ctx.sensors.is_none()
        && !ctx.channels.tool
        && !ctx.setup.action.gravity_compensation
}

/// Joint kinds of a model: episodes with equal keys can share lanes.
pub(super) fn structure_key(model: &aaria_dynamics::Model) -> Vec<JointKind> {
    StructureGroup::structure_key(model)
}

/// Records copy by copy the episodes `group` (1 to 4 of one structure; short groups repeat their
/// last episode in the spare lanes) into `outs`; returns which diverged.
pub(super) fn record_group(
    ctx: &EpisodeContext<'_>,
    group: &[&Episode],
    outs: &mut [&mut [f32]],
) -> Result<Vec<bool>, DynamicsError> {
    let lane_of: [usize; LANES] = std::array::from_fn(|l| l.min(group.len() - 1));
    let models = lane_of.map(|i| group[i].model());
    let mut diverged = vec![false; group.len()];
    for c in 0..ctx.dataset.copies.len() {
        let lanes = StructureGroup::new(models, ctx.setup.simulation.integrator, ctx.setup.simulation.dt)?;
        let ended = run(lanes, ctx, c, group, &lane_of, outs)?;
        for (d, e) in diverged.iter_mut().zip(ended) {
            *d |= e;
        }
    }
    Ok(diverged)
}

/// Copy `c` of the group's episodes on `lanes`: per control step the sample (efforts, state and
/// accelerations), then the substeps; a lane whose state stops being finite ends its episode
/// (its later samples stay zero).
fn run(
    mut lanes: StructureGroup<'_>,
    ctx: &EpisodeContext<'_>,
    c: usize,
    group: &[&Episode],
    lane_of: &[usize; LANES],
    outs: &mut [&mut [f32]],
) -> Result<Vec<bool>, DynamicsError> {
    let n = group[0].model().nv();
    let (sim, width) = (&ctx.setup.simulation, ctx.channels.channels.len());
    let profile = |l: usize, k: usize, t: f64| group[lane_of[l]].profile(c, k).value(t);
    let mut ended = vec![false; group.len()];
    for i in 0..ctx.samples {
        let t0 = i as f64 * ctx.setup.control_dt();
        lanes.hold_efforts(|l, k| profile(l, k, t0));
        lanes.evaluate()?;
        for (e, out) in outs.iter_mut().enumerate().filter(|(e, _)| !ended[*e]) {
            let row = &mut out[i * width..(i + 1) * width];
            for k in 0..n {
                let tau = group[e].received_effort(k, lanes.effort(k, e), lanes.qd(k, e));
                for (q, v) in [tau, lanes.q(k, e), lanes.qd(k, e), lanes.qdd(k, e)].into_iter().enumerate() {
                    row[ctx.channels.joint_channel(c, q, k)] = v as f32;
                }
            }
        }
        lanes.begin_step()?;
        for s in 0..sim.substeps {
            lanes.substep(s, t0 + s as f64 * sim.dt, profile)?;
            for (l, diverged) in lanes.stop_diverged().into_iter().enumerate() {
                ended[lane_of[l]] |= diverged;
            }
        }
    }
    Ok(ended)
}
