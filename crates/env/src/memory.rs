//! The episode so far as an observation sees it: the last K control samples of some parts
//! (history) and the running mean and root mean square of some parts over every sample since the
//! reset (statistics), the evidence a memoryless policy cannot keep itself.
//!
//! A sample is recorded at the reset and after every control step, from the same instant values
//! the observation's parts show (before clipping). Nothing allocates after [`EpisodeMemory::new`].

use crate::observation::MemoryLayout;
use crate::part::{Entry, Part};
use serde::{Deserialize, Serialize};

/// History ring and running sums of one episode.
#[derive(Clone, Debug, Default)]
pub(crate) struct EpisodeMemory {
    layout: MemoryLayout,
    /// Values of one sample of every history part, concatenated.
    history_width: usize,
    /// `history_steps × history_width`, sample `s` in row `s % history_steps`.
    ring: Vec<f32>,
    /// Sum and sum of squares of every statistics value, concatenated in layout order.
    sum: Vec<f64>,
    sum_sq: Vec<f64>,
    /// One sample of the statistics parts (scratch).
    sample: Vec<f32>,
    /// Samples recorded since the reset.
    samples: usize,
}

impl EpisodeMemory {
    /// Empty memory of `layout`.
    pub(crate) fn new(layout: &MemoryLayout) -> Self {
        let history_width = layout.history.iter().map(|p| p.1).sum();
        let stats_width = layout.statistics.iter().map(|p| p.1).sum();
        Self {
            layout: layout.clone(),
            history_width,
            ring: vec![0.0; layout.history_steps * history_width],
            sum: vec![0.0; stats_width],
            sum_sq: vec![0.0; stats_width],
            sample: vec![0.0; stats_width],
            samples: 0,
        }
    }

    /// The samples so far as plain data.
    pub(crate) fn memory_state(&self) -> MemoryState {
        MemoryState {
            ring: self.ring.clone(),
            sum: self.sum.clone(),
            sum_sq: self.sum_sq.clone(),
            samples: self.samples,
        }
    }

    /// Continues from `state` (of a memory of the same layout); on error (the field and why)
    /// nothing changes.
    pub(crate) fn set_memory_state(&mut self, state: &MemoryState) -> Result<(), (&'static str, String)> {
        let sizes = [
            ("ring", state.ring.len(), self.ring.len()),
            ("sum", state.sum.len(), self.sum.len()),
            ("sum_sq", state.sum_sq.len(), self.sum_sq.len()),
        ];
        for (name, got, want) in sizes {
            if got != want {
                return Err((name, format!("expected {want} values, got {got}")));
            }
        }
        self.ring.copy_from_slice(&state.ring);
        self.sum.copy_from_slice(&state.sum);
        self.sum_sq.copy_from_slice(&state.sum_sq);
        self.samples = state.samples;
        Ok(())
    }

    /// Whether there is anything to remember.
    pub(crate) fn is_empty(&self) -> bool {
        self.history_width == 0 && self.sum.is_empty()
    }

    /// Records one sample; `instant(part, out)` writes the current values of `part` into `out`
    /// (zeros past the robot's joints).
    pub(crate) fn record(&mut self, mut instant: impl FnMut(Part, &mut [f32])) {
        if self.layout.history_steps > 0 {
            let row = (self.samples % self.layout.history_steps) * self.history_width;
            let mut offset = row;
            for &(part, len) in &self.layout.history {
                let dst = &mut self.ring[offset..offset + len];
                dst.fill(0.0);
                instant(part, dst);
                offset += len;
            }
        }
        let mut offset = 0;
        for &(part, len) in &self.layout.statistics {
            let dst = &mut self.sample[offset..offset + len];
            dst.fill(0.0);
            instant(part, dst);
            offset += len;
        }
        for ((s, sq), &v) in self.sum.iter_mut().zip(&mut self.sum_sq).zip(&self.sample) {
            let v = f64::from(v);
            *s += v;
            *sq += v * v;
        }
        self.samples += 1;
    }

    /// Writes the memory entry `entry` of the layout (a history, mean or rms) into `out`;
    /// returns false for a part's current value, which the memory does not hold.
    pub(crate) fn write(&self, entry: Entry, out: &mut [f32]) -> bool {
        match entry {
            Entry::History(part) => self.write_history(part, out),
            Entry::Mean(part) => self.write_statistic(part, out, |sum, _, n| sum / n),
            Entry::Rms(part) => self.write_statistic(part, out, |_, sum_sq, n| (sum_sq / n).sqrt()),
            Entry::Now(_) => return false,
        }
        true
    }

    /// The last `history_steps` samples of `part`, oldest first, zeros before the reset.
    fn write_history(&self, part: Part, out: &mut [f32]) {
        let Some((offset, len)) = find(&self.layout.history, part) else { return };
        let steps = self.layout.history_steps;
        for (k, dst) in out.chunks_exact_mut(len).enumerate().take(steps) {
            // Row k shows sample `samples - steps + k`.
            match (self.samples + k).checked_sub(steps) {
                Some(sample) => {
                    let row = (sample % steps) * self.history_width + offset;
                    dst.copy_from_slice(&self.ring[row..row + len]);
                }
                None => dst.fill(0.0),
            }
        }
    }

    /// `value(sum, sum of squares, samples)` of every value of `part` (zeros before any sample).
    fn write_statistic(&self, part: Part, out: &mut [f32], value: impl Fn(f64, f64, f64) -> f64) {
        let Some((offset, len)) = find(&self.layout.statistics, part) else { return };
        let n = self.samples as f64;
        for (k, dst) in out.iter_mut().enumerate().take(len) {
            *dst = if self.samples == 0 { 0.0 } else { value(self.sum[offset + k], self.sum_sq[offset + k], n) as f32 };
        }
    }
}

/// What an [`EpisodeMemory`] has recorded, as plain data.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct MemoryState {
    /// The history ring (`history_steps × history_width`).
    pub(crate) ring: Vec<f32>,
    /// Sums of the statistics values.
    pub(crate) sum: Vec<f64>,
    /// Sums of squares of the statistics values.
    pub(crate) sum_sq: Vec<f64>,
    /// Samples recorded since the reset.
    pub(crate) samples: usize,
}

/// Offset and size of `part` among the concatenated `(part, size)` entries.
fn find(parts: &[(Part, usize)], part: Part) -> Option<(usize, usize)> {
    let mut offset = 0;
    for &(p, len) in parts {
        if p == part {
            return Some((offset, len));
        }
        offset += len;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn memory(steps: usize) -> EpisodeMemory {
        let layout = MemoryLayout {
            history_steps: steps,
            history: vec![(Part::Q, 2), (Part::Tool, 3)],
            statistics: vec![(Part::Qd, 2)],
        };
        EpisodeMemory::new(&layout)
    }

    /// Sample `s` has q = (s, -s), tool = (10 s, 0, 1), qd = (s, 2).
    fn record(m: &mut EpisodeMemory, s: f32) {
        m.record(|part, out| match part {
            Part::Q => out.copy_from_slice(&[s, -s]),
            Part::Tool => out.copy_from_slice(&[10.0 * s, 0.0, 1.0]),
            Part::Qd => out.copy_from_slice(&[s, 2.0]),
            _ => panic!("unexpected part {part:?}"),
        });
    }

    #[test]
    fn history_is_oldest_first_with_zeros_before_the_reset() {
        let mut m = memory(3);
        let mut out = [9.0_f32; 6];
        m.write(Entry::History(Part::Q), &mut out);
        assert_eq!(out, [0.0; 6]);
        record(&mut m, 1.0);
        record(&mut m, 2.0);
        m.write(Entry::History(Part::Q), &mut out);
        assert_eq!(out, [0.0, 0.0, 1.0, -1.0, 2.0, -2.0]);
        for s in 3..=7 {
            record(&mut m, s as f32);
        }
        m.write(Entry::History(Part::Q), &mut out);
        assert_eq!(out, [5.0, -5.0, 6.0, -6.0, 7.0, -7.0]);
        let mut tool = [0.0_f32; 9];
        m.write(Entry::History(Part::Tool), &mut tool);
        assert_eq!(tool, [50.0, 0.0, 1.0, 60.0, 0.0, 1.0, 70.0, 0.0, 1.0]);
    }

    #[test]
    fn statistics_are_the_mean_and_rms_of_every_sample() {
        let mut m = memory(1);
        for s in [1.0, 2.0, 3.0, 4.0] {
            record(&mut m, s);
        }
        let (mut mean, mut rms) = ([0.0_f32; 2], [0.0_f32; 2]);
        assert!(m.write(Entry::Mean(Part::Qd), &mut mean) && m.write(Entry::Rms(Part::Qd), &mut rms));
        assert_eq!(mean, [2.5, 2.0]);
        assert!((rms[0] - 7.5_f32.sqrt()).abs() < 1e-6 && rms[1] == 2.0);
        assert!(!m.write(Entry::Now(Part::Q), &mut mean));
    }
}
