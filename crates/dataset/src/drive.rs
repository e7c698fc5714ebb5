//! The world of a dataset copy as the integrators see it: the torque profiles as continuous
//! inputs and the motion-controlled joints on their profiles.

use super::excitation::Profile;
use aaria_dynamics::Drive;
use aaria_robot::MAX_DOF;

/// The profiles of one copy of an episode. Motion-controlled joints follow their profile from
/// where they start. The efforts of a control step are made at once on the grid of its stage
/// times ([`ProfileDrive::prepare`]: the start, every half substep, the end), a rotation per
/// sinusoid and time instead of a `sin` ([`Profile::values_on_grid`]); a time off the grid is
/// evaluated directly.
#[derive(Debug)]
pub(crate) struct ProfileDrive<'a> {
    profiles: &'a [Profile],
    /// Per dof: true for a motion-controlled joint.
    motion: [bool; MAX_DOF],
    /// Per dof, the profile's own position at `t = 0` (subtracted, so a joint starts at rest
    /// where it is: at 0).
    origin: [f64; MAX_DOF],
    /// The torque profiles are the efforts at every instant (no gravity compensation, which a
    /// controller updates at its own rate and holds).
    continuous_effort: bool,
    /// The control step's grid: its start (s), spacing (s) and values (`points` per dof).
    grid: Grid,
}

/// Profile values at `t0 + m·step`, `m = 0 .. points`, dof by dof.
#[derive(Debug)]
struct Grid {
    t0: f64,
    step: f64,
    points: usize,
    /// `values[k·points + m]`: dof `k` at point `m`.
    values: Vec<f64>,
    /// Per dof, its sinusoids' turns over `step` ([`Profile::turns`]; made for the first step).
    turns: Vec<Vec<(f64, f64)>>,
}

impl Grid {
    /// The point of time `t` (s), when `t` is one (to 1e-9 of the spacing).
    fn point(&self, t: f64) -> Option<usize> {
        let m = ((t - self.t0) / self.step).round();
        let on = m >= 0.0 && (m as usize) < self.points && (t - (self.t0 + m * self.step)).abs() <= 1e-9 * self.step;
        on.then_some(m as usize)
    }
}

impl<'a> ProfileDrive<'a> {
    /// The drive of `profiles` (one per dof) for a robot whose dof `k` is motion-controlled
    /// when `motion[k]`.
    /// Its grids have `points` times (2·substeps + 1 for a control step's stages).
    pub(crate) fn new(
        profiles: &'a [Profile],
        motion: [bool; MAX_DOF],
        continuous_effort: bool,
        points: usize,
    ) -> Self {
        let origin = std::array::from_fn(|k| if motion[k] { profiles[k].motion(0.0)[0] } else { 0.0 });
        let values = vec![0.0; points * profiles.len()];
        let grid = Grid { t0: f64::NAN, step: f64::NAN, points, values, turns: Vec::new() };
        Self { profiles, motion, origin, continuous_effort, grid }
    }

    /// Makes the values at `t0 + m·step` (s), `m = 0 .. points`, the grid that [`Self::values`]
    /// reads from.
    pub(crate) fn prepare(&mut self, t0: f64, step: f64) {
        let grid = &mut self.grid;
        if grid.step != step {
            grid.turns = self.profiles.iter().map(|p| p.turns(step)).collect();
        }
        (grid.t0, grid.step) = (t0, step);
        let columns = grid.values.chunks_exact_mut(grid.points);
        for ((profile, turns), out) in self.profiles.iter().zip(&grid.turns).zip(columns) {
            profile.values_on_grid(t0, step, turns, out);
        }
    }

    /// Every profile's value at `t` (s), by dof (zero past the robot's dofs).
    pub(crate) fn values(&self, t: f64) -> [f64; MAX_DOF] {
        if let Some(m) = self.grid.point(t) {
            let points = self.grid.points;
            return std::array::from_fn(|k| self.grid.values.get(k * points + m).copied().unwrap_or(0.0));
        }
        let mut values = [0.0; MAX_DOF];
        for (v, profile) in values.iter_mut().zip(self.profiles) {
            *v = profile.value(t);
        }
        values
    }
}

impl Drive for ProfileDrive<'_> {
    fn effort(&self, t: f64, effort: &mut [f64]) -> bool {
        if !self.continuous_effort {
            return false;
        }
        let values = self.values(t);
        for (k, e) in effort.iter_mut().enumerate().filter(|(k, _)| !self.motion[*k]) {
            *e = values[k];
        }
        true
    }

    fn prescribed(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        for k in (0..q.len()).filter(|&k| self.motion[k]) {
            let [x, v, a] = self.profiles[k].motion(t);
            q[k] = x - self.origin[k];
            qd[k] = v;
            qdd[k] = a;
        }
    }
}
