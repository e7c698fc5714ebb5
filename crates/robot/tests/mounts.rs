//! Sensors on a robot whose base moves: every sensor feels the base.

use aaria_dynamics::glam::DVec3;
use aaria_dynamics::{BaseMotion, Data, Transform};
use aaria_robot::RobotDescription;
use aaria_robot::{Placement, default_mounts, ideal_readings};

const ROBOT: &str = r#"{"joints": [
    {"type": "revolute", "d": 0.1, "link": {"density": 2700, "width": 0.04, "height": 0.04, "radius": 0.02}},
    {"type": "revolute", "alpha": 1.2, "a": 0.4, "link": {"density": 2700, "width": 0.04, "height": 0.04, "radius": 0.02}}
], "tool": {"a": 0.3}}"#;

#[test]
fn a_translating_base_is_felt_by_every_sensor() {
    let robot = RobotDescription::from_json(ROBOT).unwrap();
    let model = robot.to_model().unwrap();
    let mounts = default_mounts(&robot, &Placement::Fractions(vec![0.1, 0.4, 0.6, 0.9]), 0.02, 7).unwrap();
    assert_eq!(mounts.len(), 8);
    let mut data = Data::new(&model);
    let state: [&[f64]; 3] = [&[0.3, -0.6], &[1.0, 0.5], &[0.2, -0.4]];
    let (mut rate0, mut force0) = (vec![0.0; 24], vec![0.0; 24]);
    ideal_readings(&model, &mut data, state, &mounts, &mut rate0, &mut force0).unwrap();
    let base_acc = DVec3::new(1.5, -2.0, 3.0);
    data.base = BaseMotion::from_world(Transform::IDENTITY, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, base_acc);
    let (mut rate1, mut force1) = (vec![0.0; 24], vec![0.0; 24]);
    ideal_readings(&model, &mut data, state, &mounts, &mut rate1, &mut force1).unwrap();
    assert_eq!(rate0, rate1, "a translating base does not turn the sensors");
    for (k, m) in mounts.iter().enumerate() {
        let world_r_sensor = data.world_m_body[m.body].rot * m.rotation;
        let expected = world_r_sensor.transpose() * base_acc;
        let got = DVec3::from_slice(&force1[3 * k..]) - DVec3::from_slice(&force0[3 * k..]);
        assert!((got - expected).length() < 1e-12, "sensor {k}: {got} vs {expected}");
    }
}

#[test]
fn a_rotating_base_turns_every_gyro() {
    let robot = RobotDescription::from_json(ROBOT).unwrap();
    let model = robot.to_model().unwrap();
    let mounts = default_mounts(&robot, &Placement::Distances(vec![0.05, 0.25]), 0.0, 0).unwrap();
    let mut data = Data::new(&model);
    let omega = DVec3::new(0.0, 0.4, 0.1);
    data.base = BaseMotion::from_world(Transform::IDENTITY, omega, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    let (mut rate, mut force) = (vec![0.0; 12], vec![0.0; 12]);
    ideal_readings(&model, &mut data, [&[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0]], &mounts, &mut rate, &mut force).unwrap();
    for (k, m) in mounts.iter().enumerate() {
        let world_r_sensor = data.world_m_body[m.body].rot * m.rotation;
        let got = world_r_sensor * DVec3::from_slice(&rate[3 * k..]);
        assert!((got - omega).length() < 1e-12, "sensor {k}: {got}");
    }
}
