//! Names, units and positions of a dataset's channels and labels.

/// One channel of a dataset record.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// `"{copy}.{quantity}{joint}"` (`ramp.tau0`, `ramp.q0`, …) or
    /// `"{copy}.imu{slot}.{gyro|accel}_{x|y|z}"`.
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
}

/// Joint quantities per copy, in channel order, with their units.
pub const JOINT_QUANTITIES: [(&str, &str); 4] =
    [("tau", "N·m or N"), ("q", "rad or m"), ("qd", "rad/s or m/s"), ("qdd", "rad/s² or m/s²")];

/// Channel layout: per copy, `4·joints` joint channels, `6·imu_slots` IMU channels, then the
/// tool position's 3 channels when recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelLayout {
    /// Joint slots (the spec's joint rows, at most 6).
    pub joints: usize,
    /// IMU slots per copy (`joints · sensors per link`, 0 without IMUs).
    pub imu_slots: usize,
    /// Whether each copy records the tool position.
    pub tool: bool,
    /// Copy names.
    pub copies: Vec<String>,
    /// Every channel, in order.
    pub channels: Vec<Channel>,
}

impl ChannelLayout {
    /// The layout of `copies` with `joints` joint slots, `imu_slots` IMU slots and, if `tool`,
    /// the tool position per copy.
    pub fn new(copies: Vec<String>, joints: usize, imu_slots: usize, tool: bool) -> Self {
        let mut channels = Vec::new();
        for copy in &copies {
            for (quantity, unit) in JOINT_QUANTITIES {
                for k in 0..joints {
                    channels.push(Channel { name: format!("{copy}.{quantity}{k}"), unit });
                }
            }
            for s in 0..imu_slots {
                for (kind, unit) in [("gyro", "rad/s"), ("accel", "m/s²")] {
                    for axis in ["x", "y", "z"] {
                        channels.push(Channel { name: format!("{copy}.imu{s}.{kind}_{axis}"), unit });
                    }
                }
            }
            if tool {
                for axis in ["x", "y", "z"] {
                    channels.push(Channel { name: format!("{copy}.tool_{axis}"), unit: "m" });
                }
            }
        }
        Self { joints, imu_slots, tool, copies, channels }
    }

    /// Channels per copy.
    pub fn per_copy(&self) -> usize {
        4 * self.joints + 6 * self.imu_slots + 3 * usize::from(self.tool)
    }

    /// Index of quantity `q` (0 tau, 1 q, 2 qd, 3 qdd) of joint `k` in copy `c`.
    pub fn joint_channel(&self, c: usize, q: usize, k: usize) -> usize {
        c * self.per_copy() + q * self.joints + k
    }

    /// Index of the first (gyro x) channel of IMU slot `s` in copy `c`.
    pub fn imu_channel(&self, c: usize, s: usize) -> usize {
        c * self.per_copy() + 4 * self.joints + 6 * s
    }

    /// Index of the tool's x channel in copy `c` (y and z follow), when the layout has it.
    pub fn tool_channel(&self, c: usize) -> Option<usize> {
        self.tool.then(|| c * self.per_copy() + 4 * self.joints + 6 * self.imu_slots)
    }
}

/// Whether a label is stored as integers or floats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LabelKind {
    /// int64.
    Int,
    /// float64.
    Float,
}

/// One label: a fixed-shape array per episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Name.
    pub name: &'static str,
    /// Shape per episode.
    pub shape: Vec<usize>,
    /// Storage.
    pub kind: LabelKind,
    /// SI unit (or "" for counts and codes).
    pub unit: &'static str,
    /// Offset in the per-episode buffer of its kind.
    pub offset: usize,
}

impl Label {
    /// Values per episode.
    pub fn size(&self) -> usize {
        self.shape.iter().product()
    }
}

/// Every label of a dataset, with offsets into one int and one float buffer per episode.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelLayout {
    /// The labels, in order.
    pub labels: Vec<Label>,
    /// Int values per episode.
    pub ints: usize,
    /// Float values per episode.
    pub floats: usize,
}

impl LabelLayout {
    /// The labels of robots with `j` joint slots and `imu_slots` IMU slots.
    pub fn new(j: usize, imu_slots: usize) -> Self {
        use LabelKind::{Float, Int};
        let mut entries: Vec<(&'static str, Vec<usize>, LabelKind, &'static str)> = vec![
            ("seed", vec![], Int, ""),
            ("noise_seed", vec![], Int, ""),
            ("dof", vec![], Int, ""),
            ("diverged", vec![], Int, ""),
            ("joint_type", vec![j], Int, "0 none, 1 revolute, 2 prismatic, 3 fixed"),
            ("motion_controlled", vec![j], Int, ""),
            ("alpha", vec![j], Float, "rad"),
            ("a", vec![j], Float, "m"),
            ("theta", vec![j], Float, "rad"),
            ("d", vec![j], Float, "m"),
            ("length", vec![j], Float, "m"),
            ("mass", vec![j], Float, "kg"),
            ("com", vec![j, 3], Float, "m"),
            ("inertia", vec![j, 3, 3], Float, "kg·m²"),
            ("axis_inertia", vec![j], Float, "kg·m² or kg"),
            ("density", vec![j], Float, "kg/m³"),
            ("damping", vec![j], Float, "N·m·s/rad or N·s/m"),
            ("friction", vec![j], Float, "N·m or N"),
            ("tool", vec![4], Float, "rad, m, rad, m"),
            ("payload_mass", vec![], Float, "kg"),
            ("payload_com", vec![3], Float, "m"),
            ("gravity", vec![3], Float, "m/s²"),
        ];
        if imu_slots > 0 {
            entries.push(("imu_mask", vec![imu_slots], Int, ""));
            entries.push(("imu_position", vec![imu_slots, 3], Float, "m"));
        }
        let (mut ints, mut floats) = (0, 0);
        let labels = entries
            .into_iter()
            .map(|(name, shape, kind, unit)| {
                let size: usize = shape.iter().product();
                let counter = if kind == Int { &mut ints } else { &mut floats };
                let offset = *counter;
                *counter += size;
                Label { name, shape, kind, unit, offset }
            })
            .collect();
        Self { labels, ints, floats }
    }

    /// The label called `name`.
    pub fn get(&self, name: &str) -> &Label {
        self.labels.iter().find(|l| l.name == name).expect("a label of the layout")
    }
}
