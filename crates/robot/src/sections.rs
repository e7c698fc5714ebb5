//! The top-level sections of a spec file.

use crate::error::SpecError;

/// The top-level sections a spec file may have; any other key is an error.
pub const SPEC_SECTIONS: [&str; 10] =
    ["name", "description", "robot", "simulation", "action", "task", "imu", "observation", "excitation", "sensing"];

/// Checks that every top-level key of a spec file (JSON text of an object) is one of
/// [`SPEC_SECTIONS`]: a misspelt section would otherwise silently fall back to its defaults.
pub fn check_sections(spec: &str) -> Result<(), SpecError> {
    let de = &mut serde_json::Deserializer::from_str(spec);
    let sections: std::collections::BTreeMap<String, serde::de::IgnoredAny> = serde_path_to_error::deserialize(de)?;
    match sections.keys().find(|k| !SPEC_SECTIONS.contains(&k.as_str())) {
        Some(key) => Err(SpecError::unknown_field("", key, &SPEC_SECTIONS)),
        None => Ok(()),
    }
}
