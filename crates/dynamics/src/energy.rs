//! Mechanical energy of the robot.

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::kinematics::{check_data, dof_value, placements};
use crate::model::Model;

/// Kinetic energy (J) of all bodies at `(q, qd)`, base velocity included.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> Result<f64, DynamicsError> {
    check_data(model, data)?;
    check_len("q", q, model.nv())?;
    check_len("qd", qd, model.nv())?;
    placements(model, data, q);
    let mut energy = 0.0;
    for (i, j) in model.joints.iter().enumerate() {
        let vp = j.parent.map_or(data.base.velocity, |p| data.v[p]);
        let v = data.parent_m_body[i].inv_act_motion(vp) + j.axis() * dof_value(model, i, qd);
        data.v[i] = v;
        energy += model.body_inertia(i).kinetic_energy(v);
    }
    Ok(energy)
}

/// Gravitational potential energy (J) at `q`, zero at the world origin: `−Σ mᵢ·g·cᵢ`.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64, DynamicsError> {
    check_data(model, data)?;
    check_len("q", q, model.nv())?;
    placements(model, data, q);
    let g = model.gravity;
    let energy = (0..model.n_bodies())
        .map(|i| {
            let b = model.body_inertia(i);
            -b.mass * g.dot(data.world_m_body[i].transform_point(b.com))
        })
        .sum();
    Ok(energy)
}
