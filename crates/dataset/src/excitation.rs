//! Built-in excitations: what drives each joint of a dataset episode, with no Python in the loop.
//!
//! A profile is a function of time. A torque-controlled joint applies it as its effort (N·m or N);
//! a motion-controlled joint follows it as its position offset from where it starts (rad or m),
//! with exact velocity and acceleration, so only smooth profiles (`sine`, `fourier`, `random`,
//! `zero`) can drive one.
//!
//! ```json
//! {"kind": "ramp", "peak": 50, "rise": 10}            // peak·min(t/rise, 1)
//! {"kind": "step", "peak": 50, "on": 1, "off": 6, "time_constant": 0.1}
//! {"kind": "sine", "peak": 50, "frequency": 1, "phase": 0}          // frequency in rad/s
//! {"kind": "fourier", "peak": 50, "base_frequency": 0.63, "harmonics": 5}
//! {"kind": "random", "peak": 50, "bandwidth": 2.0, "components": 16} // bandwidth in Hz
//! {"kind": "zero"}
//! ```
//!
//! `peak` is the largest |value| the profile reaches (defaults: the action config's effort scale
//! of the joint for torque control, 0.5 rad or 0.1 m for motion control). The `fourier` and
//! `random` profiles draw their coefficients from the episode's excitation stream, so every
//! episode gets its own; their sum of amplitudes is `peak`, which bounds them.

use aaria_robot::SpecError;
use rand::RngExt;
use rand_pcg::Pcg64;
use serde::Deserialize;

/// Largest |peak| of a profile (N·m or N; rad or m for motion control): beyond any actuator, and
/// far enough below float32's range that no record of a finite robot overflows.
pub(crate) const MAX_PEAK: f64 = 1e6;

/// Most sinusoids one profile holds (`fourier` harmonics, `random` components).
pub(crate) const MAX_SINES: usize = 32;

/// A profile as the spec states it (after its distributions are sampled).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub(crate) enum ProfileSpec {
    /// Nothing (a torque joint is left free; a motion joint holds its start position).
    Zero,
    /// Rising ramp `peak·min(t/rise, 1)`; `rise` defaults to the episode duration.
    Ramp {
        /// Final value.
        peak: Option<f64>,
        /// Time to reach the peak, s.
        rise: Option<f64>,
    },
    /// Rectangular pulse from `on` to `off` (s) through a first-order low-pass filter.
    Step {
        /// Value the filtered step tends to.
        peak: Option<f64>,
        /// Switch-on time, s (the thesis: 1 s).
        #[serde(default = "default_on")]
        on: f64,
        /// Switch-off time, s (the thesis: 6 s).
        #[serde(default = "default_off")]
        off: f64,
        /// Filter time constant, s.
        #[serde(default = "default_time_constant")]
        time_constant: f64,
    },
    /// `peak·sin(frequency·t + phase)`.
    Sine {
        /// Amplitude.
        peak: Option<f64>,
        /// Angular frequency, rad/s (the thesis: 1 rad/s).
        #[serde(default = "default_frequency")]
        frequency: f64,
        /// Phase, rad.
        #[serde(default)]
        phase: f64,
    },
    /// Fourier series of `harmonics` harmonics of `base_frequency` (rad/s) with random
    /// coefficients, as robot-identification excitation trajectories use.
    Fourier {
        /// Bound of the sum (sum of amplitudes).
        peak: Option<f64>,
        /// Fundamental angular frequency, rad/s.
        #[serde(default = "default_base_frequency")]
        base_frequency: f64,
        /// Number of harmonics, 1 to [`MAX_SINES`].
        #[serde(default = "default_harmonics")]
        harmonics: usize,
    },
    /// Band-limited random signal: `components` sinusoids of random frequency in
    /// (0, `bandwidth`] Hz, random phase and amplitude.
    Random {
        /// Bound of the sum (sum of amplitudes).
        peak: Option<f64>,
        /// Highest frequency, Hz.
        #[serde(default = "default_bandwidth")]
        bandwidth: f64,
        /// Number of sinusoids, 1 to [`MAX_SINES`].
        #[serde(default = "default_components")]
        components: usize,
    },
}

fn default_on() -> f64 {
    1.0
}
fn default_off() -> f64 {
    6.0
}
fn default_time_constant() -> f64 {
    0.1
}
fn default_frequency() -> f64 {
    1.0
}
fn default_base_frequency() -> f64 {
    2.0 * std::f64::consts::PI / 10.0
}
fn default_harmonics() -> usize {
    5
}
fn default_bandwidth() -> f64 {
    2.0
}
fn default_components() -> usize {
    16
}

/// One sinusoid `amplitude·sin(omega·t + phase)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Sine {
    /// Amplitude (the profile's unit).
    pub amplitude: f64,
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Phase, rad.
    pub phase: f64,
}

/// A realised profile of one joint in one episode: evaluates in O(1) (or O(sines)), no allocation.
// The sums of sinusoids are held inline (no allocation per episode or evaluation).
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Profile {
    /// Zero.
    Zero,
    /// See [`ProfileSpec::Ramp`].
    Ramp {
        /// Final value.
        peak: f64,
        /// s.
        rise: f64,
    },
    /// See [`ProfileSpec::Step`].
    Step {
        /// Value the step tends to.
        peak: f64,
        /// s.
        on: f64,
        /// s.
        off: f64,
        /// s.
        time_constant: f64,
    },
    /// A sum of sinusoids (`sine`, `fourier`, `random`).
    Sines {
        /// The first `count` are used.
        terms: [Sine; MAX_SINES],
        /// Number of terms.
        count: usize,
    },
}

fn check(path: &str, ok: bool, message: &str) -> Result<(), SpecError> {
    if ok { Ok(()) } else { Err(SpecError::invalid(path, message)) }
}

fn positive(path: &str, field: &str, v: f64) -> Result<(), SpecError> {
    check(&format!("{path}.{field}"), v.is_finite() && v > 0.0, "must be finite and > 0")
}

fn count(path: &str, field: &str, n: usize) -> Result<(), SpecError> {
    check(&format!("{path}.{field}"), (1..=MAX_SINES).contains(&n), &format!("must be 1 to {MAX_SINES}"))
}

impl ProfileSpec {
    /// True for the profiles a motion-controlled joint can follow (smooth, with exact derivatives).
    pub(crate) fn is_smooth(&self) -> bool {
        matches!(self, Self::Zero | Self::Sine { .. } | Self::Fourier { .. } | Self::Random { .. })
    }

    /// Realises the profile: `default_peak` where the spec gives none, `duration` (s) as the
    /// ramp's default rise, random coefficients from `rng` (the episode's excitation stream).
    /// Errors name fields under `path`.
    pub(crate) fn realise(
        &self,
        path: &str,
        default_peak: f64,
        duration: f64,
        rng: &mut Pcg64,
    ) -> Result<Profile, SpecError> {
        let peak_of = |peak: Option<f64>| -> Result<f64, SpecError> {
            let p = peak.unwrap_or(default_peak);
            let message = format!("must be finite, at most {MAX_PEAK:e} in magnitude");
            check(&format!("{path}.peak"), p.is_finite() && p.abs() <= MAX_PEAK, &message).map(|()| p)
        };
        Ok(match *self {
            Self::Zero => Profile::Zero,
            Self::Ramp { peak, rise } => {
                let rise = rise.unwrap_or(duration);
                positive(path, "rise", rise)?;
                Profile::Ramp { peak: peak_of(peak)?, rise }
            }
            Self::Step { peak, on, off, time_constant } => {
                check(&format!("{path}.off"), on.is_finite() && off.is_finite() && on <= off, "must be >= on")?;
                positive(path, "time_constant", time_constant)?;
                Profile::Step { peak: peak_of(peak)?, on, off, time_constant }
            }
            Self::Sine { peak, frequency, phase } => {
                check(&format!("{path}.frequency"), frequency.is_finite(), "must be finite")?;
                check(&format!("{path}.phase"), phase.is_finite(), "must be finite")?;
                let mut terms = [Sine::default(); MAX_SINES];
                terms[0] = Sine { amplitude: peak_of(peak)?, omega: frequency, phase };
                Profile::Sines { terms, count: 1 }
            }
            Self::Fourier { peak, base_frequency, harmonics } => {
                positive(path, "base_frequency", base_frequency)?;
                count(path, "harmonics", harmonics)?;
                random_sines(peak_of(peak)?, harmonics, rng, |l, _| base_frequency * (l + 1) as f64)
            }
            Self::Random { peak, bandwidth, components } => {
                positive(path, "bandwidth", bandwidth)?;
                count(path, "components", components)?;
                let top = 2.0 * std::f64::consts::PI * bandwidth;
                random_sines(peak_of(peak)?, components, rng, |_, rng| top * (1.0 - rng.random::<f64>()))
            }
        })
    }
}

/// `n` sinusoids with frequencies from `omega`, uniform random phases and amplitudes scaled so
/// they sum to `peak`.
fn random_sines(peak: f64, n: usize, rng: &mut Pcg64, omega: impl Fn(usize, &mut Pcg64) -> f64) -> Profile {
    let mut terms = [Sine::default(); MAX_SINES];
    let mut total = 0.0;
    for (l, term) in terms.iter_mut().enumerate().take(n) {
        let w = omega(l, rng);
        let amplitude = 0.1 + rng.random::<f64>();
        let phase = 2.0 * std::f64::consts::PI * rng.random::<f64>();
        *term = Sine { amplitude, omega: w, phase };
        total += amplitude;
    }
    for term in terms.iter_mut().take(n) {
        term.amplitude *= peak / total;
    }
    Profile::Sines { terms, count: n }
}

impl Profile {
    /// Value at time `t` (s).
    pub(crate) fn value(&self, t: f64) -> f64 {
        match *self {
            Self::Zero => 0.0,
            Self::Ramp { peak, rise } => peak * (t / rise).clamp(0.0, 1.0),
            Self::Step { peak, on, off, time_constant } => {
                let rise = |s: f64| 1.0 - (-s / time_constant).exp();
                if t < on {
                    0.0
                } else if t < off {
                    peak * rise(t - on)
                } else {
                    peak * rise(off - on) * (-(t - off) / time_constant).exp()
                }
            }
            Self::Sines { terms, count } => {
                terms[..count].iter().map(|s| s.amplitude * (s.omega * t + s.phase).sin()).sum()
            }
        }
    }

    /// The turns `(sin, cos)` of `omega·step` of each of its sinusoids (none for other profiles):
    /// what [`Profile::values_on_grid`] rotates by.
    pub(crate) fn turns(&self, step: f64) -> Vec<(f64, f64)> {
        match self {
            Self::Sines { terms, count } => terms[..*count].iter().map(|s| (s.omega * step).sin_cos()).collect(),
            _ => Vec::new(),
        }
    }

    /// Values at the times `t0 + m·step` (s), `m = 0 .. out.len()`, into `out[m]`, `turns` those
    /// of [`Profile::turns`] for `step`: each sinusoid's phasor turned from one `sin_cos` at `t0`
    /// (a rotation per time instead of a `sin`; within a few `m`·1e-16 of [`Profile::value`]
    /// relative to the peak), other profiles by [`Profile::value`].
    pub(crate) fn values_on_grid(&self, t0: f64, step: f64, turns: &[(f64, f64)], out: &mut [f64]) {
        let Self::Sines { terms, count } = self else {
            for (m, v) in out.iter_mut().enumerate() {
                *v = self.value(t0 + m as f64 * step);
            }
            return;
        };
        out.fill(0.0);
        for (s, &(turn_sin, turn_cos)) in terms[..*count].iter().zip(turns) {
            let (mut sin, mut cos) = (s.omega * t0 + s.phase).sin_cos();
            for v in out.iter_mut() {
                *v += s.amplitude * sin;
                (sin, cos) = (sin * turn_cos + cos * turn_sin, cos * turn_cos - sin * turn_sin);
            }
        }
    }

    /// Value, first and second time derivatives at `t` of a smooth profile (zeros otherwise).
    pub(crate) fn motion(&self, t: f64) -> [f64; 3] {
        match *self {
            Self::Sines { terms, count } => terms[..count].iter().fold([0.0; 3], |[x, v, a], s| {
                let (sin, cos) = (s.omega * t + s.phase).sin_cos();
                let (w, amp) = (s.omega, s.amplitude);
                [x + amp * sin, v + amp * w * cos, a - amp * w * w * sin]
            }),
            _ => [0.0; 3],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aaria_robot::Stream;

    #[test]
    fn values_on_a_grid_are_the_values_at_its_times() {
        for json in [r#"{"kind": "random", "components": 32}"#, r#"{"kind": "step", "peak": 3, "on": 0.5}"#] {
            let profile = realise(json).unwrap();
            let (t0, step) = (4.99, 1.25e-3);
            let mut grid = [0.0; 41];
            profile.values_on_grid(t0, step, &profile.turns(step), &mut grid);
            for (m, v) in grid.iter().enumerate() {
                let exact = profile.value(t0 + m as f64 * step);
                assert!((v - exact).abs() < 1e-13 * 50.0, "{json} at {m}: {v} against {exact}");
            }
        }
    }

    fn realise(json: &str) -> Result<Profile, SpecError> {
        let spec: ProfileSpec = serde_json::from_str(json).unwrap();
        spec.realise("excitation", 50.0, 10.0, &mut Stream::Excitation.rng(0))
    }

    #[test]
    fn thesis_profiles_have_their_shapes() {
        let ramp = realise(r#"{"kind": "ramp"}"#).unwrap();
        assert_eq!((ramp.value(0.0), ramp.value(5.0), ramp.value(10.0), ramp.value(20.0)), (0.0, 25.0, 50.0, 50.0));
        let step = realise(r#"{"kind": "step", "time_constant": 0.05}"#).unwrap();
        assert_eq!(step.value(0.99), 0.0);
        assert!((step.value(1.05) - 50.0 * (1.0 - (-1.0_f64).exp())).abs() < 1e-9);
        assert!((step.value(5.9) - 50.0).abs() < 1e-6 && step.value(7.0) < 1e-6);
        let sine = realise(r#"{"kind": "sine", "peak": 2}"#).unwrap();
        assert!((sine.value(std::f64::consts::FRAC_PI_2) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn random_profiles_stay_within_peak_and_derivatives_are_exact() {
        for json in [r#"{"kind": "fourier", "harmonics": 7}"#, r#"{"kind": "random", "bandwidth": 3}"#] {
            let p = realise(json).unwrap();
            let h = 1e-5;
            for i in 0..1000 {
                let t = i as f64 * 0.01;
                assert!(p.value(t).abs() <= 50.0 + 1e-9);
                let [x, v, a] = p.motion(t);
                assert!((x - p.value(t)).abs() < 1e-12);
                assert!((v - (p.value(t + h) - p.value(t - h)) / (2.0 * h)).abs() < 1e-5 * (1.0 + v.abs()));
                assert!((a - (p.motion(t + h)[1] - p.motion(t - h)[1]) / (2.0 * h)).abs() < 1e-4 * (1.0 + a.abs()));
            }
        }
    }

    #[test]
    fn bad_profiles_name_their_field() {
        assert_eq!(realise(r#"{"kind": "step", "on": 5, "off": 1}"#).unwrap_err().path(), "excitation.off");
        assert_eq!(realise(r#"{"kind": "random", "components": 0}"#).unwrap_err().path(), "excitation.components");
        assert_eq!(realise(r#"{"kind": "ramp", "rise": -1}"#).unwrap_err().path(), "excitation.rise");
    }
}
