//! One channel (3 axes) of a sensor's error model, applied to one output sample at a time.

use crate::components::Components;
use crate::model::ChannelModel;
use crate::slow::{Bank, BankPlan, Knots};
use crate::spec::ChannelSpec;
use crate::stream::{Channel, Term, axis_rngs, normal, normal3};
use glam::{DMat3, DVec3, Mat3, Vec3};
use rand_pcg::Pcg64;

/// The per-run constants of one channel, drawn once from their streams.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelConstants {
    /// Turn-on bias per axis (u).
    pub turn_on_bias: DVec3,
    /// Relative scale-factor error per axis (the diagonal of S).
    pub scale_factor: DVec3,
    /// Cross-axis coupling M (zero diagonal).
    pub cross_axis: DMat3,
}

/// What every sensor of one model and output step shares for one channel: the knot-stepped
/// processes' constants and the spec's per-sample coefficients.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ChannelPlan {
    gm: BankPlan,
    rrw: BankPlan,
    /// White noise σ = N/√Δt per sample (u); 0: the channel draws no white noise.
    white_sigma: f64,
    /// In-run drift rate (u/s).
    drift: f64,
    /// Resolution (u) and its inverse; 0: no quantisation.
    lsb: f64,
    inv_lsb: f64,
    /// Range (u).
    range: f64,
    /// Sensitivity to the specific force (gyro: rad/s per m/s²; 0 for the accelerometer).
    g_sensitivity: f64,
}

impl ChannelPlan {
    /// The processes of `model` (realised from `spec`) at output step `dt` (s), with
    /// `g_sensitivity` to the specific force.
    pub(crate) fn new(spec: &ChannelSpec, model: &ChannelModel, dt: f64, g_sensitivity: f64) -> Self {
        let taus: &[f64] = if model.gm_sigma > 0.0 { &model.gm_time_constants } else { &[] };
        let lsb = spec.resolution;
        ChannelPlan {
            gm: BankPlan::gauss_markov(model.gm_sigma, taus, dt),
            rrw: BankPlan::random_walk(spec.rate_random_walk, spec.noise_density, dt),
            white_sigma: spec.noise_density / dt.sqrt(),
            drift: spec.bias_drift_rate,
            lsb,
            inv_lsb: if lsb > 0.0 { 1.0 / lsb } else { 0.0 },
            range: spec.range,
            g_sensitivity,
        }
    }

    /// Number of knot-stepped processes (the [`Knots`] a sensor keeps for this channel: the
    /// bias instability's, then the rate random walk's).
    pub(crate) fn processes(&self) -> usize {
        self.gm.len() + self.rrw.len()
    }
}

/// One sensor's draws for one channel: its drawn constants (with the terms that are off zeroed)
/// as `f32` and its bank's value between knots; its processes' knots and running stream are the
/// sensor's.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ChannelNoise {
    /// S + M, column-major (the scale-factor and cross-axis errors that are on).
    deviation: [f32; 9],
    /// Turn-on bias (u), zero when off.
    bias: [f32; 3],
    gm: Bank,
    rrw: Bank,
}

/// Which channel is being built and how.
pub(crate) struct ChannelSetup<'a> {
    pub(crate) spec: &'a ChannelSpec,
    pub(crate) plan: &'a ChannelPlan,
    pub(crate) channel: Channel,
    pub(crate) seed: u64,
    pub(crate) sensor: u64,
    pub(crate) on: Components,
}

#[inline(always)]
fn draw3(rng: &mut [Pcg64; 3], sigma: f64) -> DVec3 {
    DVec3::new(normal(&mut rng[0]), normal(&mut rng[1]), normal(&mut rng[2])) * sigma
}

impl ChannelConstants {
    /// The constants of the channel `s` builds, from their per-axis streams.
    pub(crate) fn draw(s: &ChannelSetup<'_>) -> Self {
        let rngs = |term| axis_rngs(s.seed, s.sensor, s.channel, term, 0);
        let turn_on_bias = draw3(&mut rngs(Term::TurnOnBias), s.spec.turn_on_bias_sigma);
        let scale_factor = draw3(&mut rngs(Term::ScaleFactor), s.spec.scale_factor_sigma);
        // Row i of M from stream (CrossAxis, axis i): entries j ≠ i in increasing j.
        let mut cross = rngs(Term::CrossAxis);
        let mut rows = [[0.0; 3]; 3];
        for (i, row) in rows.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                if i != j {
                    *v = normal(&mut cross[i]) * s.spec.cross_axis_sigma;
                }
            }
        }
        let cross_axis = DMat3::from_cols_array_2d(&rows).transpose();
        ChannelConstants { turn_on_bias, scale_factor, cross_axis }
    }
}

impl ChannelNoise {
    /// The channel `s` builds at t = 0: its constants drawn, its processes started from `rng`
    /// (the sensor's running stream) into `knots` (one per process of the plan).
    pub(crate) fn new(s: &ChannelSetup<'_>, rng: &mut Pcg64, knots: &mut [Knots]) -> Self {
        let (on, constants) = (s.on, ChannelConstants::draw(s));
        let mut deviation = DMat3::ZERO;
        if on.scale_factor {
            deviation += DMat3::from_diagonal(constants.scale_factor);
        }
        if on.cross_axis {
            deviation += constants.cross_axis;
        }
        let bias = if on.turn_on_bias { constants.turn_on_bias } else { DVec3::ZERO };
        let (gm_knots, rrw_knots) = knots.split_at_mut(s.plan.gm.len());
        ChannelNoise {
            deviation: deviation.as_mat3().to_cols_array(),
            bias: bias.as_vec3().to_array(),
            gm: Bank::start(&s.plan.gm, on.bias_instability, rng, gm_knots),
            rrw: Bank::start(&s.plan.rrw, on.rate_random_walk, rng, rrw_knots),
        }
    }

    /// The reading of output sample `k` (time k·`dt`) of the channel of `plan` (the plan it was
    /// built with, `knots` and `rng` the sensor's) for the averaged ideal input `x`; `force` is
    /// the averaged ideal specific force (for the g-sensitivity term). The additive error terms are summed among themselves first, as
    /// (turn-on + drift + GM) + (rate random walk + white), then added to the (scaled) signal.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn apply(
        &mut self,
        x: DVec3,
        force: DVec3,
        k: u64,
        dt: f64,
        plan: &ChannelPlan,
        on: &Components,
        rng: &mut Pcg64,
        knots: &mut [Knots],
    ) -> DVec3 {
        let mut y = x;
        if on.scale_factor || on.cross_axis {
            y += Mat3::from_cols_array(&self.deviation).as_dmat3() * x;
        }
        if on.g_sensitivity && plan.g_sensitivity != 0.0 {
            y += plan.g_sensitivity * force;
        }
        let mut slow = if on.turn_on_bias { Vec3::from_array(self.bias).as_dvec3() } else { DVec3::ZERO };
        if on.bias_drift && plan.drift != 0.0 {
            slow += DVec3::splat(plan.drift * (k as f64 * dt));
        }
        let (gm_knots, rrw_knots) = knots.split_at_mut(plan.gm.len());
        if !gm_knots.is_empty() {
            slow += self.gm.step(k, &plan.gm, on.bias_instability, rng, gm_knots);
        }
        let mut fast = DVec3::ZERO;
        if !rrw_knots.is_empty() {
            fast = self.rrw.step(k, &plan.rrw, on.rate_random_walk, rng, rrw_knots);
        }
        if plan.white_sigma != 0.0 {
            let white = normal3(rng); // drawn when off too: the stream's order never changes
            if on.white_noise {
                fast += white * plan.white_sigma;
            }
        }
        y += slow + fast;
        if on.quantisation && plan.lsb > 0.0 {
            let q = y * plan.inv_lsb;
            y = DVec3::new(round_even(q.x), round_even(q.y), round_even(q.z)) * plan.lsb;
        }
        if on.saturation && plan.range.is_finite() {
            y = y.clamp(DVec3::splat(-plan.range), DVec3::splat(plan.range));
        }
        y
    }
}

/// Round half to even without a libm call: adding and removing 1.5·2⁵² rounds any |q| < 2⁵¹ to
/// an integer in IEEE arithmetic; larger values are already integers or halves of no interest.
#[inline(always)]
pub(crate) fn round_even(q: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52
    if q.abs() < 2_251_799_813_685_248.0 { (q + MAGIC) - MAGIC } else { q }
}

#[cfg(test)]
mod tests {
    use super::round_even;

    #[test]
    fn round_even_matches_std() {
        for &q in &[0.0, 0.5, 1.5, 2.5, -0.5, -1.5, 1e15 + 0.5, -3.7, 2.2, 4.5e15, f64::INFINITY, 1e300] {
            assert_eq!(round_even(q), q.round_ties_even(), "{q}");
        }
        let mut x = 0.123_456_789f64;
        for _ in 0..10_000 {
            x = (x * 7919.0).fract() * 2e6 - 1e6;
            assert_eq!(round_even(x), x.round_ties_even());
        }
    }
}
