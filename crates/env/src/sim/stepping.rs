//! A control step, alone or with up to [`LANES`] environments at once: the efforts and targets
//! of the action, the integration and evaluation by the dynamics' group entry, then the
//! sensors, observation memory and reward. An environment's bits do not depend on
//! which environments it is stepped with: the lanes give each robot the same bits alone and in
//! any group.

use super::{Sim, StepOutcome};
use crate::work::{GroupWork, with_group_work};
use aaria_dynamics::{Data, DynamicsError, LANES, LaneResults, LaneRobot, StepOptions, advance_group, evaluate_group};
use aaria_robot::MAX_DOF;

/// What the start of a step decided: the efforts (N·m or N, gravity compensation included) and
/// the mean squared action.
#[derive(Clone, Copy, Debug)]
struct Pending {
    effort: [f64; MAX_DOF],
    mean_action_sq: f64,
}

impl Sim {
    /// One control step under `action` (length [`crate::action_dim`], entries in [-1, 1] after
    /// clipping; efforts past the robot's joints are ignored).
    pub fn step(&mut self, action: &[f32]) -> StepOutcome {
        let mut outcome = StepOutcome::default();
        step_group(&mut [Some(Member { sim: self, action, outcome: &mut outcome })]);
        outcome
    }

    fn step_options(&self) -> StepOptions {
        let sim = &self.shared.config.simulation;
        StepOptions { dt: sim.dt, substeps: sim.substeps, integrator: sim.integrator }
    }

    /// The efforts and motion targets of `action`, and the state to go back to on divergence.
    fn begin_step(&mut self, data: &mut Data, action: &[f32]) -> Pending {
        let (effort, mean_action_sq) = self.efforts(data, action);
        self.start_targets(action);
        self.backup.t = self.state.t;
        self.backup.q.copy_from_slice(&self.state.q);
        self.backup.qd.copy_from_slice(&self.state.qd);
        Pending { effort, mean_action_sq }
    }

    /// The step after the integration and the evaluation at its end (`evaluated`: accelerations
    /// and efforts in `data`): sensors, tool, estimate, memory and reward; a failure (divergence)
    /// restores the state before the step and truncates.
    fn finish_step(
        &mut self,
        data: &mut Data,
        action: &[f32],
        pending: &Pending,
        evaluated: Result<(), DynamicsError>,
    ) -> StepOutcome {
        self.steps += 1;
        let diverged = evaluated.is_err() || self.read_sensors(data).is_err();
        if diverged {
            std::mem::swap(&mut self.state, &mut self.backup);
        } else {
            self.record_evaluation(data);
        }
        let _ = self.update_tool(data);
        let reduction = if diverged { 0.0 } else { self.update_estimate() };
        self.remember();
        let reward_task = self.task_reward(action, reduction);
        let reward_ctrl = -self.shared.config.task.effort_cost() * pending.mean_action_sq;
        let truncated = diverged || self.steps >= self.shared.config.episode_steps();
        StepOutcome {
            reward: reward_task + reward_ctrl,
            reward_task,
            reward_ctrl,
            terminated: false,
            truncated,
            diverged,
        }
    }
}

/// One environment of a group and its step's action and outcome.
pub(crate) struct Member<'a> {
    pub(crate) sim: &'a mut Sim,
    pub(crate) action: &'a [f32],
    pub(crate) outcome: &'a mut StepOutcome,
}

/// Steps the group's environments (at most [`LANES`] slots, `None` for one that does not step)
/// under their actions: the efforts and targets of each action, then the integration and the
/// evaluation at the step's end by the dynamics' one group entry
/// ([`aaria_dynamics::advance_group`], [`aaria_dynamics::evaluate_group`]: the exponential
/// integrator's stages of all of them on the lanes at once, one lane when one steps alone; the
/// scalar engine under the other integrators), then each environment's sensors, memory and
/// reward.
pub(crate) fn step_group(group: &mut [Option<Member<'_>>]) {
    debug_assert!(group.len() <= LANES);
    let Some(first) = group.iter().flatten().next() else { return };
    let opts = first.sim.step_options();
    with_group_work(|work: &mut GroupWork| {
        let mut pending = [None; LANES];
        for (l, m) in group.iter_mut().enumerate() {
            if let Some(m) = m {
                work.datas[l].fit(&m.sim.model);
                pending[l] = Some(m.sim.begin_step(&mut work.datas[l], m.action));
            }
        }
        let ok = std::array::from_fn(|_| Ok(()));
        let advanced = advance_group(&mut work.engine, &mut robots(group, &mut work.datas, &pending, &ok), &opts);
        let mut evaluating = robots(group, &mut work.datas, &pending, &advanced);
        let evaluated = evaluate_group(&mut work.engine, &mut evaluating, opts.integrator);
        for (l, m) in group.iter_mut().enumerate() {
            if let (Some(m), Some(p)) = (m, &pending[l]) {
                let result = advanced[l].clone().and(evaluated[l].clone());
                *m.outcome = m.sim.finish_step(&mut work.datas[l], m.action, p, result);
            }
        }
    });
}

/// The group's members as the engine's robots (member `l` in slot `l`), those whose `results`
/// entry is an error left out.
fn robots<'a>(
    group: &'a mut [Option<Member<'_>>],
    datas: &'a mut [Data],
    pending: &'a [Option<Pending>],
    results: &LaneResults<LANES>,
) -> [Option<LaneRobot<'a>>; LANES] {
    let mut robots = group.iter_mut().zip(datas.iter_mut()).zip(pending).zip(results).map(|(((m, data), p), r)| {
        let (m, p, ()) = (m.as_mut()?, p.as_ref()?, r.as_ref().ok()?);
        let sim = &mut *m.sim;
        let n = sim.model.nv();
        Some(LaneRobot { model: &sim.model, data, state: &mut sim.state, effort: &p.effort[..n], drive: &sim.targets })
    });
    std::array::from_fn(|_| robots.next().flatten())
}
