//! Changed parameters of a drawn robot: fields of its concrete robot JSON set by path
//! (`joints[1].a`, `payload.mass`), every other value as drawn — what `reset(options=
//! {"parameters": ...})` asks for.

use serde_json::Value;

/// Why a field path cannot be set: the path and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct ParameterError {
    /// The path as given.
    pub(crate) path: String,
    /// What the robot lacks there.
    pub(crate) message: String,
}

/// Sets the field at `path` of `robot` (a robot's JSON tree) to `value`: keys separated by `.`,
/// list indices in brackets (negative from the end); every part of the path but the last must
/// exist.
pub(crate) fn set_field(robot: &mut Value, path: &str, value: Value) -> Result<(), ParameterError> {
    let fail = |message: String| ParameterError { path: path.to_string(), message };
    let normalised = path.replace('[', ".[");
    let parts: Vec<&str> = normalised.split('.').collect();
    let mut node = robot;
    for (k, part) in parts.iter().enumerate() {
        let last = k + 1 == parts.len();
        let index = part.strip_prefix('[').and_then(|p| p.strip_suffix(']')).map(str::parse::<i64>);
        node = match index {
            Some(index) => {
                let Some(list) = node.as_array_mut() else {
                    return Err(fail(format!("the spec's robot has no {part} there")));
                };
                let len = list.len() as i64;
                let at = index.ok().filter(|i| (-len..len).contains(i)).map(|i| i.rem_euclid(len.max(1)) as usize);
                let Some(at) = at else { return Err(fail(format!("the spec's robot has no {part} there"))) };
                &mut list[at]
            }
            None => {
                let Some(map) = node.as_object_mut().filter(|m| !part.is_empty() && (last || m.contains_key(*part)))
                else {
                    return Err(fail(format!("the spec's robot has no field {part:?} there")));
                };
                map.entry(part.to_string()).or_insert(Value::Null)
            }
        };
        if last {
            *node = value;
            return Ok(());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn fields_are_set_by_path_and_the_rest_stays() {
        let mut robot = json!({"joints": [{"a": 0.1}, {"a": 0.2}], "payload": {"mass": 0.5}});
        set_field(&mut robot, "joints[1].a", json!(0.35)).unwrap();
        set_field(&mut robot, "joints[-2].d", json!(0.05)).unwrap();
        set_field(&mut robot, "payload.mass", json!(1.25)).unwrap();
        assert_eq!(robot, json!({"joints": [{"a": 0.1, "d": 0.05}, {"a": 0.35}], "payload": {"mass": 1.25}}));
    }

    #[test]
    fn a_path_the_robot_lacks_is_an_error_that_names_it() {
        let mut robot = json!({"joints": [{"a": 0.1}]});
        for path in ["jonts[0].a", "joints[1].a", "joints[x].a", "joints.a", "", "joints[0].a.b", "tool.a"] {
            let e = set_field(&mut robot, path, json!(1.0)).unwrap_err();
            assert_eq!(e.path, path);
            assert!(e.message.contains("no "), "{path}: {}", e.message);
        }
        assert_eq!(robot, json!({"joints": [{"a": 0.1}]}), "nothing changed");
    }
}
