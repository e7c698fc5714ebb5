//! A spec file read once: its JSON tree with the top-level sections checked, from which each
//! owner reads its typed section (the robot, the setup and the IMUs here; the task and
//! observation in `aaria-env`; the excitation and sensing in `aaria-dataset`).

use crate::error::SpecError;
use serde::de::DeserializeOwned;
use serde_json::Value;

/// The top-level sections a spec file may have; any other key is an error.
pub const SPEC_SECTIONS: [&str; 10] =
    ["name", "description", "robot", "simulation", "action", "task", "imu", "observation", "excitation", "sensing"];

/// Checks that every top-level key of a spec file (JSON text of an object) is one of
/// [`SPEC_SECTIONS`]: a misspelt section would otherwise silently fall back to its defaults.
pub fn check_sections(spec: &str) -> Result<(), SpecError> {
    SpecFile::parse(spec).map(|_| ())
}

/// The error of text that is not one JSON object: the path and message of reading it as a map
/// of sections (as the spec's other readers report it), or the parser's `parse_error` for an
/// object followed by more text.
fn not_an_object(spec: &str, parse_error: Option<serde_json::Error>) -> SpecError {
    let de = &mut serde_json::Deserializer::from_str(spec);
    match serde_path_to_error::deserialize::<_, std::collections::BTreeMap<String, serde::de::IgnoredAny>>(de) {
        Err(e) => e.into(),
        Ok(_) => match parse_error {
            Some(e) => SpecError::Parse { path: ".".into(), message: e.to_string() },
            None => SpecError::invalid(".", "a spec file must be a JSON object"),
        },
    }
}

/// A whole spec file, parsed once; its sections are read from the tree without reading the text
/// again. Errors name the offending field's path in the file (`simulation.dt`, `robot.joints[1].a`).
#[derive(Clone, Debug, PartialEq)]
pub struct SpecFile {
    document: Value,
}

impl SpecFile {
    /// Parses a spec file (JSON text of one object, nothing after it) and checks that each
    /// top-level key is one of [`SPEC_SECTIONS`]. A robot section that names a `preset` or a
    /// `urdf` (a relative path: from the working directory) is resolved into its `nominal` robot
    /// ([`crate::robot_section`]).
    pub fn parse(spec: &str) -> Result<Self, SpecError> {
        let document: Value = serde_json::from_str(spec).map_err(|e| not_an_object(spec, Some(e)))?;
        Self::from_document(document, spec)
    }

    /// [`SpecFile::parse`] of text already parsed into `document` (`spec` is the text, for the
    /// path of an error).
    pub(crate) fn from_document(document: Value, spec: &str) -> Result<Self, SpecError> {
        let Some(sections) = document.as_object() else {
            return Err(not_an_object(spec, None));
        };
        if let Some(key) = sections.keys().find(|k| !SPEC_SECTIONS.contains(&k.as_str())) {
            return Err(SpecError::unknown_field("", key, &SPEC_SECTIONS));
        }
        let mut document = document;
        if let Some(robot) = document.get_mut("robot").filter(|r| crate::resolve::names_a_robot(r)) {
            *robot = crate::robot_section(robot, None)?;
        }
        Ok(Self { document })
    }

    /// Reads and parses the spec file at `path`; a relative `urdf` path in it is relative to the
    /// file's folder. Errors that the file cannot be read are at the document (`.`).
    pub fn open(path: &std::path::Path) -> Result<Self, SpecError> {
        let text = crate::read_text_file(path, ".", "JSON text (which starts with '{')")?;
        let resolved = crate::resolve_spec(&text, path.parent(), &crate::SpecOverrides::default())?;
        Self::parse(&resolved)
    }

    /// The whole tree.
    pub fn document(&self) -> &Value {
        &self.document
    }

    /// Section `name`, if the file has it.
    pub fn section(&self, name: &str) -> Option<&Value> {
        self.document.get(name)
    }

    /// The file read as `T` (a struct of the sections it needs, the others ignored); errors name
    /// the path of the offending field.
    pub fn read<T: DeserializeOwned>(&self) -> Result<T, SpecError> {
        Ok(serde_path_to_error::deserialize(&self.document)?)
    }
}
