//! URDF import round trip: every shipped env spec's robots, written as URDF by `to_urdf` and read
//! back by `from_urdf`, have the same mass matrix, inverse dynamics and tool pose at random states.

use aaria_dynamics::{Data, crba, forward_kinematics, rnea};
use aaria_robot::{from_urdf, sample_robot, to_urdf};

const SPECS: [&str; 3] = [
    include_str!("../../../envs/aaria-v0.json"),
    include_str!("../../../envs/aaria-excite-v0.json"),
    include_str!("../../../envs/thesis-swing.json"),
];

/// A deterministic stream of values in [-1.5, 1.5].
fn values(seed: u64, n: usize) -> Vec<f64> {
    (0..n).map(|k| ((seed as f64 * 12.9898 + k as f64 * 78.233).sin() * 43_758.545).fract() * 3.0).collect()
}

#[test]
fn exported_robots_read_back_with_the_same_dynamics() {
    let mut checked = 0;
    for spec in SPECS {
        for seed in 0..40 {
            let robot = sample_robot(spec, seed).expect("shipped spec");
            let model = robot.to_model().expect("valid");
            let back = from_urdf(&to_urdf(&model), None, Some("tool")).expect("its own URDF reads back");
            let again = back.to_model().expect("valid");
            assert_eq!(again.nv(), model.nv());
            let n = model.nv();
            let (q, qd, qdd) = (values(seed, n), values(seed + 100, n), values(seed + 200, n));
            let (mut d1, mut d2) = (Data::new(&model), Data::new(&again));
            let m1 = crba(&model, &mut d1, &q).unwrap().to_vec();
            let m2 = crba(&again, &mut d2, &q).unwrap().to_vec();
            let t1 = rnea(&model, &mut d1, &q, &qd, &qdd).unwrap().to_vec();
            let t2 = rnea(&again, &mut d2, &q, &qd, &qdd).unwrap().to_vec();
            for (a, b) in m1.iter().zip(&m2).chain(t1.iter().zip(&t2)) {
                assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "seed {seed}: {a} vs {b}");
            }
            forward_kinematics(&model, &mut d1, &q).unwrap();
            forward_kinematics(&again, &mut d2, &q).unwrap();
            let (p1, p2) = (d1.world_m_tool, d2.world_m_tool);
            assert!(
                (p1.trans - p2.trans).length() < 1e-9
                    && (p1.rot - p2.rot).to_cols_array().iter().all(|v| v.abs() < 1e-9)
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 120);
}
