//! The stochastic model behind a spec, and its analytic Allan deviation.
//!
//! The bias-instability floor F is realised as a sum of independent first-order Gauss–Markov (GM)
//! processes, two per decade, all with the same σ (the reference's §5.1 recipe):
//!
//! - time constants `T_k = T₀·10^(k/2)`, `T₀ = max(2·(N/F)², MIN_T0_S)`, continued until at least
//!   [`MIN_GM_COUNT`] processes and `T_last ≥ FLOOR_END_S`;
//! - σ found by bisection so that the minimum over the floor window `[T₀/10, 2·T_last]` of the
//!   analytic Allan deviation of the whole channel (white + GMs + rate random walk) is exactly F.
//!
//! [`recipe_rate_random_walk`] gives the small rate random walk K ≈ 0.5·F/√(1.89·T_last/3) that
//! holds the floor up past the last GM's peak; the presets use it.

use crate::error::ImuError;
use crate::spec::{ChannelSpec, ImuSpec};

/// The first GM time constant is never below this (s).
pub const MIN_T0_S: f64 = 0.01;
/// The GM ladder continues until its last time constant reaches this (s).
pub const FLOOR_END_S: f64 = 900.0;
/// The GM ladder has at least this many processes.
pub const MIN_GM_COUNT: usize = 3;
/// Grid density of the floor search [points per decade of τ].
const GRID_PER_DECADE: f64 = 40.0;

/// Realised noise parameters of one channel (same for its three axes).
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelModel {
    /// White-noise density N [u/√Hz].
    pub noise_density: f64,
    /// Rate random walk K [u/√s].
    pub rate_random_walk: f64,
    /// Target floor F (u) (the spec's `bias_instability`).
    pub bias_instability: f64,
    /// Stationary 1σ of every GM process (u) (0 when F = 0).
    pub gm_sigma: f64,
    /// GM correlation times (s), increasing (empty when F = 0).
    pub gm_time_constants: Vec<f64>,
}

/// Realised models of both channels of a spec; build once, share between sensors.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseModel {
    /// The validated spec this model realises.
    pub spec: ImuSpec,
    /// Gyro channel.
    pub gyro: ChannelModel,
    /// Accelerometer channel.
    pub accel: ChannelModel,
}

impl NoiseModel {
    /// Validates `spec` and realises both channels' bias-instability floors.
    pub fn new(spec: &ImuSpec) -> Result<Self, ImuError> {
        spec.check_fields()?;
        let gyro = ChannelModel::new(&spec.gyro).map_err(|e| e.within("gyro"))?;
        let accel = ChannelModel::new(&spec.accel).map_err(|e| e.within("accel"))?;
        Ok(NoiseModel { spec: spec.clone(), gyro, accel })
    }
}

/// GM time constants (s) of the floor recipe for noise density `n` and floor `f`; empty if f = 0.
pub fn bias_time_constants(n: f64, f: f64) -> Vec<f64> {
    if f <= 0.0 || !f.is_finite() || !n.is_finite() {
        return Vec::new();
    }
    let t0 = (2.0 * (n / f).powi(2)).max(MIN_T0_S);
    let mut taus = Vec::new();
    while taus.len() < MIN_GM_COUNT || taus.last().is_some_and(|&t| t < FLOOR_END_S) {
        taus.push(t0 * 10f64.powf(taus.len() as f64 / 2.0));
    }
    taus
}

/// The recipe's rate random walk K [u/√s] for noise density `n` and floor `f`:
/// 0.5·F/√(1.89·T_last/3), i.e. half the floor at the last GM's Allan peak. 0 if f = 0.
pub fn recipe_rate_random_walk(n: f64, f: f64) -> f64 {
    match bias_time_constants(n, f).last() {
        Some(&t_last) => 0.5 * f / (1.89 * t_last / 3.0).sqrt(),
        None => 0.0,
    }
}

/// Allan variance at averaging time `tau` (s) of a stationary first-order Gauss–Markov process of
/// unit variance and correlation time `t_c` (s): (2T/τ)·[1 − (T/2τ)(3 − 4e^(−τ/T) + e^(−2τ/T))].
pub fn gauss_markov_allan_variance(t_c: f64, tau: f64) -> f64 {
    let x = tau / t_c;
    let bracket = if x < 1e-3 {
        // Series of the bracket, free of cancellation: x²/3 − x³/4 + 7x⁴/60.
        x * x * (1.0 / 3.0 - x / 4.0 + 7.0 * x * x / 60.0)
    } else {
        let (a, b) = ((-x).exp_m1(), (-2.0 * x).exp_m1());
        1.0 - (b - 4.0 * a) / (2.0 * x)
    };
    2.0 / x * bracket
}

impl ChannelModel {
    /// Validates `spec` and realises its floor. Fails, naming `bias_instability`, when white noise
    /// and rate random walk alone already exceed F across the floor window.
    pub fn new(spec: &ChannelSpec) -> Result<Self, ImuError> {
        spec.validate()?;
        let mut model = ChannelModel {
            noise_density: spec.noise_density,
            rate_random_walk: spec.rate_random_walk,
            bias_instability: spec.bias_instability,
            gm_sigma: 0.0,
            gm_time_constants: bias_time_constants(spec.noise_density, spec.bias_instability),
        };
        if model.gm_time_constants.is_empty() {
            return Ok(model);
        }
        let f = spec.bias_instability;
        let base = model.floor();
        if base >= f {
            let reason = format!("{f:e} is below the Allan minimum {base:e} set by noise_density and rate_random_walk");
            return Err(ImuError::invalid("bias_instability", reason));
        }
        model.gm_sigma = model.solve_sigma(f);
        Ok(model)
    }

    /// Bisection on the common GM σ so that [`ChannelModel::floor`] equals `f`.
    fn solve_sigma(&mut self, f: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, 2.0 * f);
        loop {
            self.gm_sigma = hi;
            if self.floor() >= f {
                break;
            }
            hi *= 2.0;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            self.gm_sigma = mid;
            if self.floor() < f {
                lo = mid
            } else {
                hi = mid
            }
            if hi - lo <= 1e-12 * f {
                break;
            }
        }
        0.5 * (lo + hi)
    }

    /// Analytic Allan deviation of the channel at averaging time `tau` (s) (quantisation, drift and
    /// constant terms excluded).
    pub fn allan_deviation(&self, tau: f64) -> f64 {
        let n2 = self.noise_density * self.noise_density / tau;
        let k2 = self.rate_random_walk * self.rate_random_walk * tau / 3.0;
        let s2 = self.gm_sigma * self.gm_sigma;
        let gm: f64 = self.gm_time_constants.iter().map(|&t| gauss_markov_allan_variance(t, tau)).sum();
        (n2 + k2 + s2 * gm).sqrt()
    }

    /// The floor window `[T₀/10, 2·T_last]` (s); `None` without bias instability.
    pub fn floor_window(&self) -> Option<(f64, f64)> {
        let (first, last) = (self.gm_time_constants.first()?, self.gm_time_constants.last()?);
        Some((first / 10.0, 2.0 * last))
    }

    /// Minimum of [`ChannelModel::allan_deviation`] over the floor window (the realised in-run
    /// bias stability); NaN without bias instability.
    pub fn floor(&self) -> f64 {
        match self.floor_window() {
            Some((lo, hi)) => minimise_log(|t| self.allan_deviation(t), lo, hi).1,
            None => f64::NAN,
        }
    }
}

/// Minimum of `g` on [lo, hi] (log-spaced grid, then golden-section refinement): (τ, g(τ)).
pub(crate) fn minimise_log(g: impl Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, f64) {
    let (l0, l1) = (lo.ln(), hi.ln());
    let steps = ((l1 - l0) / std::f64::consts::LN_10 * GRID_PER_DECADE).ceil().max(2.0) as usize;
    let h = (l1 - l0) / steps as f64;
    let at = |l: f64| g(l.exp());
    let best = (0..=steps)
        .map(|i| l0 + h * i as f64)
        .map(|l| (l, at(l)))
        .fold((l0, f64::INFINITY), |b, p| if p.1 < b.1 { p } else { b });
    let (mut a, mut b) = ((best.0 - h).max(l0), (best.0 + h).min(l1));
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if at(c) < at(d) { b = d } else { a = c }
    }
    let l = 0.5 * (a + b);
    let v = at(l);
    if v < best.1 { (l.exp(), v) } else { (best.0.exp(), best.1) }
}

impl ImuSpec {
    /// Checks every field and that each channel's bias-instability floor can be realised;
    /// errors name the field path (e.g. `gyro.noise_density: must be finite and >= 0, got -1`).
    /// (Here rather than in `spec.rs`: realising the floor is the noise model's work.)
    pub fn validate(&self) -> Result<(), ImuError> {
        NoiseModel::new(self).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_markov_allan_peak_is_0618_sigma_at_189_tc() {
        let (tau, v) = minimise_log(|t| -gauss_markov_allan_variance(1.0, t), 0.1, 100.0);
        assert!((tau - 1.89).abs() < 0.01, "peak at {tau}");
        assert!(((-v).sqrt() - 0.6174).abs() < 2e-3, "peak value {}", (-v).sqrt());
    }

    #[test]
    fn gauss_markov_allan_limits() {
        // Short τ: like a rate random walk with K² = 2σ²/T; long τ: like white noise 2σ²T/τ.
        let t = 7.0;
        for &tau in &[1e-6, 1e-4, 1e-3, 2e-3] {
            let v = gauss_markov_allan_variance(t, tau);
            let rrw = 2.0 / t * tau / 3.0;
            assert!((v / rrw - 1.0).abs() < 2.0 * tau / t, "tau {tau}: {v} vs {rrw}");
        }
        let v = gauss_markov_allan_variance(t, 1e6);
        assert!((v / (2.0 * t / 1e6) - 1.0).abs() < 1e-4);
        // Series and closed form agree where they meet.
        let x = 1e-3 * t;
        let closed = {
            let z = x / t;
            2.0 / z * (1.0 - ((-2.0 * z).exp_m1() - 4.0 * (-z).exp_m1()) / (2.0 * z))
        };
        assert!((gauss_markov_allan_variance(t, x * 0.999_999) / closed - 1.0).abs() < 1e-6);
    }

    #[test]
    fn ladder_matches_the_reference_table() {
        // ADIS16485 gyro: N = 0.3 °/√hr, F = 6.25 °/hr → 16.6…1660 s, 5 GMs, K ≈ 4.7e-7.
        let (n, f) = (0.3f64.to_radians() / 60.0, 6.25f64.to_radians() / 3600.0);
        let t = bias_time_constants(n, f);
        assert_eq!(t.len(), 5);
        assert!((t[0] / 16.6 - 1.0).abs() < 0.01 && (t[4] / 1660.0 - 1.0).abs() < 0.01, "{t:?}");
        assert!((recipe_rate_random_walk(n, f) / 4.7e-7 - 1.0).abs() < 0.02);
        // ADIS16485 accel: 0.023 m/s/√hr, 32 µg → 2.98…944 s, 6 GMs, K ≈ 6.4e-6.
        let (n, f) = (0.023 / 60.0, 32e-6 * 9.80665);
        let t = bias_time_constants(n, f);
        assert_eq!(t.len(), 6);
        assert!((t[0] / 2.98 - 1.0).abs() < 0.01 && (t[5] / 944.0 - 1.0).abs() < 0.01, "{t:?}");
        assert!((recipe_rate_random_walk(n, f) / 6.4e-6 - 1.0).abs() < 0.02);
        assert!(bias_time_constants(1.0, 0.0).is_empty());
        assert_eq!(bias_time_constants(0.0, 1.0)[0], MIN_T0_S);
    }

    #[test]
    fn unreachable_floor_is_refused() {
        let spec =
            ChannelSpec { noise_density: 1e-3, bias_instability: 1e-5, rate_random_walk: 1e-3, ..ChannelSpec::IDEAL };
        let err = ChannelModel::new(&spec).unwrap_err();
        assert_eq!(err.field(), "bias_instability", "{err}");
    }
}
