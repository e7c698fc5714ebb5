//! A batch of environments stepped in parallel into one preallocated buffer per output.
//!
//! Environment `i` reset with seed `s` is the same as a batch of one reset with seed `s`: nothing
//! depends on the batch size or the number of threads.

use crate::config::EnvConfig;
use crate::observation::ObsLayout;
use crate::sim::{InitialState, Member, Shared, Sim, SimState, StepOutcome, action_dim, step_group};
use crate::task::sysid::Prior;
use aaria_dynamics::LANES;
use aaria_robot::RobotSpec;
use aaria_robot::SpecError;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Why a batch call was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BatchError {
    /// The actions have the wrong length.
    #[error("actions: expected {expected} values ({num_envs} × {dim}), got {got}")]
    ActionShape {
        /// Length of one action row.
        dim: usize,
        /// Required length.
        expected: usize,
        /// Given length.
        got: usize,
        /// Environments in the batch.
        num_envs: usize,
    },
    /// An action is NaN or infinite.
    #[error("actions: value {index} is not finite")]
    NonFinite {
        /// Flat index of the first bad value.
        index: usize,
    },
    /// An environment index is out of range.
    #[error("env index {index} out of range (num_envs = {num_envs})")]
    Index {
        /// The index given.
        index: usize,
        /// Environments in the batch.
        num_envs: usize,
    },
    /// The spec cannot build an environment.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// More environments than one batch holds.
    #[error("num_envs: at most {max} environments in one batch, got {got}")]
    TooManyEnvs {
        /// The number asked for.
        got: usize,
        /// [`MAX_ENVS`].
        max: usize,
    },
    /// A changed parameter names a field the drawn robot does not have.
    #[error("options['parameters']: {path:?}: {message}")]
    Parameter {
        /// The field path as given.
        path: String,
        /// What the robot lacks there.
        message: String,
    },
    /// The caller's stop flag was raised (an interrupt) while the batch was being built.
    #[error("stopped on request")]
    Stopped,
}

/// The most environments one batch holds (each is a robot with its work space and sensors,
/// about 25 kB for `Aaria-v1`: 2¹⁶ of them take 1.6 GB; a count past this is a mistake, not a
/// workload).
pub const MAX_ENVS: usize = 1 << 16;

/// Batches smaller than this (or any batch on a one-thread pool) step on the calling thread: no
/// pool wake-up.
const SEQUENTIAL_BELOW: usize = 8;

/// What an environment was reset with: its episode's seed, and the robot spec and initial state
/// it was given instead of the batch's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// Seed of the current episode.
    pub seed: u64,
    /// The robot spec the episode's robot was drawn from (JSON text), when not the batch's.
    pub robot: Option<String>,
    /// The episode's given initial state, when not the drawn one.
    pub initial: Option<InitialState>,
}

/// One environment's exact state: what it was reset with, where it is since, and its last
/// step's outcome. [`Batch::restore`] rebuilds the environment from it bit for bit, whatever the
/// episode's length (its size does not grow with the steps).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvState {
    /// The reset.
    pub episode: Episode,
    sim: SimState,
    outcome: StepOutcome,
}

impl EnvState {
    /// The state as JSON text (floats round-trip exactly).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("an environment state is plain data")
    }

    /// The state from [`EnvState::to_json`]'s text; errors name the offending field.
    pub fn from_json(text: &str) -> Result<Self, SpecError> {
        aaria_robot::from_json_text(text)
    }
}

/// `N` environments of one spec.
#[derive(Debug)]
pub struct Batch {
    spec: String,
    /// The spec's robot section, read once.
    robots: Arc<RobotSpec>,
    shared: Arc<Shared>,
    sims: Vec<Sim>,
    episodes: Vec<Episode>,
    /// Observations, row-major `N × layout.size`.
    obs: Vec<f32>,
    /// Per environment, the last step's outcome.
    outcomes: Vec<StepOutcome>,
}

impl Batch {
    /// The observations, row-major `num_envs × layout().size` (float32, the spec's scales).
    pub fn observations(&self) -> &[f32] {
        &self.obs
    }

    /// Per environment, the last step's outcome (reward, its terms, the end flags).
    pub fn outcomes(&self) -> &[StepOutcome] {
        &self.outcomes
    }

    /// Builds `num_envs` environments of `spec` (JSON text), environment `i` seeded `seed + i`.
    pub fn new(spec: &str, num_envs: usize, seed: u64) -> Result<Self, BatchError> {
        Self::new_until(spec, num_envs, seed, &AtomicBool::new(false))
    }

    /// [`Batch::new`], looking at `stop` before each environment: once it is raised the build
    /// ends with [`BatchError::Stopped`] (how a caller interrupts building thousands).
    pub fn new_until(spec: &str, num_envs: usize, seed: u64, stop: &AtomicBool) -> Result<Self, BatchError> {
        if num_envs > MAX_ENVS {
            return Err(BatchError::TooManyEnvs { got: num_envs, max: MAX_ENVS });
        }
        Self::with_seeds(spec, (0..num_envs as u64).map(|i| seed.wrapping_add(i)).collect(), stop)
    }

    /// Rebuilds a batch from the states of its environments (see [`Batch::states`]): each
    /// environment is reset as its state says and put where it was, which gives the same state,
    /// observation and last outcome, bit for bit. Errors name the environment and the field.
    pub fn restore(spec: &str, states: Vec<EnvState>) -> Result<Self, BatchError> {
        let mut batch =
            Self::with_seeds(spec, states.iter().map(|s| s.episode.seed).collect(), &AtomicBool::new(false))?;
        for (i, state) in states.into_iter().enumerate() {
            let Episode { seed, robot, initial } = &state.episode;
            if robot.is_some() || initial.is_some() {
                batch.reset_with(i, *seed, robot.as_deref(), initial.as_ref())?;
            }
            batch.sims[i].restore(&state.sim).map_err(|e| e.within(&format!("states[{i}]")))?;
            batch.outcomes[i] = state.outcome;
            batch.observe(i);
        }
        Ok(batch)
    }

    /// Per environment, what it was last reset with.
    pub fn episodes(&self) -> &[Episode] {
        &self.episodes
    }

    /// Environment `i`'s exact state (see [`EnvState`]).
    pub fn state(&self, i: usize) -> Result<EnvState, BatchError> {
        let num_envs = self.sims.len();
        let sim = self.sims.get(i).ok_or(BatchError::Index { index: i, num_envs })?;
        Ok(EnvState { episode: self.episodes[i].clone(), sim: sim.state(), outcome: self.outcomes[i] })
    }

    /// Every environment's exact state, in order.
    pub fn states(&self) -> Vec<EnvState> {
        (0..self.sims.len()).map(|i| self.state(i).expect("in range")).collect()
    }

    /// The spec (JSON text) the batch was built from.
    pub fn spec(&self) -> &str {
        &self.spec
    }

    fn with_seeds(spec: &str, seeds: Vec<u64>, stop: &AtomicBool) -> Result<Self, BatchError> {
        let num_envs = seeds.len();
        if num_envs > MAX_ENVS {
            return Err(BatchError::TooManyEnvs { got: num_envs, max: MAX_ENVS });
        }
        let crate::built::Built { robots, shared } = crate::built::built(spec)?;
        let obs = vec![0.0; num_envs * shared.layout.size];
        let build = |&seed: &u64| {
            if stop.load(Ordering::Relaxed) {
                return Err(BatchError::Stopped);
            }
            Ok(Sim::new(&robots, &shared, seed)?)
        };
        let sims = seeds.iter().map(build).collect::<Result<Vec<_>, BatchError>>()?;
        let episodes = seeds.iter().map(|&seed| Episode { seed, ..Episode::default() }).collect();
        let mut batch = Self {
            spec: spec.to_string(),
            robots,
            shared,
            sims,
            episodes,
            obs,
            outcomes: vec![StepOutcome::default(); num_envs],
        };
        for i in 0..num_envs {
            batch.observe(i);
        }
        Ok(batch)
    }

    /// Number of environments.
    pub fn num_envs(&self) -> usize {
        self.sims.len()
    }

    /// The observation layout.
    pub fn layout(&self) -> &ObsLayout {
        &self.shared.layout
    }

    /// The environment settings.
    pub fn config(&self) -> &EnvConfig {
        &self.shared.config
    }

    /// Environment `i`.
    pub fn sim(&self, i: usize) -> &Sim {
        &self.sims[i]
    }

    fn observe(&mut self, i: usize) {
        let d = self.shared.layout.size;
        self.sims[i].observe(&self.shared.layout, &mut self.obs[i * d..(i + 1) * d]);
    }

    /// Resets environment `i` with `seed`: a new robot, initial state and target.
    pub fn reset(&mut self, i: usize, seed: u64) -> Result<(), BatchError> {
        self.reset_with(i, seed, None, None)
    }

    /// Resets environment `i` with `seed`, its robot drawn from `robot` (a robot spec, JSON text:
    /// a concrete robot, or one with distributions) instead of the batch's spec when given, and
    /// starting at `initial` instead of the drawn initial state when given. On error nothing
    /// changes.
    pub fn reset_with(
        &mut self,
        i: usize,
        seed: u64,
        robot: Option<&str>,
        initial: Option<&InitialState>,
    ) -> Result<(), BatchError> {
        if i >= self.sims.len() {
            return Err(BatchError::Index { index: i, num_envs: self.sims.len() });
        }
        let given = robot.map(RobotSpec::parse).transpose()?.map(Arc::new);
        let robots = given.as_ref().unwrap_or(&self.robots);
        self.sims[i] = Sim::with_start(robots, &self.shared, seed, initial)?;
        self.episodes[i] = Episode { seed, robot: robot.map(str::to_string), initial: initial.cloned() };
        self.outcomes[i] = StepOutcome::default();
        self.observe(i);
        Ok(())
    }

    /// Resets environment `i` with `seed` and the robot `seed` draws from the batch's spec with
    /// the fields of `parameters` set (`(path, value)`: a path in the concrete robot JSON,
    /// `joints[1].a`, `payload.mass`; every other value as drawn), starting at `initial` when
    /// given. A path the drawn robot lacks changes nothing.
    pub fn reset_with_parameters(
        &mut self,
        i: usize,
        seed: u64,
        parameters: &[(String, serde_json::Value)],
        initial: Option<&InitialState>,
    ) -> Result<(), BatchError> {
        if i >= self.sims.len() {
            return Err(BatchError::Index { index: i, num_envs: self.sims.len() });
        }
        let mut robot: serde_json::Value =
            serde_json::from_str(&self.robots.sample(seed)?.to_json()).expect("a robot's JSON is JSON");
        for (path, value) in parameters {
            crate::parameters::set_field(&mut robot, path, value.clone())
                .map_err(|e| BatchError::Parameter { path: e.path, message: e.message })?;
        }
        self.reset_with(i, seed, Some(&robot.to_string()), initial)
    }

    /// Length of one action row.
    pub fn action_dim(&self) -> usize {
        action_dim(&self.shared.config.task, self.shared.layout.slots)
    }

    /// The parameter prior of the identification task.
    pub fn prior(&self) -> Option<&Prior> {
        self.shared.prior.as_ref()
    }

    /// Steps every environment whose `active` entry is true (all if `active` is `None`) with
    /// its row of `actions` (`N × action_dim`, checked before anything moves), in parallel.
    pub fn step(&mut self, actions: &[f32], active: Option<&[bool]>) -> Result<(), BatchError> {
        let n = self.sims.len();
        let dim = self.action_dim();
        if actions.len() != n * dim {
            return Err(BatchError::ActionShape { expected: n * dim, got: actions.len(), num_envs: n, dim });
        }
        if let Some(index) = actions.iter().position(|a| !a.is_finite()) {
            return Err(BatchError::NonFinite { index });
        }
        if let Some(a) = active
            && a.len() != n
        {
            return Err(BatchError::Index { index: a.len(), num_envs: n });
        }
        let (layout, d) = (&self.shared.layout, self.shared.layout.size);
        // Envs step in groups of up to LANES consecutive ones (their integration on the SIMD
        // lanes at once); an env's bits do not depend on its group.
        let step_chunk =
            |first: usize, sims: &mut [Sim], obs: &mut [f32], outcomes: &mut [StepOutcome], acts: &[f32]| {
                let is_active = |k: usize| active.is_none_or(|a| a[first + k]);
                let mut group: [Option<Member<'_>>; LANES] = Default::default();
                let members = sims.iter_mut().zip(outcomes.iter_mut()).zip(acts.chunks(dim)).enumerate();
                for (k, ((sim, outcome), action)) in members.filter(|&(k, _)| is_active(k)) {
                    group[k] = Some(Member { sim, action, outcome });
                }
                step_group(&mut group);
                for (_, (sim, obs)) in sims.iter().zip(obs.chunks_mut(d)).enumerate().filter(|&(k, _)| is_active(k)) {
                    sim.observe(layout, obs);
                }
            };
        let chunks = self.sims.len().div_ceil(LANES);
        if n < SEQUENTIAL_BELOW || rayon::current_num_threads() == 1 {
            let rows =
                self.sims.chunks_mut(LANES).zip(self.obs.chunks_mut(LANES * d)).zip(self.outcomes.chunks_mut(LANES));
            for (c, ((sims, obs), outcomes)) in rows.enumerate() {
                step_chunk(
                    c * LANES,
                    sims,
                    obs,
                    outcomes,
                    &actions[c * LANES * dim..((c + 1) * LANES * dim).min(n * dim)],
                );
            }
            return Ok(());
        }
        // A few contiguous chunks per thread: waking a pool thread costs about as much as
        // stepping a few environments, so tiny tasks would cost more than they save.
        let min_len = chunks.div_ceil(4 * rayon::current_num_threads()).max(SEQUENTIAL_BELOW / (2 * LANES)).max(1);
        self.sims
            .par_chunks_mut(LANES)
            .zip(self.obs.par_chunks_mut(LANES * d))
            .zip(self.outcomes.par_chunks_mut(LANES))
            .zip(actions.par_chunks(LANES * dim))
            .enumerate()
            .with_min_len(min_len)
            .for_each(|(c, (((sims, obs), outcomes), acts))| step_chunk(c * LANES, sims, obs, outcomes, acts));
        Ok(())
    }
}
