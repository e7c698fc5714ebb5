//! Errors of spec parsing, validation and sampling.

/// A robot description or spec that cannot be used; `path` names the offending field in
/// JSON-pointer-like form (`joints[2].inertia`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// The text is not JSON, or a field has the wrong type, length or name.
    #[error("{}", shown(path, message))]
    Parse {
        /// Path of the offending field (`.` for the document itself).
        path: String,
        /// What the parser said.
        message: String,
    },
    /// A field parses but its value is impossible (negative mass, bad inertia, …).
    #[error("{}", shown(path, message))]
    Invalid {
        /// Path of the offending field.
        path: String,
        /// What is wrong with it.
        message: String,
    },
}

/// `path: message`, or the message alone for the document itself (path `.`).
fn shown(path: &str, message: &str) -> String {
    if path == "." { message.to_string() } else { format!("{path}: {message}") }
}

impl SpecError {
    /// The value at `path` is wrong: `message` says how.
    pub fn invalid(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Invalid { path: path.into(), message: message.into() }
    }

    /// `key` under `parent` (`""` for the document) is not one of `expected`: the error names the
    /// expected names and suggests the closest.
    pub fn unknown_field(parent: &str, key: &str, expected: &[&str]) -> Self {
        Self::Parse { path: field_path(parent, key), message: unknown_message("field", key, expected) }
    }

    /// The value `value` at `path` is not one of `expected` names.
    pub fn unknown_name(path: impl Into<String>, what: &str, value: &str, expected: &[&str]) -> Self {
        Self::Invalid { path: path.into(), message: unknown_message(what, value, expected) }
    }

    /// The same error with `prefix.` in front of its path.
    pub fn within(self, prefix: &str) -> Self {
        let join = |p: String| match p.as_str() {
            "." => prefix.to_string(),
            _ if p.starts_with('[') => format!("{prefix}{p}"),
            _ => format!("{prefix}.{p}"),
        };
        match self {
            Self::Parse { path, message } => Self::Parse { path: join(path), message },
            Self::Invalid { path, message } => Self::Invalid { path: join(path), message },
        }
    }

    /// Path of the offending field.
    pub fn path(&self) -> &str {
        match self {
            Self::Parse { path, .. } | Self::Invalid { path, .. } => path,
        }
    }
}

/// The path of field `key` under `parent` (`""` for the document): `parent.key`, or
/// `parent["key"]` (JSON-quoted) when the key is empty or holds a character of the path syntax,
/// so that every path is non-empty and reads back unambiguously.
pub(crate) fn field_path(parent: &str, key: &str) -> String {
    let plain = !key.is_empty() && key.chars().all(|c| c.is_alphanumeric() || c == '_' || c == '-');
    match (parent.is_empty(), plain) {
        (true, true) => key.to_string(),
        (false, true) => format!("{parent}.{key}"),
        (_, false) => format!("{parent}[{}]", serde_json::Value::from(key)),
    }
}

/// The path serde_path_to_error found, written as [`field_path`] writes paths (`.` for the
/// document itself).
fn parsed_path(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for segment in path.iter() {
        out = match segment {
            Segment::Seq { index } => format!("{out}[{index}]"),
            Segment::Map { key } => field_path(&out, key),
            Segment::Enum { variant } => field_path(&out, variant),
            Segment::Unknown => format!("{out}[?]"),
        };
    }
    if out.is_empty() { ".".to_string() } else { out }
}

impl From<serde_path_to_error::Error<serde_json::Error>> for SpecError {
    fn from(e: serde_path_to_error::Error<serde_json::Error>) -> Self {
        let path = parsed_path(e.path());
        let inner = e.into_inner();
        if inner.is_syntax() || inner.is_eof() {
            // Not JSON: no field to name, the line and column say where.
            return Self::Parse { path: ".".into(), message: format!("not JSON: {inner}") };
        }
        // serde_json appends " at line L column C"; the path says where already.
        let message = inner.to_string();
        let message = with_suggestion(&plain_types(message.split(" at line ").next().unwrap_or(&message)));
        Self::Parse { path, message }
    }
}

/// `message` with serde's "expected struct Name" (a Rust type a spec's author never sees) said
/// as JSON says it: "expected an object".
fn plain_types(message: &str) -> String {
    const STRUCT: &str = "expected struct ";
    let Some(at) = message.find(STRUCT) else { return message.to_string() };
    let rest = &message[at + STRUCT.len()..];
    let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(rest.len());
    format!("{}expected an object{}", &message[..at], &rest[end..])
}

/// `T` from JSON `text` that holds one value and nothing after it but whitespace; errors name
/// the path of the offending field (`.` for text that is not JSON or has more after the value).
pub fn from_json_text<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, SpecError> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut *de)?;
    de.end().map_err(|e| SpecError::Parse { path: ".".into(), message: e.to_string() })?;
    Ok(value)
}

/// "unknown WHAT `value`, expected one of `a`, `b`; did you mean `a`?" (the suggestion only when
/// one name is close).
pub fn unknown_message(what: &str, value: &str, expected: &[&str]) -> String {
    let names: Vec<String> = expected.iter().map(|n| format!("`{n}`")).collect();
    let mut message = format!("unknown {what} `{value}`, expected one of {}", names.join(", "));
    if let Some(close) = closest(value, expected.iter().copied()) {
        message.push_str(&format!("; did you mean `{close}`?"));
    }
    message
}

/// `message` with "; did you mean `name`?" appended when it is serde's unknown-field or
/// unknown-variant error (names in backticks) and one of the expected names is close to the
/// unknown one.
pub fn with_suggestion(message: &str) -> String {
    let Some(rest) = message.strip_prefix("unknown field ").or_else(|| message.strip_prefix("unknown variant ")) else {
        return message.to_string();
    };
    // "`given`, expected one of `a`, `b`": the odd pieces between backticks are the names.
    let mut names = rest.split('`').skip(1).step_by(2);
    match names.next().and_then(|given| closest(given, names)) {
        Some(close) => format!("{message}; did you mean `{close}`?"),
        None => message.to_string(),
    }
}

/// The candidate most like `given` (Jaro–Winkler similarity at least 0.8), if any.
pub fn closest<'a>(given: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::jaro_winkler(&given.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_unknown_fields_get_the_closest_name() {
        let m = "unknown field `substep`, expected one of `dt`, `substeps`, `integrator`, `duration`";
        assert_eq!(with_suggestion(m), format!("{m}; did you mean `substeps`?"));
        let m = "unknown variant `revolut`, expected `revolute` or `prismatic`";
        assert!(with_suggestion(m).ends_with("did you mean `revolute`?"));
    }

    #[test]
    fn nothing_is_suggested_when_no_name_is_close() {
        let m = "unknown field `zzz`, expected one of `dt`, `substeps`";
        assert_eq!(with_suggestion(m), m);
        assert_eq!(with_suggestion("invalid type: string, expected f64"), "invalid type: string, expected f64");
    }

    #[test]
    fn rust_type_names_are_said_as_json_says_them() {
        let m = "invalid type: integer `1`, expected struct RobotDescription";
        assert_eq!(plain_types(m), "invalid type: integer `1`, expected an object");
        assert_eq!(
            plain_types("invalid type: integer `5`, expected a sequence"),
            "invalid type: integer `5`, expected a sequence"
        );
        let e: SpecError = from_json_text::<crate::RobotDescription>(r#"{"joints": [1]}"#).unwrap_err();
        assert_eq!(
            (e.path(), e.to_string().as_str()),
            ("joints[0]", "joints[0]: invalid type: integer `1`, expected an object")
        );
    }

    #[test]
    fn text_that_is_not_json_says_so_with_its_line_and_column() {
        let e: SpecError = from_json_text::<crate::RobotDescription>("{bad").unwrap_err();
        assert_eq!(e.path(), ".");
        assert!(e.to_string().starts_with("not JSON: ") && e.to_string().contains("line 1 column 2"), "{e}");
    }

    #[test]
    fn unknown_field_names_the_path_and_the_meant_key() {
        let e = SpecError::unknown_field("", "simulaton", &["robot", "simulation", "task"]);
        assert_eq!(e.path(), "simulaton");
        assert!(e.to_string().contains("did you mean `simulation`?"), "{e}");
    }
}
