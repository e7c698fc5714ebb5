//! Named random streams: one `Pcg64` per (sensor, channel, axis, component, index), all derived
//! from one `u64` seed, so that any component can be regenerated, changed or dropped alone.
//!
//! The per-run constants and the mount draw one stream per axis. The running terms of a channel
//! (the bias-instability bank, the rate random walk, white noise) draw from one stream per
//! (sensor, channel) ([`running_rng`]), in a fixed order at each output sample: the GM knot draws
//! (when a knot falls on the sample), the rate random walk's, then white x, y, z. A term that is
//! off still draws, so the others keep their draws; a sensor keeps two running streams (64 bytes)
//! instead of six.
//!
//! Stream id (u128): `sensor << 32 | channel << 24 | axis << 16 | component << 8 | index`. The
//! generator is `Pcg64::new(mix(seed, id), id)`: the id selects the PCG stream and also enters the
//! state, so neighbouring ids do not start from related states. Normals come from
//! `rand_distr::StandardNormal` (ziggurat), pinned to rand_distr 0.6.0 in the workspace.

use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;

/// Which sensor kind (or the mount) a stream feeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Channel {
    Gyro = 0,
    Accel = 1,
    Mount = 2,
}

/// Which error term a stream feeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Term {
    TurnOnBias = 3,
    ScaleFactor = 4,
    CrossAxis = 5,
    Misalignment = 6,
    /// White noise, rate random walk and bias instability of one channel.
    Running = 7,
}

/// Address of one stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct StreamId {
    pub(crate) sensor: u64,
    pub(crate) channel: Channel,
    pub(crate) axis: u8,
    pub(crate) term: Term,
    pub(crate) index: u8,
}

impl StreamId {
    pub(crate) fn new(sensor: u64, channel: Channel, axis: u8, term: Term, index: u8) -> Self {
        StreamId { sensor, channel, axis, term, index }
    }

    fn bits(self) -> u128 {
        let low = (self.channel as u32) << 24 | (self.axis as u32) << 16 | (self.term as u32) << 8 | self.index as u32;
        (self.sensor as u128) << 32 | low as u128
    }

    /// The generator of this stream under `seed`.
    pub(crate) fn rng(self, seed: u64) -> Pcg64 {
        let id = self.bits();
        let hi = splitmix64(seed ^ splitmix64(id as u64));
        let lo = splitmix64(hi ^ splitmix64((id >> 64) as u64 ^ 0x6A09_E667_F3BC_C909));
        Pcg64::new((hi as u128) << 64 | lo as u128, id)
    }
}

/// SplitMix64 finaliser: a bijective 64-bit mixer.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One standard normal draw.
#[inline(always)]
pub(crate) fn normal(rng: &mut Pcg64) -> f64 {
    StandardNormal.sample(rng)
}

/// The axis field of a stream that draws for all three axes in turn.
pub(crate) const ALL_AXES: u8 = 3;

/// The generator of the running terms of one (sensor, channel) under `seed` (see the module
/// docs).
pub(crate) fn running_rng(seed: u64, sensor: u64, channel: Channel) -> Pcg64 {
    StreamId::new(sensor, channel, ALL_AXES, Term::Running, 0).rng(seed)
}

/// Three standard normals from one stream, x then y then z.
#[inline(always)]
pub(crate) fn normal3(rng: &mut Pcg64) -> glam::DVec3 {
    let x = normal(rng);
    let y = normal(rng);
    glam::DVec3::new(x, y, normal(rng))
}

/// Three generators, one per axis, for one (sensor, channel, term).
pub(crate) fn axis_rngs(seed: u64, sensor: u64, channel: Channel, term: Term, index: u8) -> [Pcg64; 3] {
    [0u8, 1, 2].map(|axis| StreamId::new(sensor, channel, axis, term, index).rng(seed))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_distinct_and_reproducible() {
        let id = |axis, term, index| StreamId::new(3, Channel::Gyro, axis, term, index);
        let mut a = id(0, Term::Running, 0).rng(42);
        let mut b = id(0, Term::Running, 0).rng(42);
        let first: Vec<f64> = (0..5).map(|_| normal(&mut a)).collect();
        let again: Vec<f64> = (0..5).map(|_| normal(&mut b)).collect();
        assert_eq!(first, again);
        let others = [id(1, Term::Running, 0), id(0, Term::TurnOnBias, 0), id(0, Term::Running, 1)];
        for other in others {
            let mut c = other.rng(42);
            assert_ne!(normal(&mut c), first[0]);
        }
        let mut d = id(0, Term::Running, 0).rng(43);
        assert_ne!(normal(&mut d), first[0]);
    }

    #[test]
    fn every_stream_of_two_sensors_starts_differently() {
        use rand::Rng;
        let mut firsts = std::collections::HashSet::new();
        let terms = [Term::Running, Term::TurnOnBias, Term::ScaleFactor];
        for sensor in 0..2 {
            for channel in [Channel::Gyro, Channel::Accel, Channel::Mount] {
                for axis in 0..3 {
                    for term in terms.iter().copied().chain([Term::CrossAxis, Term::Misalignment]) {
                        for index in 0..12 {
                            let mut rng = StreamId::new(sensor, channel, axis, term, index).rng(99);
                            assert!(firsts.insert(rng.next_u64()));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn normals_have_unit_variance() {
        let mut rng = running_rng(7, 0, Channel::Accel);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let x = normal(&mut rng);
            s += x;
            s2 += x * x;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.01, "mean {mean} var {var}");
    }
}
