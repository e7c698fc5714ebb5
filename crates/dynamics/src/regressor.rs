//! The joint-effort regressor of the standard inertial parameters: `tau = Y(q, qd, qdd) · π`.

use crate::data::Data;
use crate::error::{DynamicsError, check_len};
use crate::inertia::{BodyInertia, PARAMS_PER_BODY};
use crate::kinematics::{base_acceleration_with_gravity, check_data, motion_pass, placements};
use crate::model::Model;
use crate::spatial::{Force, Motion};
use glam::DVec3;

/// The standard parameters of one body (see [`PARAMS_PER_BODY`]), expressed in the body's frame.
fn body_parameters(b: &BodyInertia) -> [f64; PARAMS_PER_BODY] {
    let h = b.com * b.mass;
    // The angular block of the spatial inertia is I_O = I_c + m·(|c|²·1 − c·cᵀ).
    let io = b.to_spatial().aa;
    [b.mass, h.x, h.y, h.z, io.x_axis.x, io.y_axis.x, io.z_axis.x, io.y_axis.y, io.z_axis.y, io.z_axis.z]
}

/// The inertial parameters `π` of every body of `model` (length `10 · n_bodies`), body by body in
/// the order of [`PARAMS_PER_BODY`], such that `regressor(..) · π == rnea(..)`. The payload is
/// part of the parameters of the body carrying the tool.
pub fn inertial_parameters(model: &Model) -> Vec<f64> {
    (0..model.n_bodies()).flat_map(|i| body_parameters(model.body_inertia(i))).collect()
}

/// `I(π)·m` for the parameters `π` of one body, any values (a unit vector included): with
/// `h = m·c` and `Ī` the inertia about the origin, `n = Ī·ω + h × v` and `f = m·v − h × ω`.
#[inline]
fn params_mul_motion(pi: &[f64; PARAMS_PER_BODY], m: Motion) -> Force {
    let h = DVec3::new(pi[1], pi[2], pi[3]);
    let w = m.ang;
    let iw = DVec3::new(
        pi[4] * w.x + pi[5] * w.y + pi[6] * w.z,
        pi[5] * w.x + pi[7] * w.y + pi[8] * w.z,
        pi[6] * w.x + pi[8] * w.y + pi[9] * w.z,
    );
    Force::new(iw + h.cross(m.lin), m.lin * pi[0] - h.cross(w))
}

/// The regressor `Y(q, qd, qdd)`, row-major `nv × (10 · n_bodies)`, with
/// `Y · inertial_parameters(model) == rnea(model, data, q, qd, qdd)`: same gravity, same base
/// motion from `data.base`, passive joint forces not included. Column `10·i + p` is the effort
/// per unit of parameter `p` of body `i`. The result is also left in `data.regressor`; `data.v`
/// and `data.a` are left as after [`crate::rnea`]; `data.f` and `data.tau` are not touched.
pub fn regressor<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'a [f64], DynamicsError> {
    check_data(model, data)?;
    let n = model.nv();
    check_len("q", q, n)?;
    check_len("qd", qd, n)?;
    check_len("qdd", qdd, n)?;
    placements(model, data, q);
    let a0 = base_acceleration_with_gravity(model, data);
    motion_pass(model, data, qd, qdd, a0);
    regressor_from_motion(model, data);
    Ok(&data.regressor)
}

/// The regressor into `data.regressor` from the placements, velocities and accelerations
/// already in `data` (as [`crate::rnea`] leaves them, gravity in the accelerations): body force
/// per unit parameter, projected on every joint between the body and the base.
pub(crate) fn regressor_from_motion(model: &Model, data: &mut Data) {
    let cols = PARAMS_PER_BODY * model.n_bodies();
    // Sized at the first call (most work spaces never hold a regressor), reused after.
    data.regressor.resize(model.nv() * cols, 0.0);
    data.regressor.fill(0.0);
    for j in 0..model.n_bodies() {
        let (v, a) = (data.v[j], data.a[j]);
        for p in 0..PARAMS_PER_BODY {
            let mut unit = [0.0; PARAMS_PER_BODY];
            unit[p] = 1.0;
            let mut f = params_mul_motion(&unit, a) + v.cross_force(params_mul_motion(&unit, v));
            let col = PARAMS_PER_BODY * j + p;
            let mut i = j;
            loop {
                if let Some(k) = model.dof_of(i) {
                    data.regressor[k * cols + col] = model.joints[i].axis().dot(f);
                }
                let Some(parent) = model.joints[i].parent else { break };
                f = data.parent_m_body[i].act_force(f);
                i = parent;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::BaseMotion;
    use crate::mdh::MdhRow;
    use crate::model::{Joint, JointKind, Tool};
    use crate::rnea::rnea;
    use crate::spatial::Transform;
    use glam::DMat3;

    /// SplitMix64, uniform in [lo, hi).
    struct Rng(u64);
    impl Rng {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            lo + (hi - lo) * (((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64)
        }
        fn vec3(&mut self, s: f64) -> DVec3 {
            DVec3::new(self.uniform(-s, s), self.uniform(-s, s), self.uniform(-s, s))
        }
        fn rot(&mut self) -> DMat3 {
            let mut a = || self.uniform(-3.1, 3.1);
            DMat3::from_rotation_z(a()) * DMat3::from_rotation_x(a()) * DMat3::from_rotation_z(a())
        }
    }

    /// A valid body: principal moments from a positive second-moment diagonal, random axes.
    fn random_body(rng: &mut Rng) -> BodyInertia {
        let mass = rng.uniform(0.2, 5.0);
        let com = rng.vec3(0.3);
        let s = DVec3::new(rng.uniform(0.001, 0.05), rng.uniform(0.001, 0.05), rng.uniform(0.001, 0.05)) * mass;
        let r = rng.rot();
        let moments = DMat3::from_diagonal(DVec3::new(s.y + s.z, s.x + s.z, s.x + s.y));
        BodyInertia::new(mass, com, r * moments * r.transpose())
    }

    /// `n` joints, mostly a chain with some branches; revolute, prismatic and a few fixed joints;
    /// with `payload`, a random payload on a random tool placement on a random body.
    fn random_model(rng: &mut Rng, n: usize, payload: bool) -> Model {
        let joints = (0..n)
            .map(|i| {
                let u = rng.uniform(0.0, 1.0);
                let kind = if u < 0.1 {
                    JointKind::Fixed
                } else if u < 0.4 {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                };
                let row = MdhRow::new(
                    rng.uniform(-3.1, 3.1),
                    rng.uniform(-0.5, 0.5),
                    rng.uniform(-3.1, 3.1),
                    rng.uniform(-0.5, 0.5),
                );
                let mut j = Joint::new(kind, row.placement());
                let branch = i > 1 && rng.uniform(0.0, 1.0) < 0.2;
                j.parent = if branch { Some(rng.uniform(0.0, i as f64) as usize) } else { i.checked_sub(1) };
                j.body = random_body(rng);
                j
            })
            .collect();
        let tool =
            Tool { body: rng.uniform(0.0, n as f64) as usize, placement: Transform::new(rng.rot(), rng.vec3(0.2)) };
        let load = if payload { random_body(rng) } else { BodyInertia::ZERO };
        Model::new(joints, rng.vec3(10.0), Some(tool), load).unwrap()
    }

    fn times(y: &[f64], pi: &[f64]) -> Vec<f64> {
        y.chunks(pi.len()).map(|row| row.iter().zip(pi).map(|(a, b)| a * b).sum()).collect()
    }

    #[test]
    fn regressor_times_parameters_is_rnea() {
        let mut rng = Rng(7);
        for case in 0..120 {
            let model = random_model(&mut rng, 1 + case % 6, case % 2 == 0);
            let mut data = Data::new(&model);
            if case % 3 == 0 {
                let pose = Transform::new(rng.rot(), rng.vec3(1.0));
                data.base = BaseMotion::from_world(pose, rng.vec3(1.0), rng.vec3(1.0), rng.vec3(2.0), rng.vec3(3.0));
            }
            let nv = model.nv();
            let mut v = |s: f64| (0..nv).map(|_| rng.uniform(-s, s)).collect::<Vec<_>>();
            let (q, qd, qdd) = (v(3.0), v(2.0), v(5.0));
            let pi = inertial_parameters(&model);
            assert_eq!(pi.len(), PARAMS_PER_BODY * model.n_bodies());
            let tau_y = times(regressor(&model, &mut data, &q, &qd, &qdd).unwrap(), &pi);
            let tau = rnea(&model, &mut data, &q, &qd, &qdd).unwrap();
            let scale = 1.0 + tau.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            for (a, b) in tau_y.iter().zip(tau) {
                assert!((a - b).abs() < 1e-10 * scale, "case {case}: {tau_y:?} vs {tau:?}");
            }
        }
    }

    #[test]
    fn parameters_reproduce_the_spatial_inertia() {
        let mut rng = Rng(11);
        for _ in 0..20 {
            let (b, m) = (random_body(&mut rng), Motion::new(rng.vec3(2.0), rng.vec3(2.0)));
            let d = params_mul_motion(&body_parameters(&b), m) - b.mul_motion(m);
            assert!(d.ang.length() + d.lin.length() < 1e-12);
        }
    }

    #[test]
    fn pendulum_matches_the_analytic_torque() {
        let (m, l, g) = (1.7, 0.8, 9.81);
        let mut joint =
            Joint::new(JointKind::Revolute, MdhRow::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0).placement());
        joint.body = BodyInertia::point_mass(m, DVec3::new(l, 0.0, 0.0));
        let model = Model::new(vec![joint], DVec3::new(0.0, 0.0, -g), None, BodyInertia::ZERO).unwrap();
        let pi = inertial_parameters(&model);
        let expected_pi = [m, m * l, 0.0, 0.0, 0.0, 0.0, 0.0, m * l * l, 0.0, m * l * l];
        assert!(pi.iter().zip(expected_pi).all(|(a, b)| (a - b).abs() < 1e-12), "{pi:?}");
        let mut data = Data::new(&model);
        for (q, qd, qdd) in [(0.0, 0.0, 0.0), (0.4, -1.3, 2.1), (-2.0, 0.7, -0.5)] {
            let y = regressor(&model, &mut data, &[q], &[qd], &[qdd]).unwrap().to_vec();
            assert!((y[9] - qdd).abs() < 1e-12 && (y[1] - g * q.cos()).abs() < 1e-12, "{y:?}");
            let tau = times(&y, &pi)[0];
            assert!((tau - (m * l * l * qdd + m * g * l * q.cos())).abs() < 1e-12);
            assert!((tau - rnea(&model, &mut data, &[q], &[qd], &[qdd]).unwrap()[0]).abs() < 1e-12);
        }
    }

    #[test]
    fn wrong_sizes_are_errors() {
        let model = random_model(&mut Rng(3), 4, true);
        let mut data = Data::new(&model);
        let ok = vec![0.0; model.nv()];
        let long = vec![0.0; model.nv() + 1];
        let err = regressor(&model, &mut data, &ok, &long, &ok).unwrap_err();
        assert!(matches!(err, DynamicsError::SizeMismatch { what: "qd", .. }), "{err:?}");
        let other = random_model(&mut Rng(5), 5, false);
        let mut wrong = Data::new(&other);
        assert_eq!(regressor(&model, &mut wrong, &ok, &ok, &ok).unwrap_err(), DynamicsError::WrongData);
        assert!(regressor(&model, &mut data, &ok, &ok, &ok).is_ok());
    }
}
