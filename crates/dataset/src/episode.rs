//! One dataset episode: a robot drawn from the spec, simulated from rest once per copy under
//! the copy's excitation, its exact signals written at the output rate (one sample per control
//! step, `t = 0, Δ, …, (T−1)·Δ`).

use super::config::DatasetConfig;
use super::excitation::Profile;
use super::layout::{ChannelLayout, LabelLayout};
use aaria_dynamics::{
    Actuation, Data, Drive, DynamicsError, JointKind, Model, State, StepOptions, advance, evaluate_state, rnea,
    set_effort,
};
use aaria_robot::MAX_DOF;
use aaria_robot::Setup;
use aaria_robot::SpecError;
use aaria_robot::ideal_readings;
use aaria_robot::{JointType, RobotDescription};
use aaria_robot::{RobotSpec, Stream};
use aaria_robot::{SensorSetup, SensorSuite};

/// Motion-controlled joints follow their profile from where they start.
struct ProfileDrive<'a> {
    profiles: &'a [Profile],
    motion: [bool; MAX_DOF],
    start: [f64; MAX_DOF],
    /// The torque profiles are the efforts at every instant (no gravity compensation, which a
    /// controller updates at its own rate and holds).
    continuous_effort: bool,
}

impl Drive for ProfileDrive<'_> {
    fn effort(&self, t: f64, effort: &mut [f64]) -> bool {
        if !self.continuous_effort {
            return false;
        }
        for (k, e) in effort.iter_mut().enumerate().filter(|(k, _)| !self.motion[*k]) {
            *e = self.profiles[k].value(t);
        }
        true
    }

    fn prescribed(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        for k in (0..q.len()).filter(|&k| self.motion[k]) {
            let [x, v, a] = self.profiles[k].motion(t);
            q[k] = self.start[k] + x - self.profiles[k].motion(0.0)[0];
            qd[k] = v;
            qdd[k] = a;
        }
    }
}

/// What every episode of a dataset shares.
#[derive(Debug)]
pub(crate) struct EpisodeContext<'a> {
    /// The spec's robot section, read once.
    pub robots: &'a RobotSpec,
    /// Simulation and actuation.
    pub setup: &'a Setup,
    /// Copies and sensing.
    pub dataset: &'a DatasetConfig,
    /// IMUs, when the spec has them.
    pub sensors: Option<&'a SensorSetup>,
    /// Channels.
    pub channels: &'a ChannelLayout,
    /// Output samples per episode.
    pub samples: usize,
}

/// One episode's robot, realised excitations and sensors.
#[derive(Debug)]
pub(crate) struct Episode {
    /// The concrete robot.
    pub robot: RobotDescription,
    model: Model,
    /// Per copy, per joint.
    profiles: Vec<[Profile; MAX_DOF]>,
    /// The IMUs (mounts, noise seed), when the spec has them.
    pub sensors: Option<SensorSuite>,
    /// The episode's noise seed (63 bits).
    pub noise_seed: u64,
}

impl Episode {
    /// Draws robot, excitations and sensor mounts of `seed`.
    pub(crate) fn new(ctx: &EpisodeContext<'_>, seed: u64) -> Result<Self, SpecError> {
        let robot = ctx.robots.sample(seed)?;
        let model = robot.to_model()?;
        if model.nv() > ctx.channels.joints {
            return Err(SpecError::invalid("robot.joints", "a robot has more joints than the channels hold"));
        }
        let mut rng = Stream::Excitation.rng(seed);
        let mut profiles = Vec::with_capacity(ctx.dataset.copies.len());
        for (c, copy) in ctx.dataset.copies.iter().enumerate() {
            let mut realised = [Profile::Zero; MAX_DOF];
            for (k, (path, spec)) in copy.sample(c, model.nv(), &mut rng)?.into_iter().enumerate() {
                let joint = model.joint_of_dof(k);
                let motion = joint.actuation == Actuation::Motion;
                if motion && !spec.is_smooth() {
                    return Err(SpecError::invalid(
                        path,
                        "a motion-controlled joint needs sine, fourier, random or zero",
                    ));
                }
                let default_peak = match (motion, joint.kind) {
                    (false, JointKind::Prismatic) => ctx.setup.action.prismatic_effort,
                    (false, _) => ctx.setup.action.revolute_effort,
                    (true, JointKind::Prismatic) => 0.1,
                    (true, _) => 0.5,
                };
                realised[k] = spec.realise(&path, default_peak, ctx.setup.simulation.duration, &mut rng)?;
            }
            profiles.push(realised);
        }
        let rate_hz = 1.0 / ctx.setup.control_dt();
        let sensors =
            ctx.sensors.map(|s| SensorSuite::new(s, &robot, seed, rate_hz, ctx.channels.joints)).transpose()?;
        let noise_seed = match &sensors {
            Some(s) => s.noise_seed,
            None => super::sensing::noise_seed(seed),
        };
        Ok(Self { robot, model, profiles, sensors, noise_seed })
    }

    /// The episode's dynamics model.
    pub(crate) fn model(&self) -> &Model {
        &self.model
    }

    /// The realised excitation of joint `k` in copy `c`.
    pub(crate) fn profile(&self, c: usize, k: usize) -> &Profile {
        &self.profiles[c][k]
    }

    /// Simulates every copy into `out` (`samples × channels`, row-major); returns whether any
    /// copy diverged (its later samples are then zero).
    pub(crate) fn record(&self, ctx: &EpisodeContext<'_>, out: &mut [f32]) -> bool {
        let mut data = Data::new(&self.model);
        let mounts = self.sensors.as_ref().map_or(0, |s| s.mounts().len());
        let mut imu_buf = vec![0.0; 6 * mounts];
        let mut diverged = false;
        for c in 0..self.profiles.len() {
            let r = self.record_copy(ctx, c, &mut data, &mut imu_buf, out);
            diverged |= r.is_err();
        }
        diverged
    }

    fn effort(&self, ctx: &EpisodeContext<'_>, data: &mut Data, c: usize, state: &State, out: &mut [f64]) {
        let n = self.model.nv();
        out.fill(0.0);
        if ctx.setup.action.gravity_compensation {
            let zeros = [0.0; MAX_DOF];
            if let Ok(g) = rnea(&self.model, data, &state.q, &zeros[..n], &zeros[..n]) {
                out.copy_from_slice(g);
            }
        }
        for (k, e) in out.iter_mut().enumerate() {
            *e += self.profiles[c][k].value(state.t);
        }
    }

    fn record_copy(
        &self,
        ctx: &EpisodeContext<'_>,
        c: usize,
        data: &mut Data,
        imu: &mut [f64],
        out: &mut [f32],
    ) -> Result<(), DynamicsError> {
        let n = self.model.nv();
        let mut motion = [false; MAX_DOF];
        for (k, m) in motion.iter_mut().enumerate().take(n) {
            *m = self.model.joint_of_dof(k).actuation == Actuation::Motion;
        }
        let continuous_effort = !ctx.setup.action.gravity_compensation;
        let drive = ProfileDrive { profiles: &self.profiles[c], motion, start: [0.0; MAX_DOF], continuous_effort };
        let sim = &ctx.setup.simulation;
        let opts = StepOptions { dt: sim.dt, substeps: 1, integrator: sim.integrator };
        let mut state = State::zeros(&self.model);
        let mut effort = [0.0; MAX_DOF];
        let width = ctx.channels.channels.len();
        for (i, row) in out.chunks_exact_mut(width).take(ctx.samples).enumerate() {
            state.t = i as f64 * ctx.setup.control_dt();
            self.effort(ctx, data, c, &state, &mut effort[..n]);
            set_effort(&self.model, data, &effort[..n])?;
            evaluate_state(&self.model, data, &mut state, &drive)?;
            self.write_sample(ctx, c, data, &state, imu, row)?;
            for s in 0..sim.substeps {
                if s > 0 {
                    self.effort(ctx, data, c, &state, &mut effort[..n]);
                }
                advance(&self.model, data, &mut state, &effort[..n], &drive, &opts)?;
            }
        }
        Ok(())
    }

    fn write_sample(
        &self,
        ctx: &EpisodeContext<'_>,
        c: usize,
        data: &mut Data,
        state: &State,
        imu: &mut [f64],
        row: &mut [f32],
    ) -> Result<(), DynamicsError> {
        let n = self.model.nv();
        let layout = ctx.channels;
        let qdd: [f64; MAX_DOF] = std::array::from_fn(|k| if k < n { data.qdd[k] } else { 0.0 });
        for k in 0..n {
            for (q, v) in [data.tau[k], state.q[k], state.qd[k], qdd[k]].into_iter().enumerate() {
                row[layout.joint_channel(c, q, k)] = v as f32;
            }
        }
        let Some(suite) = &self.sensors else { return Ok(()) };
        let m = suite.mounts().len();
        let (rate, force) = imu.split_at_mut(3 * m);
        ideal_readings(&self.model, data, [&state.q, &state.qd, &qdd[..n]], suite.mounts(), rate, force)?;
        for (k, &slot) in suite.slots().iter().enumerate() {
            let at = layout.imu_channel(c, slot);
            for a in 0..3 {
                row[at + a] = rate[3 * k + a] as f32;
                row[at + 3 + a] = force[3 * k + a] as f32;
            }
        }
        Ok(())
    }

    /// Writes the labels (see [`LabelLayout::new`]) into the episode's int and float buffers.
    pub(crate) fn write_labels(
        &self,
        labels: &LabelLayout,
        seed: u64,
        diverged: bool,
        ints: &mut [i64],
        floats: &mut [f64],
    ) {
        ints.fill(0);
        floats.fill(0.0);
        let mut int = |name: &str, k: usize, v: i64| ints[labels.get(name).offset + k] = v;
        int("seed", 0, seed as i64);
        int("noise_seed", 0, self.noise_seed as i64);
        int("dof", 0, self.model.nv() as i64);
        int("diverged", 0, i64::from(diverged));
        for (k, j) in self.robot.joints.iter().enumerate() {
            let code = match j.kind {
                JointType::Revolute => 1,
                JointType::Prismatic => 2,
                JointType::Fixed => 3,
            };
            int("joint_type", k, code);
            int("motion_controlled", k, i64::from(j.control == aaria_robot::Control::Motion));
        }
        if let Some(suite) = &self.sensors {
            for (&slot, mount) in suite.slots().iter().zip(suite.mounts()) {
                int("imu_mask", slot, 1);
                let p = mount.position.to_array();
                floats[labels.get("imu_position").offset + 3 * slot..][..3].copy_from_slice(&p);
            }
        }
        super::labels::write_float_labels(&self.robot, &self.model, labels, floats);
    }
}
