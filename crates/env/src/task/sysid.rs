//! The identification task of `Aaria-v0`: the agent estimates the payload mass, the link masses
//! and the link lengths of the robot it drives, normalised to their prior ranges.

use aaria_dynamics::Model;
use aaria_robot::MAX_DOF;
use aaria_robot::RobotDescription;
use aaria_robot::RobotSpec;
use aaria_robot::SpecError;

/// Capacity of the estimate arrays: payload mass, then [`MAX_DOF`] link masses, then [`MAX_DOF`]
/// link lengths. A spec with `slots` joint slots estimates [`n_estimates`]`(slots)` of them.
pub const N_ESTIMATES: usize = 1 + 2 * MAX_DOF;

/// Number of estimated quantities with `slots` joint slots: payload mass, then `slots` link
/// masses, then `slots` link lengths (13 for the six slots of every shipped spec).
pub fn n_estimates(slots: usize) -> usize {
    1 + 2 * slots
}

/// Robots drawn to find the prior range of each quantity.
pub(crate) const PRIOR_DRAWS: u64 = 512;

/// The true values of one robot with `slots` joint slots: `[payload kg, link masses kg…, link
/// lengths m…]` (the first [`n_estimates`]`(slots)` entries), and which entries exist (links past
/// the robot's joints do not).
pub(crate) fn truth(
    robot: &RobotDescription,
    model: &Model,
    slots: usize,
) -> ([f64; N_ESTIMATES], [bool; N_ESTIMATES]) {
    let mut value = [0.0; N_ESTIMATES];
    let mut valid = [false; N_ESTIMATES];
    value[0] = robot.payload.map_or(0.0, |p| p.mass);
    valid[0] = true;
    for (i, joint) in model.joints().iter().enumerate().take(slots) {
        let next_a = robot.joints.get(i + 1).map_or(robot.tool.map_or(0.0, |t| t.a), |j| j.a);
        value[1 + i] = joint.body.mass;
        value[1 + slots + i] = next_a.abs();
        valid[1 + i] = true;
        valid[1 + slots + i] = true;
    }
    (value, valid)
}

/// The range of each quantity over the spec's robots.
#[derive(Clone, Debug, PartialEq)]
pub struct Prior {
    /// Lowest value seen (the first [`Prior::n_estimates`] entries).
    lo: [f64; N_ESTIMATES],
    /// Highest value seen (the first [`Prior::n_estimates`] entries).
    hi: [f64; N_ESTIMATES],
    /// Joint slots of the spec.
    slots: usize,
}

impl Prior {
    /// The lowest value of each of the [`Prior::n_estimates`] quantities (kg, m).
    pub fn low(&self) -> &[f64] {
        &self.lo[..self.n_estimates()]
    }

    /// The highest value of each of the [`Prior::n_estimates`] quantities (kg, m).
    pub fn high(&self) -> &[f64] {
        &self.hi[..self.n_estimates()]
    }

    /// Draws [`PRIOR_DRAWS`] robots (structure seeds 0, 1, …) and takes each quantity's range,
    /// pooled over the links so every link slot has the same range; `slots` joint slots.
    pub fn from_robots(robots: &RobotSpec, slots: usize) -> Result<Self, SpecError> {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for seed in 0..PRIOR_DRAWS {
            let robot = robots.sample(seed)?;
            let (value, valid) = truth(&robot, &robot.to_model()?, slots);
            for k in (0..N_ESTIMATES).filter(|&k| valid[k]) {
                let group = kind(k, slots);
                lo[group] = lo[group].min(value[k]);
                hi[group] = hi[group].max(value[k]);
            }
        }
        let widen = |g: usize| if hi[g] > lo[g] { (lo[g], hi[g]) } else { (lo[g] - 0.5, hi[g] + 0.5) };
        let ranges: [(f64, f64); 3] = std::array::from_fn(widen);
        let n = n_estimates(slots);
        let range = |k: usize| if k < n { ranges[kind(k, slots)] } else { (0.0, 0.0) };
        Ok(Self { lo: std::array::from_fn(|k| range(k).0), hi: std::array::from_fn(|k| range(k).1), slots })
    }

    /// Number of estimated quantities ([`n_estimates`] of the spec's joint slots).
    pub fn n_estimates(&self) -> usize {
        n_estimates(self.slots)
    }

    /// Estimates from actions in [-1, 1] ([`Prior::n_estimates`] of them; the rest of the array is 0):
    /// `lo + (a + 1)/2 · (hi − lo)`.
    pub fn decode(&self, action: &[f32]) -> [f64; N_ESTIMATES] {
        let mut estimate = [0.0; N_ESTIMATES];
        for (k, (e, &a)) in estimate.iter_mut().zip(action).take(self.n_estimates()).enumerate() {
            let a = f64::from(a).clamp(-1.0, 1.0);
            *e = self.lo[k] + 0.5 * (a + 1.0) * (self.hi[k] - self.lo[k]);
        }
        estimate
    }

    /// Mean over the existing quantities of `|estimate − truth| / (hi − lo)`.
    pub fn normalised_error(
        &self,
        estimate: &[f64; N_ESTIMATES],
        truth: &[f64; N_ESTIMATES],
        valid: &[bool; N_ESTIMATES],
    ) -> f64 {
        let (sum, count) = (0..N_ESTIMATES)
            .filter(|&k| valid[k])
            .fold((0.0, 0usize), |(s, c), k| (s + (estimate[k] - truth[k]).abs() / (self.hi[k] - self.lo[k]), c + 1));
        sum / count.max(1) as f64
    }
}

/// 0: payload, 1: link mass, 2: link length (of `slots` joint slots).
fn kind(k: usize, slots: usize) -> usize {
    match k {
        0 => 0,
        k if k <= slots => 1,
        _ => 2,
    }
}

/// The identification task's error: the normalised error of the estimate that the `estimates`
/// part of an action (in [-1, 1], decoded over the `prior`) gives of the true values `truth`
/// (which exist where its mask says). The reward term is its negative.
pub(crate) fn estimate_error(
    prior: &Prior,
    truth: &([f64; N_ESTIMATES], [bool; N_ESTIMATES]),
    estimates: &[f32],
) -> f64 {
    prior.normalised_error(&prior.decode(estimates), &truth.0, &truth.1)
}
