//! Randomised robot specs: a robot description in which any value may be a distribution.
//!
//! A distribution is an object with exactly one of these keys:
//! - `{"uniform": [lo, hi]}` or `{"uniform": [lo, hi], "resolution": r}` — uniform over
//!   `[lo, hi]`; with a resolution, uniform over the grid `lo, lo + r, …` (the thesis's draw);
//! - `{"int": [lo, hi]}` — an integer uniform in `lo..=hi`;
//! - `{"choice": [v0, v1, …]}` — one of the values (any JSON, distributions allowed inside).
//!
//! Joints whose sampled `type` is `"none"` are removed, which shortens the chain (the thesis's
//! empty joint type). Every draw comes from the `structure` stream of the seed, in document order,
//! so a spec and a seed always give the same robot.

use crate::description::RobotDescription;
use crate::error::{SpecError, field_path};
use crate::nominal::Nominal;
use rand::RngExt;
use rand_pcg::Pcg64;
use serde_json::{Map, Value};

/// Named random streams of one seed: each draws independently of the others.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Stream {
    /// The robot's structure: DH table, joint types, masses.
    Structure,
    /// Initial state of an episode.
    InitialState,
    /// Excitation signals.
    Excitation,
    /// Sensor noise.
    Noise,
    /// Task draws (targets).
    Task,
    /// The excitation task's validation states and effort measurement noise.
    Estimation,
}

impl Stream {
    /// The generator of this stream for `seed`.
    pub fn rng(self, seed: u64) -> Pcg64 {
        let stream = match self {
            Stream::Structure => 1,
            Stream::InitialState => 2,
            Stream::Excitation => 3,
            Stream::Noise => 4,
            Stream::Task => 5,
            Stream::Estimation => 6,
        };
        // Spread the seed over the 128-bit state so nearby seeds start far apart.
        let state = u128::from(seed).wrapping_mul(0x2360_ED05_1FC6_5DA4_4385_DF64_9FCC_F645) ^ 0x5851_F42D_4C95_7F2D;
        Pcg64::new(state, stream)
    }
}

/// Draws a concrete robot from a spec (JSON text) with `seed`: either a robot spec, or a whole
/// spec file whose `robot` field is one (errors then name paths under `robot.`). Parses the text
/// each call; [`RobotSpec`] parses once for many draws.
pub fn sample_robot(spec: &str, seed: u64) -> Result<RobotDescription, SpecError> {
    RobotSpec::parse(spec)?.sample(seed)
}

/// A robot spec read once — a robot spec, or the `robot` field of a whole spec file — from which
/// concrete robots are drawn by seed without reading the text again.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotSpec {
    value: Value,
    /// `"robot"` when read from a whole spec file (errors then name paths under it), else `""`.
    prefix: &'static str,
    /// The nominal robot and its spreads, when the robot is randomised around one.
    nominal: Option<Nominal>,
}

impl RobotSpec {
    /// Reads a robot spec or a whole spec file (JSON text; a whole spec's sections are checked).
    pub fn parse(spec: &str) -> Result<Self, SpecError> {
        let value: Value =
            serde_json::from_str(spec).map_err(|e| SpecError::Parse { path: ".".into(), message: e.to_string() })?;
        if value.get("robot").is_some() {
            return Self::from_file(&crate::SpecFile::from_document(value, spec)?);
        }
        Self::new(value, "")
    }

    fn new(value: Value, prefix: &'static str) -> Result<Self, SpecError> {
        let nominal = Nominal::parse(&value, prefix)?;
        Ok(Self { value, prefix, nominal })
    }

    /// The `robot` section of a parsed spec file (errors name paths under `robot.`), or the
    /// whole file when it has none (a robot spec).
    pub fn from_file(file: &crate::SpecFile) -> Result<Self, SpecError> {
        match file.section("robot") {
            Some(robot) => Self::new(robot.clone(), "robot"),
            None => Self::new(file.document().clone(), ""),
        }
    }

    /// The nominal robot, when the spec randomises around one (`{"nominal": ..., "randomise":
    /// ...}`).
    pub fn nominal(&self) -> Option<&RobotDescription> {
        self.nominal.as_ref().map(Nominal::robot)
    }

    /// The most joint rows a robot drawn from this spec has: the rows of the nominal robot, or
    /// the length of the `joints` list (the longest alternative when the list is a `choice`;
    /// rows of type `none` count, as they may be drawn as joints).
    pub fn max_rows(&self) -> usize {
        match &self.nominal {
            Some(nominal) => nominal.robot().joints.len(),
            None => rows_bound(self.value.get("joints")),
        }
    }

    /// Joint slots of the padded layouts (observation parts, actions, IMU slots) of this spec:
    /// its [`max_rows`](Self::max_rows), at least [`crate::MIN_JOINT_SLOTS`]; an error past
    /// [`crate::MAX_DOF`] (naming `robot.joints`).
    pub fn joint_slots(&self) -> Result<usize, SpecError> {
        let rows = self.max_rows();
        if rows > crate::MAX_DOF {
            let path = if self.prefix.is_empty() { "joints".to_string() } else { format!("{}.joints", self.prefix) };
            let message = format!("at most {} joint rows (this spec has {rows})", crate::MAX_DOF);
            return Err(SpecError::invalid(path, message));
        }
        Ok(rows.max(crate::MIN_JOINT_SLOTS))
    }

    /// The concrete robot of `seed` (its structure stream), validated.
    pub fn sample(&self, seed: u64) -> Result<RobotDescription, SpecError> {
        let prefix = self.prefix;
        let mut rng = Stream::Structure.rng(seed);
        if let Some(nominal) = &self.nominal {
            return Self::sample_around(nominal, &mut rng, prefix);
        }
        let mut sampled = sample_value(&self.value, prefix, &mut rng)?;
        let under = |e: SpecError| if prefix.is_empty() { e } else { e.within(prefix) };
        drop_empty_joints(&mut sampled).map_err(under)?;
        let robot: RobotDescription =
            serde_path_to_error::deserialize(sampled).map_err(|e| under(SpecError::from(e)))?;
        robot.to_model().map_err(under)?;
        Ok(robot)
    }
}

impl RobotSpec {
    /// One robot drawn around `nominal`: its joints perturbed, then its payload drawn.
    fn sample_around(nominal: &Nominal, rng: &mut Pcg64, prefix: &str) -> Result<RobotDescription, SpecError> {
        let under = |e: SpecError| if prefix.is_empty() { e } else { e.within(prefix) };
        let mut robot = nominal.perturbed(rng);
        if let Some(payload) = nominal.payload() {
            let path = "randomise.payload";
            let drawn = sample_value(payload, path, rng).map_err(under)?;
            robot.payload = Some(crate::error::from_json_text(&drawn.to_string()).map_err(|e| under(e.within(path)))?);
        }
        robot.to_model().map_err(|e| under(Self::drawn_field(e)))?;
        Ok(robot)
    }

    /// An error of a robot drawn around a nominal one, moved to the spec field that made it: the
    /// payload's to `randomise.payload`, a joint's to `nominal.joints[i]` (its spreads perturb it).
    fn drawn_field(e: SpecError) -> SpecError {
        let section = if e.path().starts_with("payload") { "randomise" } else { "nominal" };
        e.within(section)
    }
}

/// The most rows a `joints` value can draw: a list's length, the longest alternative of a
/// `choice`, 0 for anything else.
fn rows_bound(joints: Option<&Value>) -> usize {
    match joints {
        Some(Value::Array(rows)) => rows.len(),
        Some(Value::Object(map)) => map
            .get("choice")
            .and_then(Value::as_array)
            .map_or(0, |alternatives| alternatives.iter().map(|a| rows_bound(Some(a))).max().unwrap_or(0)),
        _ => 0,
    }
}

/// Checks every alternative of every `choice` in a spec (a whole spec or a robot spec, JSON
/// text) at both ends of its ranges: each alternative (and the spec as written) is drawn with
/// the choices that hold it fixed to it and every `uniform` and `int` at its low end, then at
/// its high end, so a range that reaches a non-physical value (a negative density) or a mistake
/// in an alternative that a draw rarely picks is found before the first episode, not in the
/// middle of a dataset. Errors say which alternative and which end were drawn.
pub fn check_choices(spec: &str) -> Result<(), SpecError> {
    let value: Value =
        serde_json::from_str(spec).map_err(|e| SpecError::Parse { path: ".".into(), message: e.to_string() })?;
    check_choices_of(&value)
}

/// [`check_choices`] of a parsed spec (a whole spec file's tree, or a robot spec).
pub fn check_choices_of(value: &Value) -> Result<(), SpecError> {
    let mut alternatives = vec![Vec::new()];
    collect_choices(value, String::new(), &[], &mut alternatives);
    for fixed in alternatives {
        let mut variant = value.clone();
        for (pointer, i) in &fixed {
            if let Some(node) = variant.pointer_mut(pointer) {
                *node = node["choice"][*i].clone();
            }
        }
        let drawn = |ends: &str| match fixed.last() {
            Some((pointer, i)) => format!("{ends}the choice at {pointer} drawn as its alternative {i}"),
            None => ends.trim_end_matches(", ").to_string(),
        };
        // As written first (a malformed distribution is named as such), then at both ends.
        for (end, ends) in
            [(None, ""), (Some(0), "every range at its low end, "), (Some(1), "every range at its high end, ")]
        {
            let text = end.map_or_else(|| variant.to_string(), |end| at_end(&variant, end).to_string());
            sample_robot(&text, 0).map_err(|e| {
                let context = drawn(ends);
                if context.is_empty() {
                    return e; // the spec as written: its own error
                }
                SpecError::Invalid { path: e.path().to_string(), message: format!("{} ({context})", message_of(&e)) }
            })?;
        }
    }
    Ok(())
}

/// `v` with every `uniform` and `int` range replaced by its low (`end` 0) or high (1) end;
/// choices are left to the draw.
fn at_end(v: &Value, end: usize) -> Value {
    match v {
        Value::Object(map) if !map.contains_key("choice") && is_distribution(map) => {
            let range = map.get("uniform").or_else(|| map.get("int")).and_then(Value::as_array);
            match range.and_then(|r| r.get(end)) {
                Some(x) => x.clone(),
                None => v.clone(), // malformed: the draw's own check names it
            }
        }
        Value::Object(map) => Value::Object(map.iter().map(|(k, x)| (k.clone(), at_end(x, end))).collect()),
        Value::Array(items) => Value::Array(items.iter().map(|x| at_end(x, end)).collect()),
        other => other.clone(),
    }
}

fn message_of(e: &SpecError) -> &str {
    match e {
        SpecError::Parse { message, .. } | SpecError::Invalid { message, .. } => message,
    }
}

/// Appends to `out`, for every alternative of every `choice` under `v` (at JSON pointer `at` of
/// the document once the choices of `fixed` are resolved), the list of choices to fix to reach it.
fn collect_choices(v: &Value, at: String, fixed: &[(String, usize)], out: &mut Vec<Vec<(String, usize)>>) {
    match v {
        Value::Object(map) if is_distribution(map) => {
            for (i, alternative) in map.get("choice").and_then(Value::as_array).into_iter().flatten().enumerate() {
                let mut path = fixed.to_vec();
                path.push((at.clone(), i));
                collect_choices(alternative, at.clone(), &path, out);
                out.push(path);
            }
        }
        Value::Object(map) => {
            for (k, x) in map {
                collect_choices(x, format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")), fixed, out);
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                collect_choices(x, format!("{at}/{i}"), fixed, out);
            }
        }
        _ => {}
    }
}

/// One value of a spec drawn with `rng`: a distribution object (`{"uniform": [lo, hi]}`, ...) is
/// sampled, objects and arrays recursively, anything else kept; errors name `path`.
pub fn sample_value(v: &Value, path: &str, rng: &mut Pcg64) -> Result<Value, SpecError> {
    sample_at(v, &At::Root(path), rng)
}

/// Where a value sits in the spec: its path is written only when an error names it (a draw
/// visits every field, and formatting each path was a third of the draw's time).
#[derive(Clone, Copy)]
enum At<'a> {
    Root(&'a str),
    Key(&'a At<'a>, &'a str),
    Index(&'a At<'a>, usize),
}

impl At<'_> {
    fn path(&self) -> String {
        match self {
            At::Root(path) => path.to_string(),
            At::Key(parent, key) => field_path(&parent.path(), key),
            At::Index(parent, i) => format!("{}[{i}]", parent.path()),
        }
    }

    /// The path of field `key` under this value.
    fn field(&self, key: &str) -> String {
        field_path(&self.path(), key)
    }
}

fn sample_at(v: &Value, at: &At<'_>, rng: &mut Pcg64) -> Result<Value, SpecError> {
    match v {
        Value::Object(map) if is_distribution(map) => sample_distribution(map, at, rng),
        Value::Object(map) => {
            let mut out = Map::new();
            for (k, x) in map {
                out.insert(k.clone(), sample_at(x, &At::Key(at, k), rng)?);
            }
            Ok(Value::Object(out))
        }
        Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(i, x)| sample_at(x, &At::Index(at, i), rng))
            .collect::<Result<Vec<_>, _>>()
            .map(Value::Array),
        other => Ok(other.clone()),
    }
}

fn is_distribution(map: &Map<String, Value>) -> bool {
    ["uniform", "int", "choice"].iter().any(|k| map.contains_key(*k))
}

/// The largest integer every `f64` below it represents exactly (2^53): the bound of `int` draws.
const MAX_EXACT_INT: f64 = 9_007_199_254_740_992.0;

fn pair(map: &Map<String, Value>, key: &str, at: &At<'_>) -> Result<(f64, f64), SpecError> {
    let p = || at.field(key);
    let arr = map.get(key).and_then(Value::as_array).ok_or_else(|| SpecError::invalid(p(), "must be [lo, hi]"))?;
    match arr.as_slice() {
        [a, b] => match (a.as_f64(), b.as_f64()) {
            // A finite width too: a range as wide as [-1e308, 1e308] cannot be sampled.
            (Some(lo), Some(hi)) if lo <= hi && (hi - lo).is_finite() => Ok((lo, hi)),
            _ => Err(SpecError::invalid(p(), "must be two finite numbers with lo <= hi and a finite width hi - lo")),
        },
        _ => Err(SpecError::invalid(p(), "must be [lo, hi]")),
    }
}

fn sample_distribution(map: &Map<String, Value>, at: &At<'_>, rng: &mut Pcg64) -> Result<Value, SpecError> {
    let allowed = ["uniform", "resolution", "int", "choice"];
    if let Some(k) = map.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(SpecError::unknown_field(&at.path(), k, &allowed));
    }
    if map.len() > 1 && !(map.len() == 2 && map.contains_key("uniform") && map.contains_key("resolution")) {
        return Err(SpecError::invalid(
            at.path(),
            "a distribution has one of uniform (with optional resolution), int, choice",
        ));
    }
    if map.contains_key("uniform") {
        let (lo, hi) = pair(map, "uniform", at)?;
        let x = match map.get("resolution") {
            None => rng.random_range(lo..=hi),
            Some(r) => {
                let r = r
                    .as_f64()
                    .filter(|r| r.is_finite() && *r > 0.0)
                    .ok_or_else(|| SpecError::invalid(at.field("resolution"), "must be a number > 0"))?;
                let steps = ((hi - lo) / r + 1e-9).floor() as u64;
                lo + r * rng.random_range(0..=steps) as f64
            }
        };
        return Ok(Value::from(x));
    }
    if map.contains_key("int") {
        let (lo, hi) = pair(map, "int", at)?;
        if lo.fract() != 0.0 || hi.fract() != 0.0 {
            return Err(SpecError::invalid(at.field("int"), "bounds must be integers"));
        }
        if lo.abs().max(hi.abs()) > MAX_EXACT_INT {
            return Err(SpecError::invalid(at.field("int"), "bounds must be within ±2^53"));
        }
        return Ok(Value::from(rng.random_range(lo as i64..=hi as i64)));
    }
    let options = map
        .get("choice")
        .and_then(Value::as_array)
        .filter(|a| !a.is_empty())
        .ok_or_else(|| SpecError::invalid(at.field("choice"), "must be a non-empty array"))?;
    let i = rng.random_range(0..options.len());
    sample_at(&options[i], &At::Index(&At::Key(at, "choice"), i), rng)
}

/// Removes the joints of type `none` (an empty row shortens the chain). The other fields of such
/// a row are ignored, but must still be fields of a joint, so a typo is found whatever is drawn.
fn drop_empty_joints(v: &mut Value) -> Result<(), SpecError> {
    let Some(joints) = v.get_mut("joints").and_then(Value::as_array_mut) else { return Ok(()) };
    let empty = |j: &Value| j.get("type").and_then(Value::as_str) == Some("none");
    for (i, joint) in joints.iter().enumerate().filter(|(_, j)| empty(j)) {
        let mut as_joint = joint.clone();
        as_joint["type"] = Value::from("revolute");
        serde_path_to_error::deserialize::<_, crate::JointDescription>(as_joint)
            .map_err(|e| SpecError::from(e).within(&format!("joints[{i}]")))?;
    }
    joints.retain(|j| !empty(j));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = r#"{"joints": [
        {"type": {"choice": ["revolute", "prismatic", "none"]}, "a": {"uniform": [0, 1], "resolution": 0.1},
         "link": {"density": 2700, "width": 0.04, "height": 0.04, "radius": 0.02}},
        {"type": "revolute", "a": 0.3, "d": {"uniform": [0.1, 0.5]}, "mass": 1.0, "inertia": [[0.01,0,0],[0,0.01,0],[0,0,0.01]]}
    ], "tool": {"a": 0.2}}"#;

    #[test]
    fn same_seed_same_robot_and_resolution_is_respected() {
        for seed in 0..50 {
            let a = sample_robot(SPEC, seed).unwrap();
            assert_eq!(a, sample_robot(SPEC, seed).unwrap());
            if a.joints.len() == 2 {
                let x = a.joints[0].a * 10.0;
                assert!((x - x.round()).abs() < 1e-9 && (0.0..=1.0).contains(&a.joints[0].a));
            }
        }
        let lengths: std::collections::BTreeSet<usize> =
            (0..50).map(|s| sample_robot(SPEC, s).unwrap().joints.len()).collect();
        assert_eq!(lengths.into_iter().collect::<Vec<_>>(), vec![1, 2], "the empty type must shorten the chain");
    }

    #[test]
    fn every_choice_alternative_is_checked_not_only_the_drawn_one() {
        check_choices(SPEC).unwrap();
        let bad = r#"{"joints": [{"choice": [
            {"type": "revolute", "mass": 1.0, "inertia": [[0.01,0,0],[0,0.01,0],[0,0,0.01]]},
            {"type": "revolute", "mass": 1.0, "inertia": [[0.01,0,0],[0,0.01,0],[0,0,0.01]], "dampnig": 1.0}]}]}"#;
        let err = check_choices(bad).unwrap_err();
        assert_eq!(err.path(), "joints[0].dampnig");
        assert!(err.to_string().contains("did you mean `damping`"), "{err}");
        assert!(err.to_string().contains("alternative 1"), "{err}");
        let empty = r#"{"joints": [{"type": "none", "dampnig": 1.0}, {"type": "revolute", "mass": 1.0}]}"#;
        assert_eq!(sample_robot(empty, 0).unwrap_err().path(), "joints[0].dampnig");
    }

    #[test]
    fn a_whole_spec_file_samples_its_robot_part() {
        let file = format!(r#"{{"name": "x", "simulation": {{"dt": 0.001}}, "robot": {SPEC}}}"#);
        assert_eq!(sample_robot(&file, 4).unwrap(), sample_robot(SPEC, 4).unwrap());
        let bad = r#"{"robot": {"joints": [{"type": "revolute", "mass": -1.0}]}}"#;
        assert_eq!(sample_robot(bad, 0).unwrap_err().path(), "robot.joints[0].mass");
    }

    #[test]
    fn joint_slots_follow_the_most_rows_a_spec_can_draw() {
        let spec = RobotSpec::parse(SPEC).unwrap();
        assert_eq!((spec.max_rows(), spec.joint_slots().unwrap()), (2, 6), "at least six slots");
        let row = r#"{"type": "revolute", "a": 0.1, "mass": 1.0}"#;
        let rows = |n: usize| vec![row; n].join(", ");
        let choice = format!(r#"{{"joints": {{"choice": [[{}], [{}]]}}}}"#, rows(3), rows(7));
        assert_eq!(RobotSpec::parse(&choice).unwrap().joint_slots().unwrap(), 7, "the longest alternative");
        let file = format!(r#"{{"robot": {{"joints": [{}]}}}}"#, rows(9));
        let err = RobotSpec::parse(&file).unwrap().joint_slots().unwrap_err();
        assert_eq!(err.path(), "robot.joints");
        assert!(err.to_string().contains("at most 8 joint rows"), "{err}");
    }

    #[test]
    fn bad_distributions_name_their_path() {
        let bad = r#"{"joints": [{"type": "revolute", "mass": {"uniform": [2, 1]}}]}"#;
        assert_eq!(sample_robot(bad, 0).unwrap_err().path(), "joints[0].mass.uniform");
        let bad = r#"{"joints": [{"type": "revolute", "mass": {"normal": [2, 1], "int": [1, 2]}}]}"#;
        assert_eq!(sample_robot(bad, 0).unwrap_err().path(), "joints[0].mass.normal");
    }
}
