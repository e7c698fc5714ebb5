//! Composite-rigid-body algorithm for the joint-space mass matrix, and a small dense Cholesky.

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::kinematics::{check_data, placements};
use crate::model::Model;

/// The joint-space mass matrix `M(q)` (row-major `nv × nv`, kg·m² / kg), left in
/// `data.mass_matrix`. The payload is included; the base motion does not enter.
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> Result<&'a [f64], DynamicsError> {
    check_data(model, data)?;
    check_len("q", q, model.nv())?;
    placements(model, data, q);
    composite_inertias(model, data);
    fill_mass_matrix(model, data);
    Ok(&data.mass_matrix)
}

/// Composite inertia of every subtree, in its root body's coordinates, into `data.ia`.
fn composite_inertias(model: &Model, data: &mut Data) {
    for i in 0..model.n_bodies() {
        data.ia[i] = model.body_inertia(i).to_spatial();
    }
    for i in (0..model.n_bodies()).rev() {
        if let Some(p) = model.joints[i].parent {
            let up = data.ia[i].to_parent(&data.parent_m_body[i]);
            data.ia[p] = data.ia[p].add(&up);
        }
    }
}

fn fill_mass_matrix(model: &Model, data: &mut Data) {
    let n = model.nv();
    for i in 0..model.n_bodies() {
        let Some(ki) = model.dof_of(i) else { continue };
        let s = model.joints[i].axis();
        let mut f = data.ia[i].mul_motion(s);
        data.mass_matrix[ki * n + ki] = s.dot(f);
        let mut j = i;
        while let Some(p) = model.joints[j].parent {
            f = data.parent_m_body[j].act_force(f);
            j = p;
            if let Some(kj) = model.dof_of(j) {
                let m = model.joints[j].axis().dot(f);
                data.mass_matrix[ki * n + kj] = m;
                data.mass_matrix[kj * n + ki] = m;
            }
        }
    }
}

/// In-place Cholesky factorisation `A = L·Lᵀ` of a row-major `n × n` symmetric matrix; the lower
/// triangle of `a` receives `L`. Fails with the pivot index if `A` is not positive definite.
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), DynamicsError> {
    check_len("matrix", a, n * n)?;
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= 0.0 {
            return Err(DynamicsError::Singular { dof: j, value: d });
        }
        let l = d.sqrt();
        a[j * n + j] = l;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / l;
        }
    }
    Ok(())
}

/// Solves `L·Lᵀ·x = b` in place, given the factor from [`cholesky_in_place`].
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}
