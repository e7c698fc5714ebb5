//! The reach task of `AariaReach-v0`: bring the tool to a target. Every episode draws its target
//! (the other tasks report it in their labels too, and ignore it): the tool's position at joint
//! values drawn uniformly within ±1.5 of the joints' range, so the target is always reachable.

use aaria_dynamics::glam::DVec3;
use aaria_dynamics::{Data, DynamicsError, Model};
use aaria_robot::Stream;
use rand::RngExt;

/// The episode's target (m, world frame) for `seed`: the tool at joint values drawn from the
/// seed's task stream, each uniform in its limits within ±1.5 (rad or m).
pub(crate) fn draw_target(model: &Model, data: &mut Data, seed: u64) -> Result<DVec3, DynamicsError> {
    let mut task = Stream::Task.rng(seed);
    let q_target: Vec<f64> = (0..model.nv())
        .map(|k| {
            let joint = model.joint_of_dof(k);
            task.random_range(joint.limits[0].max(-1.5)..=joint.limits[1].min(1.5))
        })
        .collect();
    aaria_dynamics::forward_kinematics(model, data, &q_target)?;
    Ok(data.world_m_tool.trans)
}

/// The reward term: minus the tool's distance to the target, m.
pub(crate) fn reward(tool: DVec3, target: DVec3) -> f64 {
    -tool.distance(target)
}
