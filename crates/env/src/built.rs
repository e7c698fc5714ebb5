//! What a spec builds before any environment — its environment settings, IMU setup, robot spec,
//! task prior and observation layout, after every check — made once per process per spec text.
//! A batch of a spec seen before (each `gym.make`, every sub-env of a Python vector env) skips
//! the parse and the checks, which cost tens of milliseconds: the identification prior draws
//! [`crate::task::sysid::PRIOR_DRAWS`] robots, the choice check draws every alternative.

use crate::config::{EnvConfig, TaskConfig};
use crate::observation::{ObsConfig, ObsLayout};
use crate::sim::Shared;
use crate::task::excite::Nominal;
use crate::task::sysid::Prior;
use aaria_robot::NoLoadSpeed;
use aaria_robot::{ImuConfig, RobotSpec, SensorSetup, SpecError, SpecFile};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};

/// A spec's build: its robot spec and what its environments share (both immutable).
#[derive(Clone, Debug)]
pub(crate) struct Built {
    pub(crate) robots: Arc<RobotSpec>,
    pub(crate) shared: Arc<Shared>,
}

/// Builds kept, the most recently used last; past this many the least recently used goes.
const KEPT: usize = 16;

/// The builds of the specs seen last, by their exact JSON text. A spec that fails to build is
/// not kept: it fails again, with the same error, each time.
static BUILDS: Mutex<VecDeque<(String, Built)>> = Mutex::new(VecDeque::new());

/// The build of `spec` (JSON text): the kept one when this text was built before, else a new
/// one, kept. Two threads building the same new text at once both build it (the same build).
pub(crate) fn built(spec: &str) -> Result<Built, SpecError> {
    let kept = || BUILDS.lock().unwrap_or_else(PoisonError::into_inner);
    {
        let mut builds = kept();
        if let Some(i) = builds.iter().position(|(text, _)| text == spec) {
            let entry = builds.remove(i).expect("found");
            let build = entry.1.clone();
            builds.push_back(entry);
            return Ok(build);
        }
    }
    let build = build(spec)?;
    let mut builds = kept();
    if builds.len() == KEPT {
        builds.pop_front();
    }
    builds.push_back((spec.to_string(), build.clone()));
    Ok(build)
}

/// Parses and checks `spec` and builds what its environments share.
fn build(spec: &str) -> Result<Built, SpecError> {
    let file = SpecFile::parse(spec)?;
    let config = EnvConfig::from_file(&file)?;
    aaria_robot::check_choices_of(file.document())?;
    let sensors = ImuConfig::from_file(&file)?.map(|c| SensorSetup::new(&c)).transpose()?;
    let robots = Arc::new(RobotSpec::from_file(&file)?);
    let slots = robots.joint_slots()?;
    let identifies = matches!(config.task, TaskConfig::Sysid { .. } | TaskConfig::Active { .. });
    let prior = identifies.then(|| Prior::from_robots(&robots, slots)).transpose()?;
    let motors = motors_of(&config.task, &file)?;
    let nominal =
        matches!(config.task, TaskConfig::Excite { .. }).then(|| Nominal::from_robots(&robots)).transpose()?;
    let per_link = sensors.as_ref().map(|s| s.per_link);
    let layout = ObsLayout::new(&config.task, per_link, slots, &ObsConfig::from_file(&file)?)?;
    Ok(Built { robots, shared: Arc::new(Shared { config, sensors, prior, nominal, motors, layout }) })
}

/// The motors of the active task (its spec must name their no-load speeds); the other tasks
/// drive their joints as ideal effort sources.
fn motors_of(task: &TaskConfig, file: &SpecFile) -> Result<Option<NoLoadSpeed>, SpecError> {
    if !matches!(task, TaskConfig::Active { .. }) {
        return Ok(None);
    }
    let message = "the active task drives its joints through motors: give their no-load speeds";
    NoLoadSpeed::from_file(file)?.map(Some).ok_or_else(|| SpecError::invalid("excitation.no_load_speed", message))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = include_str!("../../../python/aaria/specs/aaria-v1.json");

    /// One test (the builds are the process's): a spec is built once, a bad one refused each
    /// time, and the least recently used build goes first.
    #[test]
    fn a_spec_is_built_once_and_a_bad_one_every_time() {
        let (first, again) = (built(SPEC).expect("builds"), built(SPEC).expect("builds"));
        assert!(Arc::ptr_eq(&first.shared, &again.shared) && Arc::ptr_eq(&first.robots, &again.robots));
        let fresh = build(SPEC).expect("builds");
        assert_eq!(format!("{:?}", fresh.shared), format!("{:?}", first.shared), "the kept build is a fresh one");
        let bad = SPEC.replacen("\"task\"", "\"tusk\"", 1);
        for _ in 0..2 {
            assert!(built(&bad).is_err(), "a bad spec is refused each time");
        }
        // Least recently used, not first in: `texts[0]` used again before the cache fills stays,
        // `texts[1]` goes (distinct texts of the same spec: trailing spaces).
        let texts: Vec<String> = (0..=KEPT).map(|i| format!("{}{}", SPEC, " ".repeat(i + 1))).collect();
        let kept: Vec<Built> = texts[..KEPT - 1].iter().map(|t| built(t).expect("builds")).collect();
        built(&texts[0]).expect("builds");
        for text in &texts[KEPT - 1..] {
            built(text).expect("builds");
        }
        assert!(Arc::ptr_eq(&kept[0].shared, &built(&texts[0]).expect("builds").shared), "used last: kept");
        assert!(!Arc::ptr_eq(&kept[1].shared, &built(&texts[1]).expect("builds").shared), "least recent: made again");
    }
}
