//! Input a hostile or careless user writes: every case is an error naming the field, never a
//! panic, an abort or a silently accepted mistake.

use aaria_robot::{RobotDescription, Setup, SpecError, SpecFile, from_json_text, sample_robot};

const ROBOT: &str = r#"{"joints": [{"type": "revolute", "a": 0.5, "mass": 1.0,
    "inertia": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]}]}"#;

fn with_a(a: &str) -> String {
    ROBOT.replace("\"a\": 0.5", &format!("\"a\": {a}"))
}

fn caught<T>(f: impl FnOnce() -> Result<T, SpecError> + std::panic::UnwindSafe) -> SpecError {
    match std::panic::catch_unwind(f) {
        Ok(Ok(_)) => panic!("accepted"),
        Ok(Err(e)) => e,
        Err(_) => panic!("panicked instead of an error"),
    }
}

#[test]
fn ranges_too_wide_to_sample_are_errors() {
    for range in [r#"{"uniform": [-1e308, 1e308]}"#, r#"{"uniform": [-1e308, 1e308], "resolution": 1e300}"#] {
        let e = caught(|| sample_robot(&with_a(range), 0));
        assert_eq!(e.path(), "joints[0].a.uniform", "{e}");
    }
    let e = caught(|| sample_robot(&with_a(r#"{"int": [0, 1e300]}"#), 0));
    assert!(e.path().ends_with("int") && e.to_string().contains("2^53"), "{e}");
    assert!(sample_robot(&with_a(r#"{"uniform": [0.1, 0.9]}"#), 0).is_ok());
}

#[test]
fn text_after_the_json_value_is_an_error() {
    for text in [format!("{ROBOT} trailing"), format!("{ROBOT}}}"), format!("{ROBOT} {{}}")] {
        let e = caught(|| RobotDescription::from_json(&text));
        assert_eq!(e.path(), ".", "{e}");
        let e = caught(|| sample_robot(&text, 0));
        assert_eq!(e.path(), ".", "{e}");
    }
    assert!(RobotDescription::from_json(&format!("{ROBOT} \n ")).is_ok(), "whitespace after it is fine");
    assert!(from_json_text::<serde_json::Value>("[1, 2] 3").is_err());
    let spec = r#"{"robot": {"joints": []}} x"#;
    assert_eq!(caught(|| SpecFile::parse(spec)).path(), ".");
}

#[test]
fn an_episode_too_long_to_hold_is_an_error() {
    let spec = r#"{"simulation": {"dt": 0.001, "substeps": 1, "duration": 1e9}}"#;
    let e = caught(|| Setup::from_spec(spec));
    assert_eq!(e.path(), "simulation.duration", "{e}");
    assert!(Setup::from_spec(r#"{"simulation": {"dt": 0.001, "substeps": 1, "duration": 100}}"#).is_ok());
}

#[test]
fn a_spec_file_that_is_not_an_object_names_the_document() {
    for text in ["[1, 2]", "3", "", "\"text\""] {
        assert_eq!(caught(|| SpecFile::parse(text)).path(), ".", "{text:?}");
    }
}

#[test]
fn a_link_that_moves_next_to_nothing_is_refused() {
    let two = |d: &str| {
        format!(
            r#"{{"joints": [{{"type": "revolute", "a": 0.5, "mass": 1.0, "inertia": [[0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]]}},
            {{"type": "revolute", "a": 0.3, "link": {{"density": 2700, "width": 0.04, "height": 0.04, "radius": 0.02}}}}],
            "tool": {{"a": {d}}}}}"#
        )
    };
    let robot = RobotDescription::from_json(&two("0.3")).unwrap();
    if let Err(e) = robot.to_model() {
        panic!("a normal link is fine: {e}");
    }
    let tiny = RobotDescription::from_json(&two("1e-300")).unwrap();
    let e = caught(|| tiny.to_model());
    assert_eq!(e.path(), "joints[1]", "{e}");
}

#[test]
fn every_path_is_non_empty_whatever_the_keys() {
    for (text, path) in
        [(r#"{"": 1}"#, r#"[""]"#), (r#"{"a.b": 1}"#, r#"["a.b"]"#), (r#"{"joints": [{"": 1}]}"#, r#"joints[0][""]"#)]
    {
        let e = caught(|| RobotDescription::from_json(text));
        assert_eq!(e.path(), path, "{e}");
        let e = caught(|| sample_robot(text, 0));
        assert_eq!(e.path(), path, "{e}");
    }
}
