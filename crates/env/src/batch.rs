//! A batch of environments stepped in parallel into one preallocated buffer per output.
//!
//! Environment `i` reset with seed `s` is the same as a batch of one reset with seed `s`: nothing
//! depends on the batch size or the number of threads.

use crate::config::{EnvConfig, ImuConfig, TaskConfig};
use crate::error::SpecError;
use crate::observation::ObsConfig;
use crate::sensor_suite::SensorSetup;
use crate::sim::{ObsLayout, Shared, Sim, StepOutcome, action_dim};
use crate::sysid::Prior;
use rayon::prelude::*;

/// Why a batch call was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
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
}

/// Batches smaller than this (or any batch on a one-thread pool) step on the calling thread: no
/// pool wake-up.
const SEQUENTIAL_BELOW: usize = 8;

/// `N` environments of one spec.
#[derive(Debug)]
pub struct Batch {
    spec: String,
    config: EnvConfig,
    shared: Shared,
    sims: Vec<Sim>,
    layout: ObsLayout,
    /// Observations, row-major `N × layout.size`.
    pub obs: Vec<f32>,
    /// Per environment, the last step's outcome.
    pub outcomes: Vec<StepOutcome>,
}

impl Batch {
    /// Builds `num_envs` environments of `spec` (JSON text), environment `i` seeded `seed + i`.
    pub fn new(spec: &str, num_envs: usize, seed: u64) -> Result<Self, BatchError> {
        let config = EnvConfig::from_spec(spec)?;
        let sensors = ImuConfig::from_spec(spec)?.map(|c| SensorSetup::new(&c)).transpose()?;
        let prior = matches!(config.task, TaskConfig::Sysid { .. }).then(|| Prior::from_spec(spec)).transpose()?;
        let per_link = sensors.as_ref().map(|s| s.per_link);
        let layout = ObsLayout::new(&config.task, per_link, &ObsConfig::from_spec(spec)?)?;
        let shared = Shared { sensors, prior };
        let sims = (0..num_envs as u64)
            .map(|i| Sim::new(spec, &config, &shared, seed.wrapping_add(i)))
            .collect::<Result<Vec<_>, _>>()?;
        let mut batch = Self {
            spec: spec.to_string(),
            config,
            shared,
            sims,
            obs: vec![0.0; num_envs * layout.size],
            layout,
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
        &self.layout
    }

    /// The environment settings.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// Environment `i`.
    pub fn sim(&self, i: usize) -> &Sim {
        &self.sims[i]
    }

    fn observe(&mut self, i: usize) {
        let d = self.layout.size;
        self.sims[i].observe(&self.layout, &mut self.obs[i * d..(i + 1) * d]);
    }

    /// Resets environment `i` with `seed`: a new robot, initial state and target.
    pub fn reset(&mut self, i: usize, seed: u64) -> Result<(), BatchError> {
        if i >= self.sims.len() {
            return Err(BatchError::Index { index: i, num_envs: self.sims.len() });
        }
        self.sims[i] = Sim::new(&self.spec, &self.config, &self.shared, seed)?;
        self.outcomes[i] = StepOutcome::default();
        self.observe(i);
        Ok(())
    }

    /// Length of one action row.
    pub fn action_dim(&self) -> usize {
        action_dim(&self.config.task)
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
        let (layout, d) = (&self.layout, self.layout.size);
        let step_one = |i: usize, sim: &mut Sim, obs: &mut [f32], outcome: &mut StepOutcome, action: &[f32]| {
            if active.is_none_or(|a| a[i]) {
                *outcome = sim.step(action);
                sim.observe(layout, obs);
            }
        };
        if n < SEQUENTIAL_BELOW || rayon::current_num_threads() == 1 {
            let rows = self.sims.iter_mut().zip(self.obs.chunks_mut(d)).zip(self.outcomes.iter_mut());
            for (i, ((sim, obs), outcome)) in rows.enumerate() {
                step_one(i, sim, obs, outcome, &actions[i * dim..(i + 1) * dim]);
            }
            return Ok(());
        }
        // A few contiguous chunks per thread: waking a pool thread costs about as much as
        // stepping a few environments, so tiny tasks would cost more than they save.
        let min_len = n.div_ceil(4 * rayon::current_num_threads()).max(SEQUENTIAL_BELOW / 2);
        self.sims
            .par_iter_mut()
            .zip(self.obs.par_chunks_mut(d))
            .zip(self.outcomes.par_iter_mut())
            .zip(actions.par_chunks(dim))
            .enumerate()
            .with_min_len(min_len)
            .for_each(|(i, (((sim, obs), outcome), action))| step_one(i, sim, obs, outcome, action));
        Ok(())
    }
}
