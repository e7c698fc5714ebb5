//! Time steps of four robots at once: the lane counterpart of [`crate::step`]'s semi-implicit
//! Euler, for robots whose joints are all free, torque-controlled, frictionless and unlimited.

use super::{BatchData, LANES, aba_lanes};
use crate::error::DynamicsError;
use crate::model::Model;

/// Net efforts of four robots under viscous damping only: `net = effort − damping·qd` per degree
/// of freedom and lane (all `nv` rows of `LANES` values).
pub fn damped_net_lanes(
    effort: &[[f64; LANES]],
    damping: &[[f64; LANES]],
    qd: &[[f64; LANES]],
    net: &mut [[f64; LANES]],
) {
    for (((x, e), b), v) in net.iter_mut().zip(effort).zip(damping).zip(qd) {
        for l in 0..LANES {
            x[l] = e[l] - b[l] * v[l];
        }
    }
}

/// One semi-implicit Euler step of length `h` (s) of the four robots loaded in `data`: `qdd`
/// from [`aba_lanes`] under the net efforts `net`, then `qd += h·qdd`, `q += h·qd`. With the
/// armature `h·damping` set on `data` ([`BatchData::set_armature`]) the damping is implicit, as
/// in the scalar stepper.
pub fn euler_step_lanes(
    structure: &Model,
    data: &mut BatchData,
    q: &mut [[f64; LANES]],
    qd: &mut [[f64; LANES]],
    net: &[[f64; LANES]],
    qdd: &mut [[f64; LANES]],
    h: f64,
) -> Result<(), DynamicsError> {
    aba_lanes(structure, data, q, qd, net, qdd)?;
    for ((q, qd), qdd) in q.iter_mut().zip(qd.iter_mut()).zip(qdd.iter()) {
        for l in 0..LANES {
            qd[l] += h * qdd[l];
            q[l] += h * qd[l];
        }
    }
    Ok(())
}
