//! The observation's parts and entries as types: names exist only at the JSON edge
//! ([`Part::from_name`] when a spec is read, [`Entry::name`] when the layout is shown), so a part
//! that does not exist cannot get past parsing.

/// One part of the observation (module docs of [`crate::observation`] give sizes and units).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// Joint positions, rad or m.
    Q,
    /// Joint velocities, rad/s or m/s.
    Qd,
    /// Joint accelerations, rad/s² or m/s².
    Qdd,
    /// Actuator effort over the action scale.
    Effort,
    /// 1 for a joint the robot has.
    Mask,
    /// Tool position, world frame, m.
    Tool,
    /// Target position, world frame, m (reach task).
    Target,
    /// Gyro then accelerometer readings of every sensor slot.
    Imu,
    /// 1 where a sensor is.
    ImuMask,
    /// The known kinematics (excitation task).
    Dh,
    /// The information of each estimated parameter (excitation task).
    Information,
}

impl Part {
    /// Every part, in layout order.
    pub const ALL: [Part; 11] = [
        Part::Q,
        Part::Qd,
        Part::Qdd,
        Part::Effort,
        Part::Mask,
        Part::Tool,
        Part::Target,
        Part::Imu,
        Part::ImuMask,
        Part::Dh,
        Part::Information,
    ];

    /// The parts the episode memory can follow (the masks do not change within an episode and
    /// the task's parts are not signals).
    pub const MEMORABLE: [Part; 7] = [Part::Q, Part::Qd, Part::Qdd, Part::Effort, Part::Tool, Part::Target, Part::Imu];

    /// The part's name in a spec and in the layout.
    pub const fn name(self) -> &'static str {
        match self {
            Part::Q => "q",
            Part::Qd => "qd",
            Part::Qdd => "qdd",
            Part::Effort => "effort",
            Part::Mask => "mask",
            Part::Tool => "tool",
            Part::Target => "target",
            Part::Imu => "imu",
            Part::ImuMask => "imu_mask",
            Part::Dh => "dh",
            Part::Information => "information",
        }
    }

    /// The part named `name`, if there is one.
    pub fn from_name(name: &str) -> Option<Part> {
        Part::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Whether the part is 0 or 1 everywhere.
    pub const fn is_mask(self) -> bool {
        matches!(self, Part::Mask | Part::ImuMask)
    }
}

/// One entry of the observation: a part's current value, or what the episode memory keeps of it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Entry {
    /// The part now.
    Now(Part),
    /// The last control samples of the part, oldest first.
    History(Part),
    /// The part's mean over the episode.
    Mean(Part),
    /// The part's root mean square over the episode.
    Rms(Part),
}

impl Entry {
    /// The entry's name in the layout: the part's, or `history.<part>`, `mean.<part>`,
    /// `rms.<part>`.
    pub fn name(self) -> &'static str {
        match self {
            Entry::Now(part) => part.name(),
            Entry::History(part) => memory_name(&HISTORY_NAMES, part),
            Entry::Mean(part) => memory_name(&MEAN_NAMES, part),
            Entry::Rms(part) => memory_name(&RMS_NAMES, part),
        }
    }

    /// The part the entry shows.
    pub fn part(self) -> Part {
        match self {
            Entry::Now(part) | Entry::History(part) | Entry::Mean(part) | Entry::Rms(part) => part,
        }
    }
}

/// Layout names of the memory entries, aligned with [`Part::MEMORABLE`].
const HISTORY_NAMES: [&str; 7] =
    ["history.q", "history.qd", "history.qdd", "history.effort", "history.tool", "history.target", "history.imu"];
const MEAN_NAMES: [&str; 7] = ["mean.q", "mean.qd", "mean.qdd", "mean.effort", "mean.tool", "mean.target", "mean.imu"];
const RMS_NAMES: [&str; 7] = ["rms.q", "rms.qd", "rms.qdd", "rms.effort", "rms.tool", "rms.target", "rms.imu"];

/// The name of memorable `part` in `names`; a part the memory cannot follow never gets a memory
/// entry (the layout refuses it when the spec is read).
fn memory_name(names: &[&'static str; 7], part: Part) -> &'static str {
    let at = Part::MEMORABLE.iter().position(|&p| p == part);
    at.map_or("unmemorable", |i| names[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_memory_names_follow_the_part() {
        for part in Part::ALL {
            assert_eq!(Part::from_name(part.name()), Some(part));
        }
        assert_eq!(Part::from_name("joints"), None);
        for part in Part::MEMORABLE {
            assert_eq!(Entry::History(part).name(), format!("history.{}", part.name()));
            assert_eq!(Entry::Mean(part).name(), format!("mean.{}", part.name()));
            assert_eq!(Entry::Rms(part).name(), format!("rms.{}", part.name()));
        }
    }
}
