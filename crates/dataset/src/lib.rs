//! Synthetic datasets: many episodes of randomly built robots under built-in excitations,
//! recorded exactly and then measured, in parallel and independent of the thread count.
//!
//! A [`Generator`] is made once from a spec; [`Generator::generate`] fills the records and labels
//! of a range of episodes (episode `i` of a dataset seeded `s` uses seed `s + i`), and
//! [`Generator::measure`] turns exact records into measured ones under a [`SensingConfig`].
//! The modules are private; the items re-exported here are the crate's surface.

mod config;
mod drive;
mod episode;
mod excitation;
mod labels;
mod lanes;
mod layout;
mod mixed_lanes;
mod sensing;

pub use config::{Derivatives, SensingConfig};
pub use layout::{Channel, ChannelLayout, JOINT_QUANTITIES, Label, LabelKind, LabelLayout};

use aaria_dynamics::LANES;
use aaria_robot::MAX_DOF;
use aaria_robot::SensorSetup;
use aaria_robot::SpecError;
use aaria_robot::{ImuConfig, Setup};
use aaria_robot::{RobotSpec, SpecFile};
use config::DatasetConfig;
use episode::{Episode, EpisodeContext};
use rayon::prelude::*;
use sensing::EpisodeNoise;
use std::sync::atomic::{AtomicBool, Ordering};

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

/// Why [`Generator::generate_on`] made no records.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// An episode's draws are invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The thread pool could not be made.
    #[error("threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// The caller's stop flag was raised (an interrupt) before every episode was recorded.
    #[error("stopped before all episodes were recorded")]
    Stopped,
}

/// Everything needed to make episodes of one spec.
#[derive(Debug)]
pub struct Generator {
    /// The spec's robot section, read once.
    robots: RobotSpec,
    setup: Setup,
    dataset: DatasetConfig,
    sensors: Option<SensorSetup>,
    /// Channel names and positions.
    channels: ChannelLayout,
    /// Label names, shapes and positions.
    labels: LabelLayout,
    /// Output samples per episode (the spec's control steps).
    samples: usize,
}

/// Joint rows of the dataset's channels: the most rows a robot of the spec has (no padding).
fn joint_rows(robots: &RobotSpec) -> Result<usize, SpecError> {
    let rows = robots.max_rows();
    if rows == 0 || rows > MAX_DOF {
        return Err(SpecError::invalid("robot.joints", format!("a dataset spec needs 1 to {MAX_DOF} joint rows")));
    }
    Ok(rows)
}

impl Generator {
    /// Channel names, units and positions in a record.
    pub fn channels(&self) -> &ChannelLayout {
        &self.channels
    }

    /// Label names, shapes and positions.
    pub fn labels(&self) -> &LabelLayout {
        &self.labels
    }

    /// Output samples per episode (the spec's control steps).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Reads and checks a spec (JSON text): its robot, simulation, actuation, IMU, excitation and
    /// sensing sections; draws one episode to check that the draws are valid.
    pub fn new(spec: &str) -> Result<Self, SpecError> {
        Self::from_file(&SpecFile::parse(spec)?)
    }

    /// [`Generator::new`] of a parsed spec file.
    pub fn from_file(file: &SpecFile) -> Result<Self, SpecError> {
        let setup = Setup::from_file(file)?;
        aaria_robot::check_choices_of(file.document())?;
        let dataset = DatasetConfig::from_file(file)?;
        let sensors = ImuConfig::from_file(file)?.map(|c| SensorSetup::new(&c)).transpose()?;
        let robots = RobotSpec::from_file(file)?;
        let joints = joint_rows(&robots)?;
        let imu_slots = sensors.as_ref().map_or(0, |s| s.per_link * joints);
        let names = dataset.copies.iter().map(|c| c.name.clone()).collect();
        let generator = Self {
            robots,
            setup,
            channels: ChannelLayout::new(names, joints, imu_slots, dataset.sensing.tool_position),
            labels: LabelLayout::new(joints, imu_slots),
            samples: setup.episode_steps(),
            dataset,
            sensors,
        };
        Episode::new(&generator.context(), 0)?;
        Ok(generator)
    }

    fn context(&self) -> EpisodeContext<'_> {
        EpisodeContext {
            robots: &self.robots,
            setup: &self.setup,
            dataset: &self.dataset,
            sensors: self.sensors.as_ref(),
            channels: &self.channels,
            samples: self.samples,
        }
    }

    /// Values per episode record (`samples × channels`).
    pub fn record_len(&self) -> usize {
        self.samples * self.channels.channels.len()
    }

    /// Output rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        1.0 / self.setup.control_dt()
    }

    /// True when measuring changes the record (some noise is on).
    pub fn has_noise(&self) -> bool {
        !self.dataset.sensing.joints_exact() || (self.sensors.is_some() && self.dataset.sensing.imu_noise)
    }

    /// [`Generator::generate`] on a pool of its own of `threads` threads (at least one), or on
    /// the current rayon pool when `None`; the bytes are the same either way.
    pub fn generate_on(
        &self,
        threads: Option<usize>,
        seed: u64,
        first: u64,
        count: usize,
        stop: &AtomicBool,
    ) -> Result<Records, GenerateError> {
        let run = || self.generate_until(seed, first, count, stop);
        match threads {
            None => run(),
            Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build()?.install(run),
        }
    }

    /// Records episodes `first .. first + count` of a dataset seeded `seed`, in parallel on the
    /// current rayon pool; the bytes do not depend on the pool's size or on `first`/`count`
    /// (episodes that qualify run four at a time in SIMD lanes, which do not interact).
    pub fn generate(&self, seed: u64, first: u64, count: usize) -> Result<Records, GenerateError> {
        self.generate_until(seed, first, count, &AtomicBool::new(false))
    }

    /// [`Generator::generate`], checking `stop` before each group of episodes: once it is raised
    /// the groups not begun are skipped and the result is [`GenerateError::Stopped`].
    pub fn generate_until(
        &self,
        seed: u64,
        first: u64,
        count: usize,
        stop: &AtomicBool,
    ) -> Result<Records, GenerateError> {
        let ctx = self.context();
        let (len, ni, nf) = (self.record_len(), self.labels.ints, self.labels.floats);
        let seeds: Vec<u64> = (0..count).map(|i| seed.wrapping_add(first).wrapping_add(i as u64)).collect();
        let episodes = seeds.par_iter().map(|&s| Episode::new(&ctx, s)).collect::<Result<Vec<_>, _>>()?;
        let mut clean = vec![0.0; count * len];
        let mut records: Vec<Option<&mut [f32]>> = clean.chunks_mut(len.max(1)).map(Some).collect();
        let tasks: Vec<(Group, Vec<&mut [f32]>)> = groups(&ctx, &episodes)
            .into_iter()
            .map(|g| {
                let outs = g.members.iter().map(|&i| records[i].take().expect("each episode in one group")).collect();
                (g, outs)
            })
            .collect();
        let diverged: Vec<(usize, bool)> = tasks
            .into_par_iter()
            .flat_map_iter(|(group, mut outs)| {
                let diverged =
                    if stop.load(Ordering::Relaxed) { Vec::new() } else { record(&ctx, &episodes, &group, &mut outs) };
                diverged.into_iter().zip(group.members).map(|(d, i)| (i, d))
            })
            .collect();
        if stop.load(Ordering::Relaxed) {
            return Err(GenerateError::Stopped);
        }
        let mut out = Records {
            clean,
            ints: vec![0; count * ni],
            floats: vec![0.0; count * nf],
            robots: vec![String::new(); count],
        };
        for (i, d) in diverged {
            let (ints, floats) = (&mut out.ints[i * ni..(i + 1) * ni], &mut out.floats[i * nf..(i + 1) * nf]);
            episodes[i].write_labels(&self.labels, seeds[i], d, ints, floats);
            out.robots[i] = episodes[i].robot.to_json();
        }
        Ok(out)
    }

    /// Measures exact records (`n × record_len`) into `out` with the spec's sensing model (or
    /// `sensing`), each episode with its noise seed, dof and IMU mask from `ints` (the int labels
    /// of the same episodes); in parallel. Each episode first looks at `stop`: once it is raised
    /// the rest are skipped and the result is [`GenerateError::Stopped`].
    pub fn measure(
        &self,
        sensing: Option<&config::SensingConfig>,
        clean: &[f32],
        ints: &[i64],
        out: &mut [f32],
        stop: &AtomicBool,
    ) -> Result<(), GenerateError> {
        let sensing = sensing.unwrap_or(&self.dataset.sensing);
        if sensing.tool_position != self.dataset.sensing.tool_position {
            return Err(GenerateError::Spec(SpecError::invalid(
                "sensing.tool_position",
                "the tool channels are fixed when the records are generated: generate again to add or drop them",
            )));
        }
        let (len, ni) = (self.record_len(), self.labels.ints);
        let n = clean.len() / len.max(1);
        if clean.len() != n * len || out.len() != clean.len() || ints.len() != n * ni {
            return Err(SpecError::invalid("records", "clean, labels and output sizes do not match the layout").into());
        }
        let (seed_at, dof_at) = (self.labels.get("noise_seed").offset, self.labels.get("dof").offset);
        let mask = self.labels.labels.iter().find(|l| l.name == "imu_mask").map(|l| (l.offset, l.size()));
        out.par_chunks_mut(len.max(1)).zip(clean.par_chunks(len.max(1))).zip(ints.par_chunks(ni)).try_for_each(
            |((out, clean), ints)| {
                if stop.load(Ordering::Relaxed) {
                    return Err(GenerateError::Stopped);
                }
                let episode = EpisodeNoise {
                    noise_seed: ints[seed_at] as u64,
                    dof: (ints[dof_at].max(0) as usize).min(self.channels.joints),
                    imu_mask: mask.map_or(&[][..], |(o, s)| &ints[o..o + s]),
                };
                let imu = self.sensors.as_ref();
                Ok(sensing::measure(sensing, &self.channels, imu, self.rate_hz(), episode, clean, out)?)
            },
        )
    }
}

/// How a group of episodes is recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Path {
    /// Lanes of one structure ([`lanes`]: semi-implicit Euler, one-joint closed form).
    Structure,
    /// The dynamics' group entry ([`mixed_lanes`]): four at a time when the lanes take them
    /// (the exponential integrator, serial chains), alone otherwise.
    Engine { grouped: bool },
}

/// Episodes recorded together (by their index in the call) and their path.
#[derive(Clone, Debug)]
struct Group {
    path: Path,
    members: Vec<usize>,
}

/// The path of one episode.
fn path_of(ctx: &EpisodeContext<'_>, episode: &Episode) -> Path {
    if lanes::qualifies(ctx, episode) {
        Path::Structure
    } else {
        Path::Engine { grouped: mixed_lanes::qualifies(ctx, episode) }
    }
}

/// Episodes that share lanes, in order: those of [`Path::Structure`] by structure four at a
/// time, those the engine groups four at a time; every other episode alone.
fn groups(ctx: &EpisodeContext<'_>, episodes: &[Episode]) -> Vec<Group> {
    let mut by_structure: std::collections::BTreeMap<Vec<u8>, Vec<usize>> = std::collections::BTreeMap::new();
    let (mut grouped, mut groups) = (Vec::new(), Vec::new());
    for (i, e) in episodes.iter().enumerate() {
        match path_of(ctx, e) {
            Path::Structure => {
                let key = lanes::structure_key(e.model()).iter().map(|k| *k as u8).collect();
                by_structure.entry(key).or_default().push(i);
            }
            Path::Engine { grouped: true } => grouped.push(i),
            path @ Path::Engine { grouped: false } => groups.push(Group { path, members: vec![i] }),
        }
    }
    for members in by_structure.into_values() {
        groups.extend(members.chunks(LANES).map(|g| Group { path: Path::Structure, members: g.to_vec() }));
    }
    let path = Path::Engine { grouped: true };
    groups.extend(grouped.chunks(LANES).map(|g| Group { path, members: g.to_vec() }));
    groups
}

/// Records one group into its outputs (zeros); returns per member whether it diverged. A record
/// never holds a non-finite value: from the first sample that would (a runaway state beyond
/// float32's range, or accelerations of one) on, it is zero and the episode is flagged diverged.
fn record(ctx: &EpisodeContext<'_>, episodes: &[Episode], group: &Group, outs: &mut [&mut [f32]]) -> Vec<bool> {
    let width = ctx.channels.channels.len();
    let diverged = record_group(ctx, episodes, group, outs);
    diverged.into_iter().zip(outs.iter_mut()).map(|(d, out)| cut_at_first_non_finite(out, width) || d).collect()
}

/// Zeroes `record` (rows of `width` channels) from its first row holding a non-finite value on;
/// returns whether it had one.
fn cut_at_first_non_finite(record: &mut [f32], width: usize) -> bool {
    let Some(row) = record.chunks_exact(width.max(1)).position(|r| r.iter().any(|v| !v.is_finite())) else {
        return false;
    };
    record[row * width..].fill(0.0);
    true
}

/// [`record`] before the check of non-finite values.
fn record_group(
    ctx: &EpisodeContext<'_>,
    episodes: &[Episode],
    Group { path, members }: &Group,
    outs: &mut [&mut [f32]],
) -> Vec<bool> {
    let members: Vec<&Episode> = members.iter().map(|&i| &episodes[i]).collect();
    if let Path::Engine { .. } = path {
        return mixed_lanes::record_group(ctx, &members, outs);
    }
    if let Ok(diverged) = lanes::record_group(ctx, &members, outs) {
        return diverged;
    }
    // A sweep that fails in one lane of a structure's lanes fails all four: each member alone in
    // the lanes then, so the others keep the bytes they have in any group (the engine only for
    // the one that fails again).
    members
        .iter()
        .zip(outs.iter_mut())
        .map(|(e, o)| {
            o.fill(0.0);
            match lanes::record_group(ctx, &[*e], std::slice::from_mut(o)) {
                Ok(d) => d[0],
                Err(_) => {
                    o.fill(0.0);
                    mixed_lanes::record_group(ctx, &[*e], std::slice::from_mut(o))[0]
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::cut_at_first_non_finite;

    #[test]
    fn a_record_is_cut_at_its_first_non_finite_sample() {
        let mut record = vec![1.0, 2.0, 3.0, f32::INFINITY, 5.0, 6.0, 7.0, f32::NAN];
        assert!(cut_at_first_non_finite(&mut record, 2));
        assert_eq!(record, [1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let mut finite = vec![1.0; 6];
        assert!(!cut_at_first_non_finite(&mut finite, 3));
        assert_eq!(finite, [1.0; 6]);
    }
}
