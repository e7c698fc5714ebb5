//! Synthetic datasets: many episodes of randomly built robots under built-in excitations,
//! recorded exactly and then measured, in parallel and independent of the thread count.
//!
//! A [`Generator`] is made once from a spec; [`Generator::generate`] fills the records and labels
//! of a range of episodes (episode `i` of a dataset seeded `s` uses seed `s + i`), and
//! [`Generator::measure`] turns exact records into measured ones (see [`sensing`]).

pub mod config;
pub mod episode;
pub mod excitation;
mod labels;
pub mod layout;
pub mod sensing;

use crate::config::{EnvConfig, ImuConfig};
use crate::error::SpecError;
use crate::sensor_suite::SensorSetup;
use crate::sim::MAX_DOF;
use config::DatasetConfig;
use episode::{Episode, EpisodeContext};
use layout::{ChannelLayout, LabelLayout};
use rayon::prelude::*;
use sensing::EpisodeNoise;
use serde_json::Value;

/// The output of [`Generator::generate`] for `n` episodes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Records {
    /// Exact signals, `n × samples × channels`.
    pub clean: Vec<f32>,
    /// Int labels, `n × layout.ints`.
    pub ints: Vec<i64>,
    /// Float labels, `n × layout.floats`.
    pub floats: Vec<f64>,
    /// Each episode's robot as JSON text.
    pub robots: Vec<String>,
}

/// Everything needed to make episodes of one spec.
#[derive(Debug)]
pub struct Generator {
    spec: String,
    env: EnvConfig,
    dataset: DatasetConfig,
    sensors: Option<SensorSetup>,
    /// Channel names and positions.
    pub channels: ChannelLayout,
    /// Label names, shapes and positions.
    pub labels: LabelLayout,
    /// Output samples per episode (the spec's control steps).
    pub samples: usize,
}

fn joint_rows(spec: &str) -> Result<usize, SpecError> {
    let value: Value = serde_json::from_str(spec).map_err(|e| SpecError::invalid(".", e.to_string()))?;
    let rows = value.pointer("/robot/joints").and_then(Value::as_array).map_or(0, Vec::len);
    if rows == 0 || rows > MAX_DOF {
        return Err(SpecError::invalid("robot.joints", format!("a dataset spec needs 1 to {MAX_DOF} joint rows")));
    }
    Ok(rows)
}

impl Generator {
    /// Reads and checks a spec (JSON text): its robot, simulation, actuation, IMU, excitation and
    /// sensing sections; draws one episode to check that the draws are valid.
    pub fn new(spec: &str) -> Result<Self, SpecError> {
        let env = EnvConfig::from_spec(spec)?;
        let dataset = DatasetConfig::from_spec(spec)?;
        let sensors = ImuConfig::from_spec(spec)?.map(|c| SensorSetup::new(&c)).transpose()?;
        let joints = joint_rows(spec)?;
        let imu_slots = sensors.as_ref().map_or(0, |s| s.per_link * joints);
        let names = dataset.copies.iter().map(|c| c.name.clone()).collect();
        let generator = Self {
            spec: spec.to_string(),
            env,
            channels: ChannelLayout::new(names, joints, imu_slots),
            labels: LabelLayout::new(joints, imu_slots),
            samples: env.episode_steps(),
            dataset,
            sensors,
        };
        Episode::new(&generator.context(), 0)?;
        Ok(generator)
    }

    fn context(&self) -> EpisodeContext<'_> {
        EpisodeContext {
            spec: &self.spec,
            env: &self.env,
            dataset: &self.dataset,
            sensors: self.sensors.as_ref(),
            channels: &self.channels,
            labels: &self.labels,
            samples: self.samples,
        }
    }

    /// Values per episode record (`samples × channels`).
    pub fn record_len(&self) -> usize {
        self.samples * self.channels.channels.len()
    }

    /// Output rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        1.0 / self.env.control_dt()
    }

    /// True when measuring changes the record (some noise is on).
    pub fn has_noise(&self) -> bool {
        !self.dataset.sensing.joints_exact() || (self.sensors.is_some() && self.dataset.sensing.imu_noise)
    }

    /// Records episodes `first .. first + count` of a dataset seeded `seed`, in parallel on the
    /// current rayon pool; the bytes do not depend on the pool's size.
    pub fn generate(&self, seed: u64, first: u64, count: usize) -> Result<Records, SpecError> {
        let ctx = self.context();
        let (len, ni, nf) = (self.record_len(), self.labels.ints, self.labels.floats);
        let mut out = Records {
            clean: vec![0.0; count * len],
            ints: vec![0; count * ni],
            floats: vec![0.0; count * nf],
            robots: vec![String::new(); count],
        };
        out.clean
            .par_chunks_mut(len.max(1))
            .zip(out.ints.par_chunks_mut(ni))
            .zip(out.floats.par_chunks_mut(nf))
            .zip(out.robots.par_iter_mut())
            .enumerate()
            .try_for_each(|(i, (((record, ints), floats), robot))| {
                let episode_seed = seed.wrapping_add(first).wrapping_add(i as u64);
                let episode = Episode::new(&ctx, episode_seed)?;
                let diverged = episode.record(&ctx, record);
                episode.write_labels(&self.labels, episode_seed, diverged, ints, floats);
                *robot = episode.robot.to_json();
                Ok::<(), SpecError>(())
            })?;
        Ok(out)
    }

    /// Measures exact records (`n × record_len`) into `out` with the spec's sensing model (or
    /// `sensing`), each episode with its noise seed, dof and IMU mask from `ints` (the int labels
    /// of the same episodes); in parallel.
    pub fn measure(
        &self,
        sensing: Option<&config::SensingConfig>,
        clean: &[f32],
        ints: &[i64],
        out: &mut [f32],
    ) -> Result<(), SpecError> {
        let sensing = sensing.unwrap_or(&self.dataset.sensing);
        let (len, ni) = (self.record_len(), self.labels.ints);
        let n = clean.len() / len.max(1);
        if clean.len() != n * len || out.len() != clean.len() || ints.len() != n * ni {
            return Err(SpecError::invalid("records", "clean, labels and output sizes do not match the layout"));
        }
        let (seed_at, dof_at) = (self.labels.get("noise_seed").offset, self.labels.get("dof").offset);
        let mask = self.labels.labels.iter().find(|l| l.name == "imu_mask").map(|l| (l.offset, l.size()));
        out.par_chunks_mut(len.max(1)).zip(clean.par_chunks(len.max(1))).zip(ints.par_chunks(ni)).try_for_each(
            |((out, clean), ints)| {
                let episode = EpisodeNoise {
                    noise_seed: ints[seed_at] as u64,
                    dof: (ints[dof_at].max(0) as usize).min(self.channels.joints),
                    imu_mask: mask.map_or(&[][..], |(o, s)| &ints[o..o + s]),
                };
                let imu = self.sensors.as_ref();
                sensing::measure(sensing, &self.channels, imu, self.rate_hz(), episode, clean, out)
            },
        )
    }
}
