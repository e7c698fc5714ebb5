//! A control step, alone or with up to [`LANES`] environments at once: the efforts and targets
//! of the action, the integration (the exponential integrator on the SIMD lanes), then the
//! evaluation, sensors, observation memory and reward. An environment's bits do not depend on
//! which environments it is stepped with: the lanes give each robot the same bits alone and in
//! any group.

use super::{Sim, StepOutcome};
use crate::work::{GroupWork, with_group_work, with_work};
use aaria_dynamics::{
    Data, DynamicsError, Integrator, LANES, LaneData, LaneResults, LaneRobot, Lanes, StepOptions, Width, advance,
    advance_lanes, evaluate_lanes, evaluate_state,
};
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

    /// One step by the scalar integrators (all but the exponential one).
    fn step_scalar(&mut self, data: &mut Data, action: &[f32]) -> StepOutcome {
        let pending = self.begin_step(data, action);
        let (n, opts) = (self.model.nv(), self.step_options());
        let advanced = advance(&self.model, data, &mut self.state, &pending.effort[..n], &self.targets, &opts);
        let evaluated = advanced.and_then(|()| evaluate_state(&self.model, data, &mut self.state, &self.targets));
        self.finish_step(data, action, &pending, evaluated)
    }
}

/// One environment of a group and its step's action and outcome.
pub(crate) struct Member<'a> {
    pub(crate) sim: &'a mut Sim,
    pub(crate) action: &'a [f32],
    pub(crate) outcome: &'a mut StepOutcome,
}

/// Steps the group's environments (at most [`LANES`] slots, `None` for one that does not step)
/// under their actions, the exponential integrator's stages of all of them on the lanes at once
/// (one lane when one steps alone).
pub(crate) fn step_group(group: &mut [Option<Member<'_>>]) {
    debug_assert!(group.len() <= LANES);
    let members = || group.iter().flatten();
    if members().any(|m| m.sim.shared.config.simulation.integrator != Integrator::Exponential) {
        for m in group.iter_mut().flatten() {
            *m.outcome = with_work(&mut *m.sim, |sim| &sim.model, |sim, data| sim.step_scalar(data, m.action));
        }
        return;
    }
    let alone = members().count() == 1;
    let bodies = members().map(|m| m.sim.model.n_bodies()).max().unwrap_or(0).min(MAX_DOF);
    with_group_work(|work: &mut GroupWork| {
        let mut pending = [None; LANES];
        for (l, m) in group.iter_mut().enumerate() {
            if let Some(m) = m {
                work.datas[l].fit(&m.sim.model);
                pending[l] = Some(m.sim.begin_step(&mut work.datas[l], m.action));
            }
        }
        let results: LaneResults<LANES> = if alone {
            let l = pending.iter().position(Option::is_some).expect("one member");
            let (lanes, datas) = work.one(bodies);
            let [r] = advance_group(lanes, &mut group[l..=l], &mut datas[l..=l], &pending[l..=l]);
            let [r] = evaluate_group(lanes, &mut group[l..=l], &mut datas[l..=l], &pending[l..=l], [r]);
            std::array::from_fn(|k| if k == l { r.clone() } else { Ok(()) })
        } else {
            let (lanes, datas) = work.four(bodies);
            let advanced = advance_group(lanes, group, datas, &pending);
            evaluate_group(lanes, group, datas, &pending, advanced)
        };
        let datas = &mut work.datas;
        for (l, m) in group.iter_mut().enumerate() {
            if let (Some(m), Some(p)) = (m, &pending[l]) {
                *m.outcome = m.sim.finish_step(&mut datas[l], m.action, p, results[l].clone());
            }
        }
    });
}

/// The integration of the group's members on `W` lanes (member `l` in lane `l`); a group error
/// (which a valid env never meets: its robots are serial chains on a fixed base) fails every
/// member.
fn advance_group<const W: usize>(
    lanes: &mut LaneData<W>,
    group: &mut [Option<Member<'_>>],
    datas: &mut [Data],
    pending: &[Option<Pending>],
) -> LaneResults<W>
where
    Lanes<W>: Width,
{
    let Some(opts) = group.iter().flatten().next().map(|m| m.sim.step_options()) else {
        return std::array::from_fn(|_| Ok(()));
    };
    let mut lanes_of = lane_robots::<W>(group, datas, pending, &std::array::from_fn(|_| Ok(())));
    match advance_lanes(lanes, &mut lanes_of, &opts) {
        Ok(results) => results,
        Err(e) => std::array::from_fn(|_| Err(e.clone())),
    }
}

/// The evaluation at the end of the step of the members whose integration succeeded
/// (`advanced`), on `W` lanes; per member its integration's error or its evaluation's result.
fn evaluate_group<const W: usize>(
    lanes: &mut LaneData<W>,
    group: &mut [Option<Member<'_>>],
    datas: &mut [Data],
    pending: &[Option<Pending>],
    advanced: LaneResults<W>,
) -> LaneResults<W>
where
    Lanes<W>: Width,
{
    let evaluated = match evaluate_lanes(lanes, &mut lane_robots::<W>(group, datas, pending, &advanced)) {
        Ok(results) => results,
        Err(e) => std::array::from_fn(|_| Err(e.clone())),
    };
    std::array::from_fn(|l| advanced[l].clone().and(evaluated[l].clone()))
}

/// The group's members as lane robots (member `l` in lane `l`), those whose `results` entry is
/// an error left out.
fn lane_robots<'a, const W: usize>(
    group: &'a mut [Option<Member<'_>>],
    datas: &'a mut [Data],
    pending: &'a [Option<Pending>],
    results: &LaneResults<W>,
) -> [Option<LaneRobot<'a>>; W] {
    let mut robots = group.iter_mut().zip(datas.iter_mut()).zip(pending).zip(results).map(|(((m, data), p), r)| {
        let (m, p, ()) = (m.as_mut()?, p.as_ref()?, r.as_ref().ok()?);
        let sim = &mut *m.sim;
        let n = sim.model.nv();
        Some(LaneRobot { model: &sim.model, data, state: &mut sim.state, effort: &p.effort[..n], drive: &sim.targets })
    });
    std::array::from_fn(|_| robots.next().flatten())
}
