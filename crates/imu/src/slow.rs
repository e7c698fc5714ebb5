//! The slowly varying bias terms of a channel (3 axes), advanced on coarse knots.
//!
//! **Bias instability** is a bank of first-order Gauss–Markov (GM) processes. Process `k` (σ, T_k)
//! takes the exact discrete step `b ← φ·b + σ·√(1 − φ²)·w`, `φ = e^(−h/T_k)`, on its own knot
//! step `h = n_k·Δt_out`, `n_k = max(1, ⌊T_k / (GM_STEPS_PER_TIME_CONSTANT·Δt_out)⌋)`. At 1/h the
//! process's spectrum is at least 45 dB below its low-frequency level.
//!
//! **Rate random walk** (K) is a Wiener process with the exact step `b ← b + K·√h·w` on knots
//! `h = n·Δt_out`, `n = max(1, ⌊RRW_KNOT_FACTOR·N/(K·Δt_out)⌋)`: at τ ≤ h its Allan deviation
//! K·√(τ/3) is at most 1 % of the white noise's N/√τ (40 dB below in variance). Without white
//! noise (N = 0) it steps every sample.
//!
//! Between knots every process is interpolated linearly (the conditional mean of the exact process
//! given its knots); the values at the knots are exact. A slow process thus costs one normal draw
//! per `n` output samples instead of one per sample, and between knots the bank only adds a
//! precomputed slope: a compare and an add per sample.
//!
//! **Compact state.** What every sensor of one model and output rate shares — each process's φ,
//! drive and knot period — is a [`BankPlan`], built once and passed in; a sensor keeps per bank a
//! [`Bank`] (its value and slope between events as `f32`, and the index of its next event, 32
//! bytes) and per process a [`Knots`]: its last and next knot values as `f32` (the processes' own
//! relative rounding, ~6·10⁻⁸, is far below any sensor's resolution) and the index of its next
//! knot modulo 2³², 28 bytes. The draws come from the channel's running stream (see
//! `crate::stream`): at each knot the processes that step draw their x, y, z normals in process
//! order. A bank whose term is off still draws (and keeps zero), so turning a term off leaves
//! every other term's draws as they were. The bias instability and the rate random walk are two
//! banks: a bank's event visits all its processes, and a fast random walk (a knot every 3 samples
//! for the BMI088's accelerometer at 1 kHz) must not visit the GM ladder with it.

use crate::stream::normal3;
use glam::DVec3;
use rand_pcg::Pcg64;

/// Knot steps per correlation time (lower bound) of a slowly updated GM process.
pub const GM_STEPS_PER_TIME_CONSTANT: f64 = 30.0;
/// Rate-random-walk knot step, in units of N/K (s): √(3·10⁻⁴), so that K·√(h/3) = 0.01·N/√h.
pub const RRW_KNOT_FACTOR: f64 = 0.017_320_508_075_688_773;

/// The shared constants of one process on three axes: `b ← phi·b + drive·w` every `period`
/// output samples.
#[derive(Clone, Debug, PartialEq)]
struct ProcessPlan {
    phi: f64,
    drive: f64,
    period: u32,
    inv_period: f64,
}

/// The longest knot period [samples]: the knots' indices are kept modulo 2³² (a period that
/// long is 248 days at 100 Hz, far past the slowest process's correlation time).
const MAX_PERIOD: u64 = 1 << 31;

/// The knot period [samples] of `samples` output steps (rounded down, within 1 and
/// [`MAX_PERIOD`]).
fn knot_period(samples: f64) -> u32 {
    (samples.floor() as u64).clamp(1, MAX_PERIOD) as u32
}

impl ProcessPlan {
    fn new(phi: f64, drive: f64, period: u32) -> Self {
        ProcessPlan { phi, drive, period, inv_period: 1.0 / f64::from(period) }
    }
}

/// The constants of one bank of knot-stepped processes at one output step, shared by every
/// sensor of the same model and rate.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct BankPlan {
    procs: Vec<ProcessPlan>,
    /// Stationary 1σ each process starts from (0: every process starts at 0).
    start_sigma: f64,
}

impl BankPlan {
    /// GM processes with stationary std `sigma` and correlation times `taus` (s) at output step
    /// `dt` (s); each starts in its stationary state.
    pub(crate) fn gauss_markov(sigma: f64, taus: &[f64], dt: f64) -> Self {
        let procs = taus
            .iter()
            .map(|&t| {
                let period = knot_period(t / (GM_STEPS_PER_TIME_CONSTANT * dt));
                let h = f64::from(period) * dt;
                ProcessPlan::new((-h / t).exp(), sigma * (-(-2.0 * h / t).exp_m1()).sqrt(), period)
            })
            .collect();
        BankPlan { procs, start_sigma: sigma }
    }

    /// A rate random walk of coefficient `k` [u/√s] starting at 0, with knots set by the white
    /// noise density `n` (see the module docs); empty if k = 0.
    pub(crate) fn random_walk(k: f64, n: f64, dt: f64) -> Self {
        let mut procs = Vec::new();
        if k > 0.0 {
            let period = knot_period(RRW_KNOT_FACTOR * n / (k * dt));
            procs.push(ProcessPlan::new(1.0, k * (f64::from(period) * dt).sqrt(), period));
        }
        BankPlan { procs, start_sigma: 0.0 }
    }

    /// Number of processes.
    pub(crate) fn len(&self) -> usize {
        self.procs.len()
    }

    /// Knot periods of the processes [samples] (for tests).
    #[cfg(test)]
    fn periods(&self) -> Vec<u64> {
        self.procs.iter().map(|p| u64::from(p.period)).collect()
    }
}

/// One process's draws on three axes: its values at the last and the next knot, and the index of
/// the next knot modulo 2³² (it is less than a period ahead of the bank's sample, so that is
/// exact), 28 bytes.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Knots {
    prev: [f32; 3],
    next: [f32; 3],
    next_knot: u32,
}

fn to_f32(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

fn to_f64(v: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
}

/// One channel's sum of the processes of a [`BankPlan`] between events, sampled at consecutive
/// output indices 0, 1, 2, …; the processes' [`Knots`] are kept by the caller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bank {
    value: [f32; 3],
    slope: [f32; 3],
    next_event: u64,
}

impl Bank {
    /// Draws the start of every process of `plan` from `rng` into `knots` (one per process; zero
    /// for a term that is off, which still draws).
    pub(crate) fn start(plan: &BankPlan, on: bool, rng: &mut Pcg64, knots: &mut [Knots]) -> Self {
        for k in knots.iter_mut() {
            let draw = if plan.start_sigma > 0.0 { normal3(rng) * plan.start_sigma } else { DVec3::ZERO };
            let start = to_f32(if on { draw } else { DVec3::ZERO });
            *k = Knots { prev: start, next: start, next_knot: 0 };
        }
        Bank { value: [0.0; 3], slope: [0.0; 3], next_event: if plan.procs.is_empty() { u64::MAX } else { 0 } }
    }

    /// Value at output index `k` of the bank of `plan` (the plan it started from, with its
    /// `knots`); must be called with k = 0, 1, 2, … in order.
    #[inline(always)]
    pub(crate) fn step(&mut self, k: u64, plan: &BankPlan, on: bool, rng: &mut Pcg64, knots: &mut [Knots]) -> DVec3 {
        if k == self.next_event {
            self.event(k, plan, on, rng, knots);
        } else {
            for (v, s) in self.value.iter_mut().zip(self.slope) {
                *v += s;
            }
        }
        to_f64(self.value)
    }

    /// Advances every process whose knot is `k` (in process order, each drawing x, y, z), then
    /// recomputes value and slope exactly.
    #[cold]
    #[inline(never)]
    fn event(&mut self, k: u64, plan: &BankPlan, on: bool, rng: &mut Pcg64, knots: &mut [Knots]) {
        let (mut value, mut slope, mut until_next) = (DVec3::ZERO, DVec3::ZERO, u32::MAX);
        let here = k as u32; // k modulo 2³², as the knots' indices
        for (p, c) in knots.iter_mut().zip(&plan.procs) {
            if p.next_knot == here {
                let draw = c.phi * to_f64(p.next) + c.drive * normal3(rng);
                p.prev = p.next;
                p.next = to_f32(if on { draw } else { DVec3::ZERO });
                p.next_knot = here.wrapping_add(c.period);
            }
            let ahead = p.next_knot.wrapping_sub(here); // in [1, period]
            let prev = to_f64(p.prev);
            let s = (to_f64(p.next) - prev) * c.inv_period;
            value += prev + s * f64::from(c.period - ahead);
            slope += s;
            until_next = until_next.min(ahead);
        }
        self.value = to_f32(value);
        self.slope = to_f32(slope);
        self.next_event = k + u64::from(until_next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allan::allan_deviation;
    use crate::model::gauss_markov_allan_variance;
    use crate::stream::{Channel, normal3, running_rng};

    const ON: bool = true;

    fn run(sigma: f64, t_c: f64, dt: f64, n: usize, seed: u64) -> [Vec<f64>; 3] {
        let plan = BankPlan::gauss_markov(sigma, &[t_c], dt);
        let mut rng = running_rng(seed, 0, Channel::Gyro);
        let mut knots = vec![Knots::default(); plan.len()];
        let mut bank = Bank::start(&plan, ON, &mut rng, &mut knots);
        let mut out = [Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n)];
        for k in 0..n as u64 {
            let v = bank.step(k, &plan, ON, &mut rng, &mut knots);
            for a in 0..3 {
                out[a].push(v[a]);
            }
        }
        out
    }

    fn variance(x: &[f64]) -> f64 {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64
    }

    fn autocorrelation(x: &[f64], lag: usize) -> f64 {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let c: f64 = x.iter().zip(&x[lag..]).map(|(a, b)| (a - m) * (b - m)).sum::<f64>() / (x.len() - lag) as f64;
        c / variance(x)
    }

    /// The compact bank is the f64 recursion of its processes, drawn from one stream in process
    /// order at each knot and interpolated between, to the f32 rounding of its state.
    #[test]
    fn bank_is_the_recursion_of_its_stream() {
        let (sigma, taus, dt) = (1e-3, [0.05, 0.7, 9.0], 0.01);
        let plan = BankPlan::gauss_markov(sigma, &taus, dt);
        assert_eq!(plan.periods(), vec![1, 2, 30]);
        let mut stream = running_rng(5, 2, Channel::Accel);
        let mut knots = vec![Knots::default(); plan.len()];
        let mut bank = Bank::start(&plan, ON, &mut stream, &mut knots);
        let mut rng = running_rng(5, 2, Channel::Accel);
        let mut exact: Vec<(DVec3, DVec3)> = taus.iter().map(|_| normal3(&mut rng) * sigma).map(|s| (s, s)).collect();
        for k in 0..2000u64 {
            let mut expected = DVec3::ZERO;
            for ((prev, next), c) in exact.iter_mut().zip(&plan.procs) {
                if k % u64::from(c.period) == 0 {
                    *prev = *next;
                    *next = c.phi * *next + c.drive * normal3(&mut rng);
                }
                expected += *prev + (*next - *prev) * ((k % u64::from(c.period)) as f64 * c.inv_period);
            }
            let got = bank.step(k, &plan, ON, &mut stream, &mut knots);
            assert!((got - expected).abs().max_element() < 1e-6 * sigma, "k {k}: {got} vs {expected}");
        }
        assert_eq!(std::mem::size_of::<Knots>(), 28);
    }

    /// The knots' indices are kept modulo 2³²: a bank whose samples run across k = 2³² gives the
    /// same values as one started at 0.
    #[test]
    fn knot_indices_wrap_at_two_to_the_32() {
        let plan = BankPlan::gauss_markov(1e-3, &[0.05, 0.7, 9.0], 0.01);
        let offset = (1u64 << 32) - 37;
        let (mut a, mut b) = (running_rng(1, 0, Channel::Gyro), running_rng(1, 0, Channel::Gyro));
        let (mut ka, mut kb) = (vec![Knots::default(); plan.len()], vec![Knots::default(); plan.len()]);
        let mut from_zero = Bank::start(&plan, ON, &mut a, &mut ka);
        let mut across = Bank::start(&plan, ON, &mut b, &mut kb);
        across.next_event = offset;
        for k in kb.iter_mut() {
            k.next_knot = offset as u32;
        }
        for k in 0..200u64 {
            let (x, y) =
                (from_zero.step(k, &plan, ON, &mut a, &mut ka), across.step(offset + k, &plan, ON, &mut b, &mut kb));
            assert_eq!(x, y, "sample {k}");
        }
    }

    /// The reference's test 3: T_c = 10 s over 2000·T_c, at 1 Hz (a knot every sample), 10 Hz
    /// (every 3) and 200 Hz (every 66, interpolated between).
    #[test]
    fn single_gauss_markov_statistics() {
        let (sigma, t_c) = (2.0, 10.0);
        for &(dt, knots) in &[(1.0, 1u64), (0.1, 3), (0.005, 66)] {
            let n = (2000.0 * t_c / dt) as usize;
            assert_eq!(BankPlan::gauss_markov(sigma, &[t_c], dt).periods(), vec![knots]);
            let axes = run(sigma, t_c, dt, n, 11);
            let var = axes.iter().map(|a| variance(a)).sum::<f64>() / 3.0;
            assert!((var / (sigma * sigma) - 1.0).abs() < 0.10, "dt {dt}: variance {var}");
            let lag = (t_c / dt) as usize;
            let rho = axes.iter().map(|a| autocorrelation(a, lag)).sum::<f64>() / 3.0;
            assert!((rho - (-1f64).exp()).abs() < 0.05, "dt {dt}: autocorrelation {rho}");
            // Allan peak near 1.89 T_c with value ≈ 0.618 σ, and agreement with the analytic curve.
            let ms: Vec<usize> = (0..17).map(|i| (1.89 * t_c / dt * 1.15f64.powi(i - 8)) as usize).collect();
            let adev: Vec<f64> = ms
                .iter()
                .map(|&m| (axes.iter().map(|a| allan_deviation(a, dt, m).powi(2)).sum::<f64>() / 3.0).sqrt())
                .collect();
            let (i, peak) = adev.iter().enumerate().fold((0, 0.0), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
            let tau_peak = ms[i] as f64 * dt;
            assert!((tau_peak / (1.89 * t_c) - 1.0).abs() < 0.30, "dt {dt}: peak at {tau_peak}");
            assert!((peak / (0.618 * sigma) - 1.0).abs() < 0.15, "dt {dt}: peak {peak}");
            let model = sigma * gauss_markov_allan_variance(t_c, 2.0 * t_c).sqrt();
            let got = adev[ms.iter().position(|&m| m as f64 * dt >= 2.0 * t_c).unwrap()];
            assert!((got / model - 1.0).abs() < 0.15, "dt {dt}: {got} vs {model}");
        }
    }
}
