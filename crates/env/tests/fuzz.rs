//! Property-based fuzzing of the spec and robot parsers: arbitrary text, arbitrary JSON
//! and the shipped specs and a sampled robot with one to three fields replaced, deleted or added.
//! The properties: nothing panics; every refusal is a `SpecError` naming a field path; a spec the
//! checks accept builds a batch that resets and steps (or fails with a typed error).

use aaria_env::{Batch, BatchError, check_env_spec};
use aaria_robot::{ImuConfig, RobotDescription, Setup, SpecError, SpecFile, sample_robot};
use proptest::prelude::*;
use serde_json::{Map, Value, json};

/// The shipped specs, as users get them.
const SPECS: [&str; 5] = [
    include_str!("../../../python/aaria/specs/aaria-v0.json"),
    include_str!("../../../python/aaria/specs/aaria-v1.json"),
    include_str!("../../../python/aaria/specs/aaria-reach-v0.json"),
    include_str!("../../../python/aaria/specs/aaria-excite-v0.json"),
    include_str!("../../../python/aaria/specs/thesis-swing.json"),
];

/// Numbers a careless or hostile user writes, JSON-representable (JSON has no NaN).
fn numbers() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<f64>().prop_map(|x| serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)),
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        prop::sample::select(vec![0.0, -0.0, 1e-300, 1e308, -1e308, 1e15, 0.5, 1.0, 6.0, 7.0, 1e6])
            .prop_map(|x| json!(x)),
    ]
}

/// Any JSON value, small.
fn values() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        numbers(),
        "[a-z_]{0,8}".prop_map(Value::String)
    ];
    leaf.prop_recursive(3, 12, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::vec(("[a-z_. \\[\"]{0,8}", inner.clone()), 0..4)
                .prop_map(|kv| Value::Object(kv.into_iter().collect::<Map<_, _>>())),
            (numbers(), numbers()).prop_map(|(a, b)| json!({"uniform": [a, b]})),
            prop::collection::vec(inner, 0..3).prop_map(|c| json!({"choice": c})),
        ]
    })
}

/// Every JSON pointer into `doc` but the root.
fn pointers(doc: &Value, prefix: &str, out: &mut Vec<String>) {
    match doc {
        Value::Object(map) => map.iter().for_each(|(k, v)| {
            let p = format!("{prefix}/{}", k.replace('~', "~0").replace('/', "~1"));
            out.push(p.clone());
            pointers(v, &p, out);
        }),
        Value::Array(items) => items.iter().enumerate().for_each(|(i, v)| {
            let p = format!("{prefix}/{i}");
            out.push(p.clone());
            pointers(v, &p, out);
        }),
        _ => {}
    }
}

/// One edit of a document: at the `pick`-th pointer (modulo their count), `op` 0–1 replaces
/// the value by `value`, 2 deletes it, 3 adds `value` beside it under `key`.
type Edit = (usize, u8, Value, String);

fn apply(doc: &mut Value, (pick, op, value, key): Edit) {
    let mut all = Vec::new();
    pointers(doc, "", &mut all);
    let Some(pointer) = all.get(pick % all.len().max(1)).cloned() else { return };
    let (parent, last) = pointer.rsplit_once('/').expect("a pointer has a slash");
    let Some(parent) = doc.pointer_mut(parent) else { return };
    match (parent, op % 4) {
        (Value::Object(map), 2) => {
            map.remove(&last.replace("~1", "/").replace("~0", "~"));
        }
        (Value::Array(items), 2) => {
            items.remove(last.parse::<usize>().expect("an index"));
        }
        (Value::Object(map), 3) => {
            map.insert(key, value);
        }
        (Value::Array(items), 3) => items.push(value),
        (parent, _) => {
            let target = if last.is_empty() { Some(parent) } else { parent.pointer_mut(&format!("/{last}")) };
            if let Some(slot) = target {
                *slot = value;
            }
        }
    }
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    prop::collection::vec((any::<usize>(), any::<u8>(), values(), "[a-z_. \\[\"]{0,8}"), 1..4)
}

fn mutated(text: &str, edits: Vec<Edit>) -> String {
    let mut doc: Value = serde_json::from_str(text).expect("a shipped document is JSON");
    edits.into_iter().for_each(|e| apply(&mut doc, e));
    doc.to_string()
}

/// A refused input names where: a non-empty field path.
fn names_a_path<T>(result: Result<T, SpecError>) -> Result<(), TestCaseError> {
    if let Err(e) = result {
        prop_assert!(!e.path().is_empty(), "a refusal without a path: {e}");
    }
    Ok(())
}

/// Every parser a spec file goes through; an accepted spec builds a batch that resets and steps.
fn check_whole_spec(text: &str) -> Result<(), TestCaseError> {
    let file = match SpecFile::parse(text) {
        Ok(file) => file,
        Err(e) => return names_a_path(Err::<(), _>(e)),
    };
    names_a_path(Setup::from_file(&file))?;
    names_a_path(ImuConfig::from_file(&file))?;
    if check_env_spec(&file).is_err() {
        return names_a_path(check_env_spec(&file));
    }
    match Batch::new(text, 1, 0) {
        Ok(mut batch) => {
            let zeros = vec![0.0_f32; batch.action_dim()];
            batch.reset(0, 1).map_err(|e| TestCaseError::fail(format!("reset of an accepted spec: {e}")))?;
            let _ = batch.step(&zeros, None);
        }
        Err(BatchError::Spec(e)) => prop_assert!(!e.path().is_empty(), "{e}"),
        Err(_) => {}
    }
    Ok(())
}

/// A robot drawn from the default spec, as concrete robot JSON.
fn sampled_robot() -> String {
    let spec: Value = serde_json::from_str(SPECS[0]).expect("json");
    sample_robot(&spec["robot"].to_string(), 3).expect("the default spec samples").to_json()
}

proptest! {
    // 256 cases each (proptest's default); PROPTEST_CASES=5000 for a campaign.
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_is_refused_with_a_path(text in ".{0,200}") {
        names_a_path(RobotDescription::from_json(&text))?;
        names_a_path(sample_robot(&text, 0))?;
        names_a_path(SpecFile::parse(&text))?;
    }

    #[test]
    fn arbitrary_json_is_refused_with_a_path_or_works(doc in values(), seed in any::<u64>()) {
        let text = doc.to_string();
        names_a_path(RobotDescription::from_json(&text))?;
        names_a_path(sample_robot(&text, seed))?;
        check_whole_spec(&text)?;
    }

    #[test]
    fn a_mutated_robot_is_refused_with_a_path_or_builds(edits in edits()) {
        let text = mutated(&sampled_robot(), edits);
        if let Ok(robot) = RobotDescription::from_json(&text) {
            names_a_path(robot.to_model())?;
        } else {
            names_a_path(RobotDescription::from_json(&text))?;
        }
    }

    #[test]
    fn a_mutated_robot_spec_is_refused_with_a_path_or_samples(which in 0..SPECS.len(), edits in edits(), seed in any::<u64>()) {
        let spec: Value = serde_json::from_str(SPECS[which]).expect("json");
        let text = mutated(&spec["robot"].to_string(), edits);
        names_a_path(sample_robot(&text, seed))?;
    }

    #[test]
    fn a_mutated_spec_file_is_refused_with_a_path_or_steps(which in 0..SPECS.len(), edits in edits()) {
        check_whole_spec(&mutated(SPECS[which], edits))?;
    }
}
