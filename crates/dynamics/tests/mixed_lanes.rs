//! Robots of different structure in the lanes ([`LaneData::load_chain`], [`hybrid_lanes`]): each
//! lane equals the scalar hybrid dynamics of its own robot, and its bits do not depend on the
//! other lanes, the lane count or the padding of its chain.

mod common;

use aaria_dynamics::{Actuation, Data, JointKind, LANES, LaneData, Lanes, Model, Width, hybrid_dynamics, hybrid_lanes};
use common::Rng;

/// A random chain of 1-6 joints: revolute, prismatic or fixed (never the first), some of them
/// motion-controlled.
fn mixed_chain(seed: u64) -> Model {
    let mut rng = Rng(seed ^ 0x5eed);
    let n = 1 + (rng.next_u64() % 6) as usize;
    common::chain_with(n, seed, |i, j| {
        if i > 0 && rng.uniform(0.0, 1.0) < 0.15 {
            j.kind = JointKind::Fixed;
        }
        if rng.uniform(0.0, 1.0) < 0.25 {
            j.actuation = Actuation::Motion;
        }
    })
}

/// Body-row inputs of `model` at random: q, qd, u (zero past its bodies).
fn inputs(model: &Model, rows: usize, seed: u64) -> [Vec<f64>; 3] {
    let mut rng = Rng(seed);
    std::array::from_fn(|_| {
        (0..rows).map(|i| if i < model.n_bodies() { rng.uniform(-2.0, 2.0) } else { 0.0 }).collect()
    })
}

/// The scalar reference: hybrid dynamics with the body rows mapped to the model's dofs.
fn reference(model: &Model, x: &[Vec<f64>; 3]) -> Vec<f64> {
    let dof_rows: Vec<usize> = (0..model.n_bodies()).filter(|&i| model.dof_of(i).is_some()).collect();
    let pick = |v: &Vec<f64>| dof_rows.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let mut data = Data::new(model);
    hybrid_dynamics(model, &mut data, &pick(&x[0]), &pick(&x[1]), &pick(&x[2])).unwrap();
    let mut out = vec![0.0; x[0].len()];
    for (k, &i) in dof_rows.iter().enumerate() {
        out[i] = data.qdd[k];
    }
    out
}

fn run<const W: usize>(rows: usize, models: &[&Model; W], x: &[&[Vec<f64>; 3]; W]) -> Vec<[f64; W]>
where
    Lanes<W>: Width,
{
    let mut data = LaneData::<W>::for_chains(rows);
    for (l, m) in models.iter().enumerate() {
        data.load_chain(l, m, true).unwrap();
    }
    let lanes = |part: usize| -> Vec<[f64; W]> { (0..rows).map(|i| std::array::from_fn(|l| x[l][part][i])).collect() };
    let mut qdd = vec![[0.0; W]; rows];
    hybrid_lanes(&mut data, &lanes(0), &lanes(1), &lanes(2), &mut qdd).unwrap();
    qdd
}

#[test]
fn mixed_lanes_equal_the_scalar_hybrid_dynamics_of_each_robot() {
    let mut checked = 0;
    for seed in 0..200u64 {
        let models: Vec<Model> = (0..LANES as u64).map(|l| mixed_chain(seed * 10 + l)).collect();
        let x: Vec<[Vec<f64>; 3]> =
            models.iter().enumerate().map(|(l, m)| inputs(m, 6, seed * 31 + l as u64)).collect();
        let got = run::<LANES>(6, &std::array::from_fn(|l| &models[l]), &std::array::from_fn(|l| &x[l]));
        for (l, model) in models.iter().enumerate() {
            let want = reference(model, &x[l]);
            let scale = 1.0 + want.iter().map(|v| v.abs()).fold(0.0, f64::max);
            for i in 0..6 {
                assert!(
                    (got[i][l] - want[i]).abs() < 1e-10 * scale,
                    "seed {seed} lane {l} row {i}: {} vs {}",
                    got[i][l],
                    want[i]
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 800);
}

#[test]
fn a_lane_has_the_same_bits_alone_padded_or_among_others() {
    for seed in 0..100u64 {
        let models: Vec<Model> = (0..LANES as u64).map(|l| mixed_chain(seed * 10 + l)).collect();
        let x: Vec<[Vec<f64>; 3]> =
            models.iter().enumerate().map(|(l, m)| inputs(m, 8, seed * 31 + l as u64)).collect();
        let four = run::<LANES>(8, &std::array::from_fn(|l| &models[l]), &std::array::from_fn(|l| &x[l]));
        for (l, model) in models.iter().enumerate() {
            let alone = run::<1>(8, &[model], &[&x[l]]);
            let n = model.n_bodies();
            let short: [Vec<f64>; 3] = std::array::from_fn(|p| x[l][p][..n].to_vec());
            let tight = run::<1>(n, &[model], &[&short]);
            for i in 0..8 {
                assert_eq!(four[i][l].to_bits(), alone[i][0].to_bits(), "seed {seed} lane {l} row {i}: W = 4 vs 1");
                if i < n {
                    assert_eq!(alone[i][0].to_bits(), tight[i][0].to_bits(), "seed {seed} lane {l} row {i}: padding");
                }
            }
        }
    }
}

/// A sweep at the positions of the one before reuses its placements and articulated inertias:
/// the same bits as a work space that never swept, for other velocities and efforts; a lane
/// loaded with another robot, or the same robot in another role, is factorised afresh.
#[test]
fn a_sweep_at_the_last_positions_has_the_bits_of_a_fresh_one() {
    let rows = 6;
    let lanes = |x: &[[Vec<f64>; 3]], part: usize| -> Vec<[f64; LANES]> {
        (0..rows).map(|i| std::array::from_fn(|l| x[l][part][i])).collect()
    };
    let sweep = |data: &mut LaneData<LANES>, x: &[[Vec<f64>; 3]]| -> Vec<u64> {
        let mut qdd = vec![[0.0; LANES]; rows];
        hybrid_lanes(data, &lanes(x, 0), &lanes(x, 1), &lanes(x, 2), &mut qdd).unwrap();
        qdd.iter().flatten().map(|v| v.to_bits()).collect()
    };
    let fresh = |models: &[Model], hybrid: bool, x: &[[Vec<f64>; 3]]| {
        let mut data = LaneData::<LANES>::for_chains(rows);
        for (l, m) in models.iter().enumerate() {
            data.load_chain(l, m, hybrid).unwrap();
        }
        sweep(&mut data, x)
    };
    for seed in 0..50u64 {
        let models: Vec<Model> = (0..LANES as u64).map(|l| mixed_chain(seed * 10 + l)).collect();
        let x: Vec<[Vec<f64>; 3]> = (0..LANES).map(|l| inputs(&models[l], rows, seed * 31 + l as u64)).collect();
        // The same positions, other velocities and efforts.
        let y: Vec<[Vec<f64>; 3]> = (0..LANES)
            .map(|l| {
                let [_, qd, u] = inputs(&models[l], rows, seed * 77 + l as u64);
                [x[l][0].clone(), qd, u]
            })
            .collect();
        let mut data = LaneData::<LANES>::for_chains(rows);
        for (l, m) in models.iter().enumerate() {
            data.load_chain(l, m, true).unwrap();
        }
        sweep(&mut data, &x);
        assert_eq!(sweep(&mut data, &y), fresh(&models, true, &y), "seed {seed}: reused");
        data.load_chain(2, &models[2], false).unwrap();
        let mut roles = models.clone();
        let want = {
            let mut d = LaneData::<LANES>::for_chains(rows);
            for (l, m) in roles.iter().enumerate() {
                d.load_chain(l, m, l != 2).unwrap();
            }
            sweep(&mut d, &y)
        };
        assert_eq!(sweep(&mut data, &y), want, "seed {seed}: a lane in another role");
        roles[1] = mixed_chain(seed * 10 + 9);
        data.load_chain(1, &roles[1], true).unwrap();
        data.load_chain(2, &roles[2], true).unwrap();
        assert_eq!(sweep(&mut data, &y), fresh(&roles, true, &y), "seed {seed}: another robot");
    }
}

#[test]
fn chains_that_do_not_fit_are_refused() {
    let long = common::chain(7, 1);
    let mut data = LaneData::<LANES>::for_chains(6);
    assert!(data.load_chain(0, &long, false).is_err());
    assert!(data.load_chain(LANES, &common::chain(2, 1), false).is_err());
    let tree = common::chain_with(3, 2, |i, j| {
        if i == 2 {
            j.parent = Some(0);
        }
    });
    assert!(data.load_chain(0, &tree, false).is_err());
}
