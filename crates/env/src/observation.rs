//! Which parts the flat observation vector has, and where each part lies.
//!
//! Parts, always in this order when present (joint parts padded to the spec's joint slots,
//! [`aaria_robot::RobotSpec::joint_slots`]: six for every spec of up to six joint rows):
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
//! | `dh` | 34 | the known kinematics: per joint `[type, alpha, a, theta, d]`, then the tool's `[alpha, a, theta, d]` (excitation task only) |
//! | `information` | 66 | `ln(A_jj·s_j²)` of each estimated parameter (excitation task only; see [`crate::task::excite`]) |
//!
//! A spec chooses parts with `"observation": {"parts": ["imu", "imu_mask", "mask"]}` (order in
//! the list does not matter); without it every part the task and sensors allow is there except
//! `qdd`.
//!
//! The episode so far can follow the parts (see [`crate::memory`]): `"history": {"steps": K,
//! "parts": [...]}` adds `history.<part>` entries, the last K control samples of each part
//! (oldest first, zeros before the episode's start, `K × size` values), and `"statistics":
//! [...]` adds `mean.<part>` and `rms.<part>`, the mean and the root mean square of each part over
//! every sample since the reset, in the part's own units.

use crate::config::TaskConfig;
use crate::part::{Entry, Part};
use aaria_robot::SpecError;
use serde::Deserialize;

/// Every observation entry is clipped to ±this (rad, m, rad/s, m/s, effort ratio), so the
/// observation space can have finite bounds.
pub const OBS_BOUND: f32 = 100.0;

/// Most control samples a history may keep.
pub(crate) const MAX_HISTORY_STEPS: usize = 256;

/// The `observation` field of a spec.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObsConfig {
    /// Parts to include; `None` for the default set.
    #[serde(default)]
    pub parts: Option<Vec<String>>,
    /// The last control samples of some parts.
    #[serde(default)]
    pub history: Option<HistoryConfig>,
    /// Parts whose running mean and root mean square over the episode are observed.
    #[serde(default)]
    pub statistics: Option<Vec<String>>,
}

/// The `observation.history` field of a spec.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistoryConfig {
    /// Control samples kept, the current one included (1 to [`MAX_HISTORY_STEPS`]).
    pub steps: usize,
    /// Parts kept, from [`Part::MEMORABLE`].
    pub parts: Vec<String>,
}

/// What the episode memory keeps: `(part, size)` pairs, in layout order.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct MemoryLayout {
    /// Control samples each history keeps (0: no history).
    pub(crate) history_steps: usize,
    /// Parts with a history.
    pub(crate) history: Vec<(Part, usize)>,
    /// Parts with running statistics.
    pub(crate) statistics: Vec<(Part, usize)>,
}

/// Where one entry lies in the flat observation: `start..end`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EntrySlice {
    /// What the values are.
    pub entry: Entry,
    /// First index.
    pub start: usize,
    /// One past the last index.
    pub end: usize,
}

#[derive(Deserialize)]
struct ObsSection {
    #[serde(default)]
    observation: ObsConfig,
}

impl ObsConfig {
    /// The `observation` field of a spec file (default when absent); errors name the field.
    pub fn from_file(file: &aaria_robot::SpecFile) -> Result<Self, SpecError> {
        Ok(file.read::<ObsSection>()?.observation)
    }
}

/// Where each entry lies in the flat observation vector.
#[derive(Clone, Debug, PartialEq)]
pub struct ObsLayout {
    /// The entries, in order, contiguous.
    entries: Vec<EntrySlice>,
    /// Total length.
    pub size: usize,
    /// Joint slots every joint part is padded to (the spec's
    /// [`joint_slots`](aaria_robot::RobotSpec::joint_slots)).
    pub slots: usize,
    /// What the episode memory behind the `history.*`, `mean.*` and `rms.*` entries keeps.
    pub(crate) memory: MemoryLayout,
}

impl ObsLayout {
    /// The entries, in order.
    pub fn entries(&self) -> &[EntrySlice] {
        &self.entries
    }

    /// `(name, start, end)` of every entry, in order: the layout as names.
    pub fn named(&self) -> impl Iterator<Item = (&'static str, usize, usize)> + '_ {
        self.entries.iter().map(|e| (e.entry.name(), e.start, e.end))
    }

    /// Bounds of every entry, `(low, high)`, each `size` long: masks are 0 or 1, every other
    /// entry is clipped to ±[`OBS_BOUND`]. The observation space is built from these.
    pub fn bounds(&self) -> (Vec<f32>, Vec<f32>) {
        let bound = OBS_BOUND;
        let (mut low, mut high) = (vec![-bound; self.size], vec![bound; self.size]);
        for &EntrySlice { entry, start, end } in &self.entries {
            match entry {
                Entry::Now(part) if part.is_mask() => {
                    low[start..end].fill(0.0);
                    high[start..end].fill(1.0);
                }
                Entry::Rms(_) | Entry::Now(Part::Information) => low[start..end].fill(0.0),
                Entry::Now(_) | Entry::History(_) | Entry::Mean(_) => {}
            }
        }
        (low, high)
    }

    /// The layout of `task` with `slots` joint slots, `imu_per_link` sensors on each link slot
    /// (`None`: no IMUs) and the parts and memory `config` asks for.
    pub fn new(
        task: &TaskConfig,
        imu_per_link: Option<usize>,
        slots: usize,
        config: &ObsConfig,
    ) -> Result<Self, SpecError> {
        let available = |part: Part| match part {
            Part::Target => matches!(task, TaskConfig::Reach { .. }),
            Part::Dh | Part::Information => matches!(task, TaskConfig::Excite { .. }),
            Part::Imu | Part::ImuMask => imu_per_link.is_some(),
            Part::Q | Part::Qd | Part::Qdd | Part::Effort | Part::Mask | Part::Tool => true,
        };
        let chosen = match &config.parts {
            None => Part::ALL.into_iter().filter(|&p| p != Part::Qdd && available(p)).collect(),
            Some(names) => chosen_parts(names, "observation.parts", &Part::ALL, &available)?,
        };
        let size = |part: Part| part_size(part, imu_per_link.unwrap_or(0), slots);
        let mut entries = Vec::with_capacity(chosen.len());
        let mut start = 0;
        let mut push = |entry: Entry, len: usize| {
            entries.push(EntrySlice { entry, start, end: start + len });
            start += len;
        };
        for part in Part::ALL.into_iter().filter(|p| chosen.contains(p)) {
            push(Entry::Now(part), size(part));
        }
        let memory = memory_layout(config, &available, &size)?;
        for &(part, len) in &memory.history {
            push(Entry::History(part), memory.history_steps * len);
        }
        for statistic in [Entry::Mean as fn(Part) -> Entry, Entry::Rms] {
            for &(part, len) in &memory.statistics {
                push(statistic(part), len);
            }
        }
        Ok(Self { entries, size: start, slots, memory })
    }

    /// Start of the current value of `part`, if the layout has it.
    pub fn start(&self, part: Part) -> Option<usize> {
        self.entries.iter().find(|e| e.entry == Entry::Now(part)).map(|e| e.start)
    }
}

/// Values in `part` with `per_link` IMU slots per link and `slots` joint slots.
fn part_size(part: Part, per_link: usize, slots: usize) -> usize {
    match part {
        Part::Tool | Part::Target => 3,
        Part::Imu => 6 * slots * per_link,
        Part::ImuMask => slots * per_link,
        Part::Dh => crate::task::excite::kinematics_size(slots),
        Part::Information => crate::task::excite::information_size(slots),
        Part::Q | Part::Qd | Part::Qdd | Part::Effort | Part::Mask => slots,
    }
}

/// The history and statistics `config` asks for, checked, in layout order.
fn memory_layout(
    config: &ObsConfig,
    available: &impl Fn(Part) -> bool,
    size: &impl Fn(Part) -> usize,
) -> Result<MemoryLayout, SpecError> {
    let in_order = |chosen: Vec<Part>| -> Vec<(Part, usize)> {
        Part::MEMORABLE.into_iter().filter(|p| chosen.contains(p)).map(|p| (p, size(p))).collect()
    };
    let mut memory = MemoryLayout::default();
    if let Some(history) = &config.history {
        if !(1..=MAX_HISTORY_STEPS).contains(&history.steps) {
            let message = format!("must be 1 to {MAX_HISTORY_STEPS} control steps, got {}", history.steps);
            return Err(SpecError::invalid("observation.history.steps", message));
        }
        memory.history_steps = history.steps;
        memory.history =
            in_order(chosen_parts(&history.parts, "observation.history.parts", &Part::MEMORABLE, available)?);
    }
    if let Some(names) = &config.statistics {
        memory.statistics = in_order(chosen_parts(names, "observation.statistics", &Part::MEMORABLE, available)?);
    }
    Ok(memory)
}

/// The requested part names (at `field`) as parts of `known`, checked: known, available, no
/// repeats, not empty.
fn chosen_parts(
    names: &[String],
    field: &str,
    known: &[Part],
    available: &impl Fn(Part) -> bool,
) -> Result<Vec<Part>, SpecError> {
    let mut chosen = Vec::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let path = format!("{field}[{i}]");
        let Some(part) = Part::from_name(name).filter(|p| known.contains(p)) else {
            let known_names: Vec<&str> = known.iter().map(|p| p.name()).collect();
            return Err(SpecError::unknown_name(path, "part", name, &known_names));
        };
        if !available(part) {
            let why = match part {
                Part::Target => "only the reach task has a target",
                Part::Dh | Part::Information => "only the excitation task knows the kinematics and keeps an estimate",
                _ => "the spec has no imu",
            };
            return Err(SpecError::invalid(path, format!("part {name:?} is not available: {why}")));
        }
        if chosen.contains(&part) {
            return Err(SpecError::invalid(path, format!("part {name:?} is listed twice")));
        }
        chosen.push(part);
    }
    if chosen.is_empty() {
        return Err(SpecError::invalid(field, "must name at least one part"));
    }
    Ok(chosen)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(names: &[&str]) -> ObsConfig {
        ObsConfig { parts: Some(names.iter().map(|s| s.to_string()).collect()), ..ObsConfig::default() }
    }

    #[test]
    fn default_layout_has_every_available_part_but_qdd() {
        let reach = TaskConfig::Reach { effort_cost: 0.0 };
        let layout = ObsLayout::new(&reach, Some(4), 6, &ObsConfig::default()).unwrap();
        let names: Vec<_> = layout.named().map(|p| p.0).collect();
        assert_eq!(names, ["q", "qd", "effort", "mask", "tool", "target", "imu", "imu_mask"]);
        assert_eq!(layout.size, 4 * 6 + 3 + 3 + 144 + 24);
        let sysid = TaskConfig::Sysid { effort_cost: 0.0 };
        let layout = ObsLayout::new(&sysid, None, 6, &ObsConfig::default()).unwrap();
        assert_eq!(layout.start(Part::Target), None);
        assert_eq!(layout.size, 27);
        let seven = ObsLayout::new(&reach, Some(4), 7, &ObsConfig::default()).unwrap();
        assert_eq!(seven.size, 4 * 7 + 3 + 3 + 6 * 7 * 4 + 7 * 4, "every joint part follows the slots");
        assert_eq!(seven.slots, 7);
    }

    #[test]
    fn chosen_parts_keep_layout_order_and_contiguous_slices() {
        let reach = TaskConfig::Reach { effort_cost: 0.0 };
        let layout = ObsLayout::new(&reach, Some(2), 6, &parts(&["imu_mask", "qdd", "imu"])).unwrap();
        assert_eq!(layout.named().collect::<Vec<_>>(), vec![("qdd", 0, 6), ("imu", 6, 78), ("imu_mask", 78, 90)]);
    }

    #[test]
    fn bad_parts_name_the_entry() {
        let sysid = TaskConfig::Sysid { effort_cost: 0.0 };
        let err = |names: &[&str]| ObsLayout::new(&sysid, None, 6, &parts(names)).unwrap_err();
        assert_eq!(err(&["q", "joints"]).path(), "observation.parts[1]");
        assert!(err(&["target"]).to_string().contains("reach"));
        assert!(err(&["q", "imu"]).to_string().contains("no imu"));
        assert!(err(&["q", "q"]).to_string().contains("twice"));
        assert_eq!(err(&[]).path(), "observation.parts");
    }

    #[test]
    fn memory_entries_follow_the_parts_in_layout_order() {
        let sysid = TaskConfig::Sysid { effort_cost: 0.0 };
        let config: ObsConfig = serde_json::from_str(
            r#"{"parts": ["q"], "history": {"steps": 4, "parts": ["effort", "q"]}, "statistics": ["imu", "qd"]}"#,
        )
        .unwrap();
        let layout = ObsLayout::new(&sysid, Some(2), 6, &config).unwrap();
        let expected = vec![
            ("q", 0, 6),
            ("history.q", 6, 30),
            ("history.effort", 30, 54),
            ("mean.qd", 54, 60),
            ("mean.imu", 60, 132),
            ("rms.qd", 132, 138),
            ("rms.imu", 138, 210),
        ];
        assert_eq!(layout.named().collect::<Vec<_>>(), expected);
        assert_eq!(layout.memory.history, vec![(Part::Q, 6), (Part::Effort, 6)]);
        let (low, _) = layout.bounds();
        assert!(low[132..210].iter().all(|&v| v == 0.0) && low[54] < 0.0);
    }

    #[test]
    fn bad_memory_names_the_field() {
        let sysid = TaskConfig::Sysid { effort_cost: 0.0 };
        let err = |json: &str| ObsLayout::new(&sysid, None, 6, &serde_json::from_str(json).unwrap()).unwrap_err();
        assert_eq!(err(r#"{"history": {"steps": 0, "parts": ["q"]}}"#).path(), "observation.history.steps");
        assert_eq!(err(r#"{"history": {"steps": 300, "parts": ["q"]}}"#).path(), "observation.history.steps");
        assert_eq!(err(r#"{"history": {"steps": 2, "parts": ["mask"]}}"#).path(), "observation.history.parts[0]");
        assert_eq!(err(r#"{"statistics": ["q", "imu"]}"#).path(), "observation.statistics[1]");
        assert_eq!(err(r#"{"statistics": []}"#).path(), "observation.statistics");
        assert!(serde_json::from_str::<ObsConfig>(r#"{"history": {"steps": 2, "parts": ["q"], "k": 1}}"#).is_err());
    }
}
