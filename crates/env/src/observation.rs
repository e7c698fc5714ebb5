//! Which parts the flat observation vector has, and where each part lies.
//!
//! Parts, always in this order when present (joint parts padded to [`MAX_DOF`]):
//!
//! | part | size | content |
//! |---|---|---|
//! | `q` | 6 | joint positions, rad or m |
//! | `qd` | 6 | joint velocities, rad/s or m/s |
//! | `qdd` | 6 | joint accelerations, rad/s² or m/s² (off by default) |
//! | `effort` | 6 | actuator effort over the action scale |
//! | `mask` | 6 | 1 for a joint the robot has |
//! | `tool` | 3 | tool position, world frame, m |
//! | `target` | 3 | target position, world frame, m (reach task only) |
//! | `imu` | 36·k | gyro xyz rad/s then accel xyz m/s² per sensor slot (k per link) |
//! | `imu_mask` | 6·k | 1 where a sensor is |
//!
//! A spec chooses parts with `"observation": {"parts": ["imu", "imu_mask", "mask"]}` (order in
//! the list does not matter); without it every part the task and sensors allow is there except
//! `qdd`.

use crate::config::TaskConfig;
use crate::error::SpecError;
use crate::sim::MAX_DOF;
use serde::Deserialize;

/// Every part name, in layout order.
pub const PART_NAMES: [&str; 9] = ["q", "qd", "qdd", "effort", "mask", "tool", "target", "imu", "imu_mask"];

/// The `observation` field of a spec.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObsConfig {
    /// Parts to include; `None` for the default set.
    #[serde(default)]
    pub parts: Option<Vec<String>>,
}

#[derive(Deserialize)]
struct ObsSection {
    #[serde(default)]
    observation: ObsConfig,
}

impl ObsConfig {
    /// The `observation` field of a spec file (default when absent); errors name the field.
    pub fn from_spec(spec: &str) -> Result<Self, SpecError> {
        let de = &mut serde_json::Deserializer::from_str(spec);
        let section: ObsSection = serde_path_to_error::deserialize(de)?;
        Ok(section.observation)
    }
}

/// Named slices of the flat observation vector.
#[derive(Clone, Debug, PartialEq)]
pub struct ObsLayout {
    /// `(name, start, end)` per part, in order.
    pub parts: Vec<(&'static str, usize, usize)>,
    /// Total length.
    pub size: usize,
}

impl ObsLayout {
    /// Bounds of every entry, `(low, high)`, each `size` long: masks are 0 or 1, every other
    /// entry is clipped to ±[`crate::sim::OBS_BOUND`]. The observation space is built from these.
    pub fn bounds(&self) -> (Vec<f32>, Vec<f32>) {
        let bound = crate::sim::OBS_BOUND;
        let (mut low, mut high) = (vec![-bound; self.size], vec![bound; self.size]);
        for &(name, start, end) in &self.parts {
            if matches!(name, "mask" | "imu_mask") {
                low[start..end].fill(0.0);
                high[start..end].fill(1.0);
            }
        }
        (low, high)
    }

    /// The layout of `task` with `imu_per_link` sensors on each of the [`MAX_DOF`] link slots
    /// (`None`: no IMUs) and the parts `config` asks for.
    pub fn new(task: &TaskConfig, imu_per_link: Option<usize>, config: &ObsConfig) -> Result<Self, SpecError> {
        let available = |name: &str| match name {
            "target" => matches!(task, TaskConfig::Reach { .. }),
            "imu" | "imu_mask" => imu_per_link.is_some(),
            _ => true,
        };
        let chosen = match &config.parts {
            None => PART_NAMES.iter().filter(|&&n| n != "qdd" && available(n)).copied().collect(),
            Some(names) => chosen_parts(names, available)?,
        };
        let per_link = imu_per_link.unwrap_or(0);
        let mut parts = Vec::with_capacity(chosen.len());
        let mut start = 0;
        for name in PART_NAMES.into_iter().filter(|n| chosen.contains(n)) {
            let len = match name {
                "tool" | "target" => 3,
                "imu" => 6 * MAX_DOF * per_link,
                "imu_mask" => MAX_DOF * per_link,
                _ => MAX_DOF,
            };
            parts.push((name, start, start + len));
            start += len;
        }
        Ok(Self { parts, size: start })
    }

    /// Start of part `name`, if the layout has it.
    pub fn start(&self, name: &str) -> Option<usize> {
        self.parts.iter().find(|p| p.0 == name).map(|p| p.1)
    }
}

/// The requested part names as the static names, checked: known, available, no repeats, not empty.
fn chosen_parts(names: &[String], available: impl Fn(&str) -> bool) -> Result<Vec<&'static str>, SpecError> {
    let mut chosen = Vec::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let path = format!("observation.parts[{i}]");
        let Some(&known) = PART_NAMES.iter().find(|&&n| n == name) else {
            return Err(SpecError::unknown_name(path, "part", name, &PART_NAMES));
        };
        if !available(known) {
            let why = if known == "target" { "only the reach task has a target" } else { "the spec has no imu" };
            return Err(SpecError::invalid(path, format!("part {name:?} is not available: {why}")));
        }
        if chosen.contains(&known) {
            return Err(SpecError::invalid(path, format!("part {name:?} is listed twice")));
        }
        chosen.push(known);
    }
    if chosen.is_empty() {
        return Err(SpecError::invalid("observation.parts", "must name at least one part"));
    }
    Ok(chosen)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(names: &[&str]) -> ObsConfig {
        ObsConfig { parts: Some(names.iter().map(|s| s.to_string()).collect()) }
    }

    #[test]
    fn default_layout_has_every_available_part_but_qdd() {
        let reach = TaskConfig::Reach { effort_cost: 0.0 };
        let layout = ObsLayout::new(&reach, Some(4), &ObsConfig::default()).unwrap();
        let names: Vec<_> = layout.parts.iter().map(|p| p.0).collect();
        assert_eq!(names, ["q", "qd", "effort", "mask", "tool", "target", "imu", "imu_mask"]);
        assert_eq!(layout.size, 4 * 6 + 3 + 3 + 144 + 24);
        let sysid = TaskConfig::Sysid { effort_cost: 0.0 };
        let layout = ObsLayout::new(&sysid, None, &ObsConfig::default()).unwrap();
        assert_eq!(layout.start("target"), None);
        assert_eq!(layout.size, 27);
    }

    #[test]
    fn chosen_parts_keep_layout_order_and_contiguous_slices() {
        let reach = TaskConfig::Reach { effort_cost: 0.0 };
        let layout = ObsLayout::new(&reach, Some(2), &parts(&["imu_mask", "qdd", "imu"])).unwrap();
        assert_eq!(layout.parts, vec![("qdd", 0, 6), ("imu", 6, 78), ("imu_mask", 78, 90)]);
    }

    #[test]
    fn bad_parts_name_the_entry() {
        let sysid = TaskConfig::Sysid { effort_cost: 0.0 };
        let err = |names: &[&str]| ObsLayout::new(&sysid, None, &parts(names)).unwrap_err();
        assert_eq!(err(&["q", "joints"]).path(), "observation.parts[1]");
        assert!(err(&["target"]).to_string().contains("reach"));
        assert!(err(&["q", "imu"]).to_string().contains("no imu"));
        assert!(err(&["q", "q"]).to_string().contains("twice"));
        assert_eq!(err(&[]).path(), "observation.parts");
    }
}
