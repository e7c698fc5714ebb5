//! One channel (3 axes) of a sensor's error model, applied to one output sample at a time.

use crate::components::Components;
use crate::model::ChannelModel;
use crate::slow::{BankPlan, KnotBank};
use crate::spec::ChannelSpec;
use crate::stream::{Channel, Term, axis_rngs, normal, normal3, term_rng};
use glam::{DMat3, DVec3};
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
/// banks' constants.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ChannelPlan {
    gm: BankPlan,
    rrw: BankPlan,
}

impl ChannelPlan {
    /// The banks of `model` (realised from `spec`) at output step `dt` (s).
    pub(crate) fn new(spec: &ChannelSpec, model: &ChannelModel, dt: f64) -> Self {
        let gm = match model.gm_sigma > 0.0 {
            true => BankPlan::gauss_markov(model.gm_sigma, &model.gm_time_constants, dt),
            false => BankPlan::gauss_markov(0.0, &[], dt),
        };
        ChannelPlan { gm, rrw: BankPlan::random_walk(spec.rate_random_walk, spec.noise_density, dt) }
    }
}

/// A channel's coefficients with disabled terms already zeroed, plus its random state (the
/// per-run constants are not kept: [`ChannelConstants::draw`] makes them again).
#[derive(Clone, Debug)]
pub(crate) struct ChannelNoise {
    use_matrix: bool,
    use_bias: bool,
    additive: bool,
    matrix: DMat3,
    g_sensitivity: f64,
    bias: DVec3,
    drift: f64,
    white_sigma: f64,
    white: Pcg64,
    rrw: KnotBank,
    gm: KnotBank,
    lsb: f64,
    inv_lsb: f64,
    range: f64,
}

/// Which channel is being built and how.
pub(crate) struct ChannelSetup<'a> {
    pub(crate) spec: &'a ChannelSpec,
    pub(crate) plan: &'a ChannelPlan,
    pub(crate) channel: Channel,
    pub(crate) g_sensitivity: f64,
    pub(crate) dt: f64,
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
    pub(crate) fn new(s: &ChannelSetup<'_>) -> Self {
        let (spec, on) = (s.spec, s.on);
        let constants = ChannelConstants::draw(s);
        let mut matrix = DMat3::IDENTITY;
        if on.scale_factor {
            matrix += DMat3::from_diagonal(constants.scale_factor);
        }
        if on.cross_axis {
            matrix += constants.cross_axis;
        }
        let (dt, seed, sensor, channel) = (s.dt, s.seed, s.sensor, s.channel);
        let gm = KnotBank::start(&s.plan.gm, on.bias_instability, seed, sensor, channel);
        let rrw = KnotBank::start(&s.plan.rrw, on.rate_random_walk, seed, sensor, channel);
        let lsb = if on.quantisation { spec.resolution } else { 0.0 };
        let use_bias = on.turn_on_bias && constants.turn_on_bias != DVec3::ZERO;
        let drift = if on.bias_drift { spec.bias_drift_rate } else { 0.0 };
        let white_sigma = if on.white_noise { spec.noise_density / dt.sqrt() } else { 0.0 };
        ChannelNoise {
            additive: use_bias || drift != 0.0 || !gm.is_empty() || !rrw.is_empty() || white_sigma != 0.0,
            use_matrix: matrix != DMat3::IDENTITY,
            use_bias,
            matrix,
            g_sensitivity: if on.g_sensitivity { s.g_sensitivity } else { 0.0 },
            bias: constants.turn_on_bias,
            drift,
            white_sigma,
            white: term_rng(seed, sensor, channel, Term::White),
            rrw,
            gm,
            lsb,
            inv_lsb: if lsb > 0.0 { 1.0 / lsb } else { 0.0 },
            range: if on.saturation { spec.range } else { f64::INFINITY },
        }
    }

    /// The reading of output sample `k` (time k·`dt`) of the channel of `plan` (the plan it was
    /// built with) for the averaged ideal input `x`; `force` is
    /// the averaged ideal specific force (for the g-sensitivity term). The additive error terms are
    /// summed among themselves first, as (turn-on + drift + GM) + (rate random walk + white), then
    /// added to the (scaled) signal: short dependency chains keep the sample cheap.
    #[inline(always)]
    pub(crate) fn apply(&mut self, x: DVec3, force: DVec3, k: u64, dt: f64, plan: &ChannelPlan) -> DVec3 {
        let mut y = if self.use_matrix { self.matrix * x } else { x };
        if self.g_sensitivity != 0.0 {
            y += self.g_sensitivity * force;
        }
        if self.additive {
            let mut slow = if self.use_bias { self.bias } else { DVec3::ZERO };
            if self.drift != 0.0 {
                slow += DVec3::splat(self.drift * (k as f64 * dt));
            }
            if !self.gm.is_empty() {
                slow += self.gm.step(k, &plan.gm);
            }
            let mut fast = if self.rrw.is_empty() { DVec3::ZERO } else { self.rrw.step(k, &plan.rrw) };
            if self.white_sigma != 0.0 {
                fast += normal3(&mut self.white) * self.white_sigma;
            }
            y += slow + fast;
        }
        if self.lsb > 0.0 {
            let q = y * self.inv_lsb;
            y = DVec3::new(round_even(q.x), round_even(q.y), round_even(q.z)) * self.lsb;
        }
        if self.range.is_finite() {
            y = y.clamp(DVec3::splat(-self.range), DVec3::splat(self.range));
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
