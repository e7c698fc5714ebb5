//! Specs that name a real arm — a shipped preset, a URDF file — read in Rust as the Python front
//! reads them, and the overrides a user gives beside a spec.

use aaria_robot::{
    RobotSpec, SpecFile, SpecOverrides, from_urdf, preset_names, preset_robot, preset_text, resolve_spec, to_urdf,
};
use serde_json::{Value, json};

/// A whole spec around `robot`, with two IMUs at distances from each joint.
fn spec_with(robot: Value) -> String {
    json!({"name": "t", "robot": robot, "imu": {"preset": "ideal", "placement": "distances", "values": [0.05, 0.1]},
           "observation": {"parts": ["q", "qd"], "history": 2}})
    .to_string()
}

#[test]
fn a_spec_naming_a_preset_draws_that_arm() {
    let file = SpecFile::parse(&spec_with(json!({"preset": "ur5"}))).unwrap();
    let drawn = RobotSpec::from_file(&file).unwrap().sample(3).unwrap();
    assert_eq!(drawn, preset_robot("ur5").unwrap(), "no randomise: the nominal arm itself");
    let spread = SpecFile::parse(&spec_with(json!({"preset": "ur5", "randomise": {"mass": 0.2}}))).unwrap();
    let drawn = RobotSpec::from_file(&spread).unwrap().sample(3).unwrap();
    assert_eq!(drawn.joints.len(), 6);
    assert_ne!(drawn, preset_robot("ur5").unwrap(), "randomise spreads the masses");
}

#[test]
fn presets_are_the_shipped_files() {
    assert_eq!(preset_names(), ["panda", "puma560", "ur5"]);
    for name in preset_names() {
        let file: Value = serde_json::from_str(preset_text(name).unwrap()).unwrap();
        assert_eq!(file["name"], name);
        assert!(file["description"].as_str().unwrap().len() > 200);
        assert_eq!(preset_robot(name).unwrap().joints.len(), file["robot"]["joints"].as_array().unwrap().len());
    }
    let e = preset_text("pandas").unwrap_err();
    assert_eq!(e.path(), "robot");
    assert!(e.to_string().contains("unknown preset 'pandas'"), "{e}");
}

#[test]
fn a_robot_section_names_one_source() {
    let nominal = serde_json::from_str::<Value>(&preset_robot("puma560").unwrap().to_json()).unwrap();
    let e = SpecFile::parse(&spec_with(json!({"preset": "ur5", "nominal": nominal}))).unwrap_err();
    assert_eq!(e.path(), "robot");
    assert!(e.to_string().contains("give one of preset, urdf and nominal"), "{e}");
    let e = SpecFile::parse(&spec_with(json!({"preset": 5}))).unwrap_err();
    assert_eq!(e.path(), "robot.preset");
}

#[test]
fn a_relative_urdf_path_is_relative_to_the_spec_file() {
    let folder = std::env::temp_dir().join(format!("aaria-resolve-{}", std::process::id()));
    std::fs::create_dir_all(&folder).unwrap();
    let urdf = to_urdf(&preset_robot("puma560").unwrap().to_model().unwrap());
    std::fs::write(folder.join("arm.urdf"), &urdf).unwrap();
    std::fs::write(folder.join("spec.json"), spec_with(json!({"urdf": "arm.urdf"}))).unwrap();
    let file = SpecFile::open(&folder.join("spec.json"));
    let missing = SpecFile::parse(&spec_with(json!({"urdf": "no-such-arm.urdf"}))).unwrap_err();
    std::fs::remove_dir_all(&folder).unwrap();
    let drawn = RobotSpec::from_file(&file.unwrap()).unwrap().sample(0).unwrap();
    assert_eq!(drawn, from_urdf(&urdf, None, None).unwrap());
    assert_eq!(missing.path(), "urdf");
    assert!(missing.to_string().contains("cannot read"), "{missing}");
}

#[test]
fn a_spec_with_nothing_to_resolve_is_its_own_text() {
    let text = spec_with(json!({"joints": [{"type": "revolute", "a": 0.3}]}));
    assert_eq!(resolve_spec(&text, None, &SpecOverrides::default()).unwrap(), text);
    assert_eq!(resolve_spec("not json", None, &SpecOverrides::default()).unwrap(), "not json");
}

#[test]
fn a_real_arm_given_beside_a_spec_moves_its_imus_to_fractions() {
    let text = spec_with(json!({"joints": [{"type": "revolute", "a": 0.3}]}));
    let robot = SpecOverrides { robot: Some(json!("panda")), ..Default::default() };
    let resolved: Value = serde_json::from_str(&resolve_spec(&text, None, &robot).unwrap()).unwrap();
    assert_eq!(resolved["imu"]["placement"], "fractions");
    assert_eq!(resolved["imu"]["values"], json!([1.0 / 3.0, 2.0 / 3.0]));
    assert_eq!(resolved["robot"]["nominal"]["joints"].as_array().unwrap().len(), 7);
    let parts = SpecOverrides { observation: Some(json!(["q", "effort"])), ..Default::default() };
    let resolved: Value = serde_json::from_str(&resolve_spec(&text, None, &parts).unwrap()).unwrap();
    assert_eq!(resolved["observation"], json!({"parts": ["q", "effort"], "history": 2}), "history stays");
    assert_eq!(resolved["imu"]["placement"], "distances", "the spec's own robot keeps its placement");
}
