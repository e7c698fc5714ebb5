//! The IMUs of one environment: mounts on the episode's robot, one sensor each, read once per
//! control step into fixed slots (link slots × sensors per link × 6 channels).

use crate::MAX_DOF;
use crate::description::RobotDescription;
use crate::error::SpecError;
use crate::mounts::{Placement, default_mounts, each_ideal_reading};
use crate::spec::Stream;
use aaria_dynamics::{Data, DynamicsError, Model};
use aaria_imu::{Components, Imu, ImuOptions, Mount, NoiseModel, NoisePlan, Progress, Sensors};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, OnceLock};

/// What every environment of a batch shares: the realised noise model and the placement.
#[derive(Clone, Debug)]
pub struct SensorSetup {
    model: Arc<NoiseModel>,
    /// The model's plan at the first output rate asked for (every sensor of a batch or dataset
    /// runs at one rate, so they all share it).
    plan: OnceLock<Arc<NoisePlan>>,
    placement: Placement,
    misalignment: f64,
    /// Sensors per link.
    pub per_link: usize,
}

impl SensorSetup {
    /// Realises the preset once (about 2 ms).
    pub fn new(config: &ImuConfig) -> Result<Self, SpecError> {
        let spec =
            aaria_imu::ImuSpec::preset(&config.preset).map_err(|e| SpecError::invalid("imu.preset", e.to_string()))?;
        let model =
            NoiseModel::new(&spec).map_err(|e| SpecError::invalid(format!("imu.{}", e.field()), e.to_string()))?;
        let placement = config.placement()?;
        let per_link = match &placement {
            Placement::Fractions(v) | Placement::Distances(v) => v.len(),
        };
        Ok(Self {
            model: Arc::new(model),
            plan: OnceLock::new(),
            placement,
            misalignment: spec.mount_misalignment_sigma,
            per_link,
        })
    }

    /// One sensor of the preset reading at `rate_hz`, its noise from stream `sensor` of `seed`.
    pub fn imu(&self, rate_hz: f64, seed: u64, sensor: u32) -> Result<Imu, SpecError> {
        let options = ImuOptions { rate_hz, decimation: 1, seed, sensor, components: Components::ALL };
        let invalid = |e: aaria_imu::ImuError| SpecError::invalid("imu", e.to_string());
        Imu::planned(self.plan_at(rate_hz).map_err(invalid)?, &options).map_err(invalid)
    }

    /// `count` sensors of the preset reading at `rate_hz`, sensor `k` from stream `k` of `seed`
    /// (each as [`SensorSetup::imu`] with `sensor = k`, kept compactly).
    pub fn sensors(&self, rate_hz: f64, seed: u64, count: usize) -> Result<Sensors, SpecError> {
        let invalid = |e: aaria_imu::ImuError| SpecError::invalid("imu", e.to_string());
        Sensors::new(self.plan_at(rate_hz).map_err(invalid)?, seed, Components::ALL, count).map_err(invalid)
    }

    /// The noise plan at `rate_hz` (Hz): the cached one when it has that rate.
    fn plan_at(&self, rate_hz: f64) -> Result<Arc<NoisePlan>, aaria_imu::ImuError> {
        match self.plan.get() {
            Some(plan) if plan.rate_hz() == rate_hz => return Ok(Arc::clone(plan)),
            _ => {}
        }
        let plan = NoisePlan::new(Arc::clone(&self.model), rate_hz)?;
        let _ = self.plan.set(Arc::clone(&plan));
        Ok(plan)
    }
}

/// The sensors of one episode.
#[derive(Clone, Debug)]
pub struct SensorSuite {
    mounts: Vec<Mount>,
    /// Sensor `k` reads at mount `k`.
    sensors: Sensors,
    /// Per mount: its slot (`body · per_link + index on the link`).
    slots: Vec<usize>,
    /// Per slot: gyro xyz (rad/s), accel xyz (m/s²) of the last reading.
    readings: Vec<f32>,
    /// Per slot: 1 when a sensor is there.
    mask: Vec<f32>,
    /// Master seed of the sensors' noise streams (sensor `k` reads stream index `k`).
    noise_seed: u64,
}

impl SensorSuite {
    /// Per slot: gyro xyz (rad/s), then accel xyz (m/s²) of the last reading (`6 × slots`).
    pub fn readings(&self) -> &[f32] {
        &self.readings
    }

    /// Per slot: 1 when a sensor is there, else 0.
    pub fn mask(&self) -> &[f32] {
        &self.mask
    }

    /// Master seed of the sensors' noise streams (sensor `k` reads stream index `k`).
    pub fn noise_seed(&self) -> u64 {
        self.noise_seed
    }

    /// Mounts on `robot` and sensors reading at `rate_hz`, with noise and misalignment drawn
    /// from the noise stream of `seed`; the readings have `link_slots` link slots (at least the
    /// robot's bodies, at most [`MAX_DOF`]).
    pub fn new(
        setup: &SensorSetup,
        robot: &RobotDescription,
        seed: u64,
        rate_hz: f64,
        link_slots: usize,
    ) -> Result<Self, SpecError> {
        if link_slots > MAX_DOF || robot.joints.len() > link_slots {
            let message =
                format!("IMUs need at most {} bodies (this robot has {})", link_slots.min(MAX_DOF), robot.joints.len());
            return Err(SpecError::invalid("robot.joints", message));
        }
        let mut noise = Stream::Noise.rng(seed);
        // 63 bits, so the seed fits a numpy int64 in the labels.
        let (mount_seed, noise_seed) = (noise.next_u64(), noise.next_u64() >> 1);
        let mounts = default_mounts(robot, &setup.placement, setup.misalignment, mount_seed)?;
        let slots_total = link_slots * setup.per_link;
        let mut slots = Vec::with_capacity(mounts.len());
        let mut per_body = [0usize; MAX_DOF];
        for m in &mounts {
            slots.push(m.body * setup.per_link + per_body[m.body]);
            per_body[m.body] += 1;
        }
        let sensors = setup.sensors(rate_hz, noise_seed, mounts.len())?;
        let mut mask = vec![0.0; slots_total];
        for &s in &slots {
            mask[s] = 1.0;
        }
        Ok(Self { mounts, sensors, slots, readings: vec![0.0; 6 * slots_total], mask, noise_seed })
    }

    /// The mounts, in sensor order.
    pub fn mounts(&self) -> &[Mount] {
        &self.mounts
    }

    /// Per mount, its observation slot; there are `mask.len()` slots.
    pub fn slots(&self) -> &[usize] {
        &self.slots
    }

    /// Per sensor (in mount order), how far it is into its run (the suite reads whole output
    /// samples: no partial decimation window).
    pub fn progress(&self) -> Vec<SensorProgress> {
        let progress = |k| Progress { readings: self.sensors.readings(k), ..Progress::default() };
        (0..self.sensors.len()).map(|k| SensorProgress::from(progress(k))).collect()
    }

    /// Puts every sensor where `progress` says (one entry per mount, see [`Imu::resume`]; no
    /// partial window) with `readings` as the last reading of every slot: the suite then
    /// continues bit for bit like the one `progress` and `readings` were taken from. Costs one
    /// noise step per reading made. On error nothing changes.
    pub fn resume(&mut self, progress: &[SensorProgress], readings: &[f32]) -> Result<(), SpecError> {
        if progress.len() != self.sensors.len() {
            let message = format!("expected {} sensors, got {}", self.sensors.len(), progress.len());
            return Err(SpecError::invalid("sensors.progress", message));
        }
        if readings.len() != self.readings.len() {
            let message = format!("expected {} values, got {}", self.readings.len(), readings.len());
            return Err(SpecError::invalid("sensors.readings", message));
        }
        if let Some(k) = progress.iter().position(|p| p.window != 0) {
            let message = "must be 0: the suite's sensors read whole output samples (decimation 1)";
            return Err(SpecError::invalid(format!("sensors.progress[{k}].window"), message));
        }
        for (k, p) in progress.iter().enumerate() {
            self.sensors.resume(k, p.readings);
        }
        self.readings.copy_from_slice(readings);
        Ok(())
    }

    /// Reads every sensor at the state `(q, qd, qdd)`: one output sample each.
    pub fn sample(&mut self, model: &Model, data: &mut Data, state: [&[f64]; 3]) -> Result<(), DynamicsError> {
        let Self { mounts, sensors, slots, readings, .. } = self;
        each_ideal_reading(model, data, state, mounts, |k, r, f| {
            let reading = sensors.sample(k, r, f);
            let out = &mut readings[6 * slots[k]..6 * slots[k] + 6];
            for (o, v) in out.iter_mut().zip(reading.gyro.to_array().into_iter().chain(reading.accel.to_array())) {
                *o = v as f32;
            }
        })
    }
}

/// Where one sensor of a [`SensorSuite`] is in its run, as plain data (see
/// [`aaria_imu::Progress`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorProgress {
    /// Readings made since t = 0.
    pub readings: u64,
    /// Physics samples in the partial decimation window.
    pub window: usize,
    /// Sum of the window's ideal rates, rad/s, sensor frame.
    pub sum_rate: [f64; 3],
    /// Sum of the window's ideal specific forces, m/s², sensor frame.
    pub sum_force: [f64; 3],
}

impl From<Progress> for SensorProgress {
    fn from(p: Progress) -> Self {
        Self {
            readings: p.readings,
            window: p.window,
            sum_rate: p.sum_rate.to_array(),
            sum_force: p.sum_force.to_array(),
        }
    }
}

impl From<SensorProgress> for Progress {
    fn from(p: SensorProgress) -> Self {
        let v = aaria_dynamics::glam::DVec3::from_array;
        Progress { readings: p.readings, window: p.window, sum_rate: v(p.sum_rate), sum_force: v(p.sum_force) }
    }
}

/// Optional IMUs on the links, read once per control step (the `imu` field of a spec).
///
/// ```json
/// "imu": {"preset": "adis16485", "placement": "distances", "values": [0.05, 0.1, 0.15, 0.2]}
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuConfig {
    /// Sensor preset (`adis16485`, `bmi088`, `ideal`).
    #[serde(default = "default_preset")]
    pub preset: String,
    /// `fractions` of the link length or `distances` from the joint (m).
    #[serde(default = "default_placement")]
    pub placement: String,
    /// Where along each link; default the thesis's 0.1, 0.4, 0.6, 0.9 (fractions).
    #[serde(default)]
    pub values: Option<Vec<f64>>,
}

fn default_preset() -> String {
    "adis16485".into()
}

fn default_placement() -> String {
    "fractions".into()
}

#[derive(Deserialize)]
struct ImuSection {
    #[serde(default)]
    imu: Option<ImuConfig>,
}

impl ImuConfig {
    /// The `imu` field of a spec file, if any; errors name the field.
    pub fn from_spec(spec: &str) -> Result<Option<Self>, SpecError> {
        Self::from_file(&crate::SpecFile::parse(spec)?)
    }

    /// The `imu` section of a parsed spec file, if any.
    pub fn from_file(file: &crate::SpecFile) -> Result<Option<Self>, SpecError> {
        Ok(file.read::<ImuSection>()?.imu)
    }

    /// Where along each link the sensors go.
    pub fn placement(&self) -> Result<Placement, SpecError> {
        match (self.placement.as_str(), &self.values) {
            ("fractions", v) => {
                Ok(Placement::Fractions(v.clone().unwrap_or_else(|| aaria_imu::THESIS_FRACTIONS.to_vec())))
            }
            ("distances", Some(v)) => Ok(Placement::Distances(v.clone())),
            ("distances", None) => Err(SpecError::invalid("imu.values", "distances need values (m)")),
            (other, _) => {
                Err(SpecError::unknown_name("imu.placement", "placement", other, &["fractions", "distances"]))
            }
        }
    }
}
