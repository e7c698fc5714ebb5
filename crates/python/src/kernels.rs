//! The per-row calls behind `aaria.Robot`'s batched methods (see `robot.rs`): each converts one
//! row's arguments to an `aaria_dynamics` call and copies its result out.

use aaria_dynamics::{BatchData, Data, DynamicsError, Model};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// `Err(Stopped)` once the caller's stop flag is up (Ctrl-C during a batched call).
pub(crate) fn check_stop(stop: &AtomicBool) -> Result<(), DynamicsError> {
    if stop.load(Ordering::Relaxed) { Err(DynamicsError::Stopped { t: 0.0 }) } else { Ok(()) }
}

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
    out.copy_from_slice(aaria_dynamics::actuated_forward(model, data, args[0], args[1], args[2])?);
    Ok(())
}

/// Rows per parallel task of a batch (the lane path, and every batched kernel).
pub(crate) const ROWS_PER_TASK: usize = 64;

/// [`aaria_dynamics::actuated_forward_batch`] over tasks of [`ROWS_PER_TASK`] rows spread over
/// the rayon pool; each task first looks at `stop`.
pub(crate) fn forward_dynamics_lanes(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    stop: &AtomicBool,
) -> Result<Vec<f64>, DynamicsError> {
    let mut qdd = vec![0.0; q.len()];
    let chunk = ROWS_PER_TASK * model.nv();
    qdd.par_chunks_mut(chunk).enumerate().try_for_each_init(
        || BatchData::new(model),
        |data, (c, out)| {
            check_stop(stop)?;
            let span = c * chunk..c * chunk + out.len();
            aaria_dynamics::actuated_forward_batch(model, data, &q[span.clone()], &qd[span.clone()], &tau[span], out)
        },
    )?;
    Ok(qdd)
}

pub(crate) fn id_kernel(model: &Model, data: &mut Data, args: &[&[f64]], out: &mut [f64]) -> Result<(), DynamicsError> {
    out.copy_from_slice(aaria_dynamics::actuated_inverse(model, data, args[0], args[1], args[2])?);
    Ok(())
}

/// `[∂τ/∂q, ∂τ/∂q̇, ∂τ/∂q̈ = M]` of the actuated inverse dynamics, `3 × n × n` per row.
pub(crate) fn id_derivatives_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    let size = out.len() / 3;
    let (dq, rest) = out.split_at_mut(size);
    let (dqd, mass) = rest.split_at_mut(size);
    aaria_dynamics::actuated_inverse_derivatives(model, data, (args[0], args[1], args[2]), dq, dqd)?;
    mass.copy_from_slice(&data.mass_matrix);
    Ok(())
}

/// `[∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ]` of the actuated forward dynamics, `3 × n × n` per row.
pub(crate) fn fd_derivatives_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    let size = out.len() / 3;
    let (dq, rest) = out.split_at_mut(size);
    let (dqd, dtau) = rest.split_at_mut(size);
    aaria_dynamics::actuated_forward_derivatives(model, data, (args[0], args[1], args[2]), [dq, dqd, dtau])
}

/// `∂τ/∂π` (`n × 10·n_bodies`) then `∂τ/∂b` (`n × n`) of the actuated inverse dynamics, per row.
pub(crate) fn id_parameter_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    parameter_columns(model, out, |dp, db| {
        aaria_dynamics::actuated_inverse_parameter_derivatives(model, data, (args[0], args[1], args[2]), dp, db)
    })
}

/// `∂q̈/∂π` (`n × 10·n_bodies`) then `∂q̈/∂b` (`n × n`) of the actuated forward dynamics, per row.
pub(crate) fn fd_parameter_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    parameter_columns(model, out, |dp, db| {
        aaria_dynamics::actuated_forward_parameter_derivatives(model, data, (args[0], args[1], args[2]), dp, db)
    })
}

/// Runs `derivatives` into the parameter block (`n × 10·n_bodies`) and the damping block
/// (`n × n`) of `out`, one after the other.
fn parameter_columns(
    model: &Model,
    out: &mut [f64],
    derivatives: impl FnOnce(&mut [f64], &mut [f64]) -> Result<(), DynamicsError>,
) -> Result<(), DynamicsError> {
    let (dp, db) = out.split_at_mut(model.nv() * aaria_dynamics::PARAMS_PER_BODY * model.n_bodies());
    derivatives(dp, db)
}

/// `[∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂u, ∂τ/∂q, ∂τ/∂q̇, ∂τ/∂u]` of the actuated hybrid dynamics, `6 × n × n`
/// per row.
pub(crate) fn hybrid_derivatives_kernel(
    model: &Model,
    data: &mut Data,
    args: &[&[f64]],
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    let size = out.len() / 6;
    let mut blocks = out.chunks_exact_mut(size.max(1));
    let mut next = || blocks.next().unwrap_or_default();
    let blocks = [next(), next(), next(), next(), next(), next()];
    aaria_dynamics::actuated_hybrid_derivatives(model, data, (args[0], args[1], args[2]), blocks)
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
    let n = model.nv();
    aaria_dynamics::actuated_hybrid(model, data, args[0], args[1], args[2])?;
    out[..n].copy_from_slice(&data.qdd);
    out[n..].copy_from_slice(&data.tau);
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
