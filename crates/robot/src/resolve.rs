//! Where a spec's robot comes from: the one place a spec that names a real arm — a shipped
//! `preset`, a `urdf` file — is turned into the `nominal` robot every reader of a spec reads, and
//! where the overrides a user gives beside a spec (another robot, other observation parts) are
//! applied.
//!
//! A robot section `{"preset": "ur5", ...}` becomes `{"nominal": <the preset's robot>, ...}`;
//! `{"urdf": source, "base": link, "tip": link, ...}` becomes `{"nominal": <the imported chain>,
//! ...}` (a relative path is relative to the spec file's folder when there is one); the other
//! keys (`randomise`) stay. The presets are the crate's `presets/*.json`, embedded at build time.

use crate::description::RobotDescription;
use crate::error::SpecError;
use serde_json::{Map, Value};
use std::path::Path;

/// The shipped presets: name and spec file text (`name`, `description` citing every number's
/// source, concrete `robot`), written by `scripts/make_presets.py`.
const PRESETS: [(&str, &str); 3] = [
    ("panda", include_str!("../presets/panda.json")),
    ("puma560", include_str!("../presets/puma560.json")),
    ("ur5", include_str!("../presets/ur5.json")),
];

/// Names of the shipped presets, sorted: `panda`, `puma560`, `ur5`.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|(name, _)| *name).collect()
}

/// The preset file `name` as JSON text (`name`, `description`, `robot`); an unknown name is an
/// error at `robot`.
pub fn preset_text(name: &str) -> Result<&'static str, SpecError> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, text)| *text).ok_or_else(|| {
        let names: Vec<String> = preset_names().iter().map(|n| format!("'{n}'")).collect();
        SpecError::invalid("robot", format!("unknown preset '{name}', expected one of [{}]", names.join(", ")))
    })
}

/// The concrete robot of preset `name`.
pub fn preset_robot(name: &str) -> Result<RobotDescription, SpecError> {
    let file: Value = serde_json::from_str(preset_text(name)?).expect("a shipped preset is JSON");
    RobotDescription::from_json(&file["robot"].to_string())
}

/// Replacements for parts of a spec, given beside it: `robot` a robot section (a preset's name
/// is `{"preset": name}`), `observation` a list of part names (the spec's history and statistics
/// stay) or a whole `observation` section.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpecOverrides {
    /// The robot section to use instead of the spec's.
    pub robot: Option<Value>,
    /// The observation parts (a list of names) or section (an object) to use instead.
    pub observation: Option<Value>,
}

/// The spec `text` with its robot resolved and `overrides` applied, as JSON text: `text` itself
/// when there is nothing to change. `folder` is the spec file's (a relative `urdf` path is
/// relative to it; the working directory when `None`). A robot given in `overrides` that is a
/// real arm (it resolves to a `nominal` robot) moves IMUs the spec places at `distances` along
/// each link — chosen so that random rods do not give their length away, they need not fit a real
/// arm's short links — to as many evenly spread `fractions` ([`real_robot_imu`]).
pub fn resolve_spec(text: &str, folder: Option<&Path>, overrides: &SpecOverrides) -> Result<String, SpecError> {
    let Ok(Value::Object(mut document)) = serde_json::from_str::<Value>(text) else {
        return Ok(text.to_string()); // not a JSON object: the readers' SpecError names the place
    };
    let mut changed = false;
    if let Some(robot) = &overrides.robot {
        let robot = robot_section(robot, None)?;
        if robot.get("nominal").is_some()
            && let Some(imu) = document.get_mut("imu")
        {
            *imu = real_robot_imu(imu);
        }
        document.insert("robot".into(), robot);
        changed = true;
    } else if let Some(robot) = document.get_mut("robot").filter(|r| names_a_robot(r)) {
        *robot = robot_section(robot, folder)?;
        changed = true;
    }
    if let Some(observation) = &overrides.observation {
        set_observation(&mut document, observation);
        changed = true;
    }
    Ok(if changed { Value::Object(document).to_string() } else { text.to_string() })
}

/// Whether a robot section names a `preset` or a `urdf` to resolve.
pub(crate) fn names_a_robot(robot: &Value) -> bool {
    robot.as_object().is_some_and(|m| m.contains_key("preset") || m.contains_key("urdf"))
}

/// A spec's robot section with a `preset` or `urdf` replaced by the `nominal` robot it names (a
/// bare string is a preset's name); any other section as it is.
pub fn robot_section(robot: &Value, folder: Option<&Path>) -> Result<Value, SpecError> {
    let section = match robot {
        Value::String(name) => return Ok(nominal_section(preset_robot(name)?, Map::new())),
        Value::Object(map) => map,
        _ => return Ok(robot.clone()),
    };
    if ["preset", "urdf", "nominal"].iter().filter(|k| section.contains_key(**k)).count() > 1 {
        return Err(SpecError::invalid("robot", "give one of preset, urdf and nominal, not several"));
    }
    let mut rest = section.clone();
    if let Some(name) = rest.remove("preset") {
        let name = name.as_str().ok_or_else(|| SpecError::invalid("robot.preset", "must be a preset's name (text)"))?;
        return Ok(nominal_section(preset_robot(name)?, rest));
    }
    if let Some(source) = rest.remove("urdf") {
        let mut link = |key: &str| match rest.remove(key) {
            None | Some(Value::Null) => Ok(None),
            Some(Value::String(name)) => Ok(Some(name)),
            Some(_) => Err(SpecError::invalid(format!("robot.{key}"), "must be a link's name (text)")),
        };
        let (base, tip) = (link("base")?, link("tip")?);
        let source = source.as_str().ok_or_else(|| SpecError::invalid("urdf", "expected URDF text or a path"))?;
        let robot = crate::urdf::from_urdf(&urdf_text(source, folder)?, base.as_deref(), tip.as_deref())?;
        return Ok(nominal_section(robot, rest));
    }
    Ok(robot.clone())
}

/// `{"nominal": robot, ...rest}`.
fn nominal_section(robot: RobotDescription, rest: Map<String, Value>) -> Value {
    let nominal: Value = serde_json::from_str(&robot.to_json()).expect("a robot's JSON is JSON");
    let mut section = Map::from_iter([("nominal".to_string(), nominal)]);
    section.extend(rest);
    Value::Object(section)
}

/// What may come before the first character of a text given inline (JSON, URDF): white space and
/// a byte-order mark.
pub const LEADING_BLANK: [char; 5] = [' ', '\t', '\r', '\n', '\u{feff}'];

/// URDF text from `source`: XML text (its first character, after white space and a byte-order
/// mark, is `<`) or the path of a file (relative to `folder` when given). Errors are at `urdf`.
pub fn urdf_text(source: &str, folder: Option<&Path>) -> Result<String, SpecError> {
    let trimmed = source.trim_start_matches(LEADING_BLANK);
    if trimmed.starts_with('<') {
        return Ok(trimmed.to_string());
    }
    let path = match folder {
        Some(folder) if Path::new(source).is_relative() => folder.join(source),
        _ => Path::new(source).to_path_buf(),
    };
    read_text_file(&path, "urdf", "URDF text (which starts with '<')")
}

/// The UTF-8 text of the file `path` (a byte-order mark some editors write dropped); errors are
/// at `field`, and `kind` names what a string that is not a path should have been.
pub fn read_text_file(path: &Path, field: &str, kind: &str) -> Result<String, SpecError> {
    let shown = path.display().to_string();
    if shown.contains('\0') {
        let head: String = shown.chars().take(40).collect();
        return Err(SpecError::invalid(field, format!("{head:?} is neither {kind} nor a file path")));
    }
    let bytes = std::fs::read(path)
        .map_err(|e| SpecError::invalid(field, format!("cannot read {shown:?}: {}", io_reason(&e))))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        SpecError::invalid(field, format!("{shown:?} is not UTF-8 text at byte {at}"))
    })?;
    Ok(text.strip_prefix('\u{feff}').map(str::to_string).unwrap_or(text))
}

/// What the operating system said, without Rust's "(os error N)".
fn io_reason(e: &std::io::Error) -> String {
    let shown = e.to_string();
    shown.find(" (os error").map_or(shown.clone(), |cut| shown[..cut].to_string())
}

/// The `imu` section of a spec put on a real arm: a placement at `distances` becomes one at as
/// many evenly spread `fractions` of each link (`k / (n + 1)`, k = 1..n: 1/3 and 2/3 for two
/// sensors); any other placement is kept.
pub fn real_robot_imu(imu: &Value) -> Value {
    let (Some(section), Some(Value::Array(values))) = (imu.as_object(), imu.get("values")) else {
        return imu.clone();
    };
    if section.get("placement").and_then(Value::as_str) != Some("distances") {
        return imu.clone();
    }
    let n = values.len();
    let fractions: Vec<Value> = (1..=n).map(|k| Value::from(k as f64 / (n + 1) as f64)).collect();
    let mut out = section.clone();
    out.insert("placement".into(), Value::from("fractions"));
    out.insert("values".into(), Value::Array(fractions));
    Value::Object(out)
}

/// Replaces the observation parts (a list of names: the spec's history and statistics stay) or
/// the whole section (an object).
fn set_observation(document: &mut Map<String, Value>, observation: &Value) {
    if observation.is_object() {
        document.insert("observation".into(), observation.clone());
        return;
    }
    let section = document.entry("observation").or_insert_with(|| Value::Object(Map::new()));
    match section.as_object_mut() {
        Some(map) => {
            map.insert("parts".into(), observation.clone());
        }
        None => *section = Value::Object(Map::from_iter([("parts".to_string(), observation.clone())])),
    }
}
