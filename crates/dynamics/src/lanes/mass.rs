//! The joint-space mass matrices of the chains in the lanes (the composite-rigid-body algorithm
//! in the world frame), from the same placements and rigid inertias as the lane sweep: at the
//! positions of the last sweep they cost only the composite sums and the products.

use super::robot::dof_rows;
use super::simd::{L, Lanes, Width};
use super::spatial::Sym6;
use super::{LaneData, check_chains, factorise};
use crate::error::{DynamicsError, check_len};
use crate::model::Model;

/// The joint-space mass matrix `M(q)` of each chain loaded by [`LaneData::load_chain`] at the
/// positions `q` (one row of `W` values per body row, as [`super::hybrid_lanes`]): `mass[i·n + j]`
/// (`n` the lanes' rows) holds, per lane, the entry of body rows `i` and `j` (kg·m², kg·m or
/// kg; 0 where either joint is fixed or absent and the lane's positions are finite). The payload is included, the armature not.
/// Each lane equals [`crate::crba`] of its robot up to rounding and is the same bits for any
/// `W` and whatever the other lanes hold. Leaves the lanes factorised at `q`: a sweep at the same
/// positions next reuses the placements and articulated inertias. A checked lane whose
/// articulated inertia is singular is [`DynamicsError::Singular`], as the sweep.
pub(crate) fn mass_matrix_lanes<const W: usize>(
    data: &mut LaneData<W>,
    q: &[[f64; W]],
    mass: &mut [[f64; W]],
) -> Result<(), DynamicsError>
where
    Lanes<W>: Width,
{
    check_chains(data)?;
    let n = data.nv;
    check_len("q", q.as_flattened(), W * n)?;
    check_len("mass", mass.as_flattened(), W * n * n)?;
    for (d, s) in data.lanes_in[0].iter_mut().zip(q) {
        *d = L::new(*s);
    }
    factorise(data)?;
    // The composite inertia of the bodies from `i` to the leaf (a chain: each body's only child
    // is the next), in the world frame where no change of frame is needed.
    let mut composite = Sym6::default();
    let (rigid, axes) = (&data.rigid[..n], &data.axis[..n]);
    for i in (0..n).rev() {
        composite.add_assign(&rigid[i]);
        let force = composite.mul(axes[i]);
        for j in 0..=i {
            let m = axes[j].dot(force).to_array();
            mass[i * n + j] = m;
            mass[j * n + i] = m;
        }
    }
    Ok(())
}

/// Lane `lane`'s `nv × nv` mass matrix (row-major, by degree of freedom) out of the body-row
/// matrices of [`mass_matrix_lanes`] (`rows` rows), for the robot `model` loaded there.
pub(crate) fn lane_mass_matrix<const W: usize>(
    model: &Model,
    rows_mass: &[[f64; W]],
    rows: usize,
    lane: usize,
    out: &mut [f64],
) {
    let n = model.nv();
    for (i, ki) in dof_rows(model) {
        for (j, kj) in dof_rows(model) {
            out[ki * n + kj] = rows_mass[i * rows + j][lane];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{lane_mass_matrix, mass_matrix_lanes};
    use crate::lanes::{LaneData, Lanes, Width};
    use crate::{Actuation, BodyInertia, Data, Joint, JointKind, MdhRow, Model, Tool, crba};
    use glam::{DMat3, DVec3};

    /// Uniform in [lo, hi) from a SplitMix64 state.
    fn uniform(state: &mut u64, lo: f64, hi: f64) -> f64 {
        *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        lo + (hi - lo) * (((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64)
    }

    fn body(s: &mut u64) -> BodyInertia {
        let mass = uniform(s, 0.2, 5.0);
        let com = DVec3::new(uniform(s, -0.3, 0.3), uniform(s, -0.3, 0.3), uniform(s, -0.3, 0.3));
        let d = DVec3::new(uniform(s, 0.001, 0.05), uniform(s, 0.001, 0.05), uniform(s, 0.001, 0.05)) * mass;
        let r = DMat3::from_rotation_z(uniform(s, -3.0, 3.0)) * DMat3::from_rotation_x(uniform(s, -3.0, 3.0));
        BodyInertia::new(
            mass,
            com,
            r * DMat3::from_diagonal(DVec3::new(d.y + d.z, d.x + d.z, d.x + d.y)) * r.transpose(),
        )
    }

    /// A chain of 1-6 joints, revolute, prismatic or (not first) fixed, some motion-controlled; a
    /// payload on the tool body of every other seed.
    fn chain(seed: u64) -> Model {
        let mut s = seed;
        let n = 1 + (uniform(&mut s, 0.0, 6.0) as usize).min(5);
        let joints = (0..n)
            .map(|i| {
                let pick = uniform(&mut s, 0.0, 1.0);
                let kind = match pick {
                    p if p < 0.15 && i > 0 => JointKind::Fixed,
                    p if p < 0.4 => JointKind::Prismatic,
                    _ => JointKind::Revolute,
                };
                let (a, b, c, d) = (
                    uniform(&mut s, -3.1, 3.1),
                    uniform(&mut s, -0.5, 0.5),
                    uniform(&mut s, -3.1, 3.1),
                    uniform(&mut s, -0.5, 0.5),
                );
                let mut j = Joint::new(kind, MdhRow::new(a, b, c, d).placement());
                j.parent = i.checked_sub(1);
                j.body = body(&mut s);
                if kind != JointKind::Fixed && uniform(&mut s, 0.0, 1.0) < 0.25 {
                    j.actuation = Actuation::Motion;
                }
                j
            })
            .collect();
        let payload = if seed % 2 == 0 { body(&mut s) } else { BodyInertia::ZERO };
        let tool = Tool { body: n - 1, placement: crate::Transform::IDENTITY };
        Model::new(joints, DVec3::new(0.0, 0.0, -9.81), Some(tool), payload).expect("a valid chain")
    }

    /// Each lane's mass matrices by degree of freedom, the robots `models` loaded `W` at a time
    /// (their motion-controlled joints prescribed) into lanes for chains of `bodies` bodies. Each
    /// group's matrices are asked for twice: the second time from the kept factorisation.
    fn lane_matrices<const W: usize>(models: &[Model], qs: &[Vec<f64>], bodies: usize) -> Vec<Vec<f64>>
    where
        Lanes<W>: Width,
    {
        let mut lanes = LaneData::<W>::for_chains(bodies);
        let mut out = Vec::new();
        for (group, group_q) in models.chunks(W).zip(qs.chunks(W)) {
            let mut q_rows = vec![[0.0; W]; bodies];
            for (l, (m, q)) in group.iter().zip(group_q).enumerate() {
                lanes.load_chain(l, m, true).unwrap();
                for i in 0..m.n_bodies() {
                    if let Some(k) = m.dof_of(i) {
                        q_rows[i][l] = q[k];
                    }
                }
            }
            let mut rows = vec![[0.0; W]; bodies * bodies];
            mass_matrix_lanes(&mut lanes, &q_rows, &mut rows).unwrap();
            let mut again = vec![[f64::NAN; W]; bodies * bodies];
            mass_matrix_lanes(&mut lanes, &q_rows, &mut again).unwrap();
            let bits = |m: &[[f64; W]]| m.as_flattened().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&rows), bits(&again), "the kept factorisation gives the same matrices");
            for (l, m) in group.iter().enumerate() {
                let mut mass = vec![f64::NAN; m.nv() * m.nv()];
                lane_mass_matrix(m, &rows, bodies, l, &mut mass);
                out.push(mass);
            }
        }
        out
    }

    #[test]
    fn each_lane_is_its_robots_crba_and_the_same_bits_in_any_group() {
        let models: Vec<Model> = (0..13).map(|seed| chain(seed * 7 + 1)).collect();
        let mut s = 99;
        let qs: Vec<Vec<f64>> =
            models.iter().map(|m| (0..m.nv()).map(|_| uniform(&mut s, -2.0, 2.0)).collect()).collect();
        let four = lane_matrices::<4>(&models, &qs, 6);
        let one = lane_matrices::<1>(&models, &qs, 6);
        let padded = lane_matrices::<1>(&models, &qs, 8);
        for (i, model) in models.iter().enumerate() {
            let mut data = Data::new(model);
            let want = crba(model, &mut data, &qs[i]).unwrap();
            let scale = want.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
            for (k, (&w, &g)) in want.iter().zip(&four[i]).enumerate() {
                assert!((w - g).abs() <= 1e-12 * scale, "robot {i} entry {k}: crba {w}, lanes {g}");
            }
            let bits = |m: &[f64]| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&four[i]), bits(&one[i]), "robot {i}: four lanes and one");
            assert_eq!(bits(&padded[i]), bits(&one[i]), "robot {i}: padded with absent bodies");
        }
    }
}
