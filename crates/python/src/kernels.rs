//! The per-row computations behind `aaria.Robot`'s batched methods (see `robot.rs`).

use aaria_dynamics::{BatchData, Data, DynamicsError, Model};
use rayon::prelude::*;

pub(crate) fn fk_kernel(model: &Model, data: &mut Data, args: &[&[f64]], out: &mut [f64]) -> Result<(), DynamicsError> {
    aaria_dynamics::forward_kinematics(model, data, args[0])?;
    for (pose, o) in data.world_m_body.iter().zip(out.chunks_exact_mut(16)) {
        o.copy_from_slice(pose.to_homogeneous().as_flattened());
    }
    Ok(())
}

pub(crate) fn tool_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    aaria_dynamics::forward_kinematics(model, data, args[0])?;
    out.copy_from_slice(data.world_m_tool.to_homogeneous().as_flattened());
    Ok(())
}

pub(crate) fn fd_kernel(model: &Model, data: &mut Data, args: &[&[f64]], out: &mut [f64]) -> Result<(), DynamicsError> {
    let (q, qd, tau) = (args[0], args[1], args[2]);
    let mut net = [0.0; aaria_dynamics::MAX_BODIES];
    let net = &mut net[..model.nv()];
    aaria_dynamics::passive_forces(model, qd, net);
    for (x, t) in net.iter_mut().zip(tau) {
        *x += t;
    }
    out.copy_from_slice(aaria_dynamics::aba(model, data, q, qd, net)?);
    Ok(())
}

/// Rows per parallel task of the lane path.
const ROWS_PER_TASK: usize = 64;

/// Batched forward dynamics with passive forces, four rows at a time in SIMD lanes, tasks of
/// [`ROWS_PER_TASK`] rows spread over the rayon pool.
pub(crate) fn forward_dynamics_lanes(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<Vec<f64>, DynamicsError> {
    let n = model.nv();
    let mut qdd = vec![0.0; q.len()];
    let chunk = ROWS_PER_TASK * n;
    qdd.par_chunks_mut(chunk).enumerate().try_for_each_init(
        || (BatchData::new(model), vec![0.0; chunk]),
        |(data, net), (c, out)| {
            let span = c * chunk..c * chunk + out.len();
            let (qd_rows, tau_rows) = (&qd[span.clone()], &tau[span.clone()]);
            let net = &mut net[..out.len()];
            for ((net_row, qd_row), tau_row) in
                net.chunks_exact_mut(n).zip(qd_rows.chunks_exact(n)).zip(tau_rows.chunks_exact(n))
            {
                aaria_dynamics::passive_forces(model, qd_row, net_row);
                for (x, t) in net_row.iter_mut().zip(tau_row) {
                    *x += t;
                }
            }
            aaria_dynamics::aba_batch(model, data, &q[span], qd_rows, net, out)
        },
    )?;
    Ok(qdd)
}

pub(crate) fn id_kernel(model: &Model, data: &mut Data, args: &[&[f64]], out: &mut [f64]) -> Result<(), DynamicsError> {
    let tau = aaria_dynamics::rnea(model, data, args[0], args[1], args[2])?;
    out.copy_from_slice(tau);
    aaria_dynamics::passive_forces(model, args[1], &mut data.qdd);
    for (o, p) in out.iter_mut().zip(&data.qdd) {
        *o -= p;
    }
    Ok(())
}

pub(crate) fn regressor_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    out.copy_from_slice(aaria_dynamics::regressor(model, data, args[0], args[1], args[2])?);
    Ok(())
}

pub(crate) fn hybrid_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    let (q, qd, u) = (args[0], args[1], args[2]);
    let n = model.nv();
    let mut net = [0.0; aaria_dynamics::MAX_BODIES];
    let (net, passive) = net.split_at_mut(n);
    aaria_dynamics::passive_forces(model, qd, &mut passive[..n]);
    for (k, j) in model.joints().iter().enumerate().filter_map(|(b, j)| model.dof_of(b).map(|k| (k, j))) {
        let effort = j.actuation == aaria_dynamics::Actuation::Effort;
        net[k] = if effort { u[k] + passive[k] } else { u[k] };
    }
    aaria_dynamics::hybrid_dynamics(model, data, q, qd, net)?;
    out[..n].copy_from_slice(&data.qdd);
    for (k, j) in model.joints().iter().enumerate().filter_map(|(b, j)| model.dof_of(b).map(|k| (k, j))) {
        let effort = j.actuation == aaria_dynamics::Actuation::Effort;
        out[n + k] = if effort { u[k] } else { data.tau[k] - passive[k] };
    }
    Ok(())
}

pub(crate) fn energy_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    out[0] = aaria_dynamics::kinetic_energy(model, data, args[0], args[1])?;
    out[1] = aaria_dynamics::potential_energy(model, data, args[0])?;
    Ok(())
}

pub(crate) fn crba_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    out.copy_from_slice(aaria_dynamics::crba(model, data, args[0])?);
    Ok(())
}
