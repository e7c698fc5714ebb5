"""Gymnasium-style documentation of Aaria's environments, as Gymnasium's MuJoCo v5 environments
document themselves: the docstrings of ``aaria.AariaEnv``, of ``AariaReach-v0``'s class and of
``aaria.AariaVectorEnv``, and the sections the per-id docstrings share. ``tests/envs/test_env_docstrings.py`` checks them
against the code (layouts, action sizes, arguments, info keys, episode lengths). The identification
and excitation ids have theirs in ``aaria.envs.docs_sysid`` and ``aaria.envs.docs_excite``."""

from __future__ import annotations

RESET_OPTIONS = r"""
## Reset Options
`reset(seed=s)` starts the episode of seed `s`: its robot, initial state, target and sensors come from
separate named random streams of `s` (structure, initial state, task, noise). `reset()` without a seed
draws the episode seed from `np_random`, so the episodes after a `reset(seed=s)` repeat too.
`options` may fix parts of the episode:

| Option         | Type                             | Effect |
|----------------|----------------------------------|--------|
| `"robot"`      | `aaria.Robot`, dict or JSON text | the episode's robot, instead of a draw from the spec |
| `"parameters"` | dict `{path: value}`             | fields of the seed's drawn robot changed |
| `"q"`, `"qd"`  | sequences of floats              | initial joint positions (within limits), velocities |

`"robot"` is a concrete robot, or a randomised robot spec (then drawn with the seed).
`"parameters"` paths are those of the concrete robot JSON (`info["robot"]`), e.g.
`{"joints[0].a": 0.35, "payload.mass": 1.0}`: the robot the seed draws from the spec, with those
fields set to the given values and every other value exactly as drawn; the labels follow. `"q"`
(rad or m) and `"qd"` (rad/s or m/s) have one entry per joint of the robot; a missing one is zeros.
`"robot"` and `"parameters"` cannot be combined, another key raises `aaria.ArgumentError`, and the
robot has at most the env's joint slots of rows (`env.native.joint_slots`, 6 for the shipped specs).
The other draws (target, sensor mounts and noise) still come from the seed; the prior of the
identification task stays the spec's. Options apply to that episode only.
`step()` before the first `reset()`, or after `close()`, raises `aaria.ArgumentError`.
"""

PICKLING = r"""
## Pickling
`pickle` and `copy.deepcopy` restore the exact state: each sub-env's reset (seed, given robot and
initial state) and its state since (joint state, sensors' progress and last readings, observation
memory, estimator), a few KiB however long the episode; the copy's next steps equal the original's
bit for bit.
"""


def section_of(doc: str, title: str) -> str:
    """The text of ``## title`` up to the next ``## `` heading."""
    start = doc.index(f"## {title}\n")
    return doc[start : doc.index("\n## ", start + 3) + 1]


ENV_ARGUMENTS = r"""
| Parameter       | Type                  | Default        | Description |
|-----------------|-----------------------|----------------|-------------|
| `spec`          | **str, Path or dict** | `SPEC_DEFAULT` | a shipped name, a path, JSON or a dict |
| `render_mode`   | **str or None**       | `None`         | `"rgb_array"`, `"human"` or `None` |
| `observation`   | **list, dict or None** | `None`        | part names, or a whole `observation` section |
| `render_width`  | **int**               | `480`          | picture width, px (1 to 8192) |
| `render_height` | **int**               | `480`          | picture height, px (1 to 8192) |
| `camera`        | **dict or None**      | `None`         | `eye`, `target`, `up` (world, m) and `fov_deg` |
| `render_frames` | **bool**              | `False`        | draw each joint's MDH frame |
| `render_imus`   | **bool**              | `False`        | draw the IMUs |
| `step_labels`   | **bool**              | `False`        | every `step`'s `info` holds the labels too |
| `robot`         | **str, dict or None** | `None`         | a preset, or robots drawn around one (below) |

The shipped spec names are `aaria.spec_names()`; docs/spec.md describes the format.
`"rgb_array"` renders `(render_height, render_width, 3)` uint8 frames in Rust, with no display;
`"human"` shows them in a pygame window at `metadata["render_fps"]` (the control rate) and raises
`aaria.NoDisplayError` where no window can open. `camera` is the eye and the point looked at (world
frame, m), the world direction up in the picture and the vertical field of view, degrees; without
one the view frames the robot at the first picture of each episode and keeps it.
`observation=None` keeps the spec's parts; a list of part names replaces them (the spec's
`history` and `statistics` stay); a dict replaces the spec's whole `observation` section
(`parts`, `history`, `statistics`: docs/spec.md). `robot` replaces the spec's robot: a preset
name (`aaria.Robot.presets()`), an `aaria.Robot`, a robot section, or a real robot randomised
per episode, `{"preset": "ur5", "randomise": {"mass": 0.1, "com": 0.005}}` (or `"urdf": path`
with `base`, `tip`; docs/urdf.md); the labels are the drawn robot's exact parameters.
"""

INFO_COMMON = r"""
| Key            | Type           | Content | Reset | Step |
|----------------|----------------|---------|-------|------|
| `"robot"`      | str            | the concrete robot as JSON text: the labels | yes | `step_labels` |
| `"dof"`        | int            | number of joints of the robot | yes | `step_labels` |
| `"target"`     | float64 `(3,)` | the target position, world frame, m | yes | `step_labels` |
| `"imu_mounts"` | dict of arrays | the sensor mounts, one row per sensor slot | yes | `step_labels` |
| `"noise_seed"` | int            | master seed of the sensor noise | yes | `step_labels` |
| `"diverged"`   | bool           | the step diverged (see *Episode End*) | no | yes |
"""

INFO_NOTES = r"""
`aaria.Robot.from_json(info["robot"])` rebuilds the robot (MDH table, joint types, masses, payload).
`"imu_mounts"` holds `"body"` (int64 `(S,)`, -1 for an empty slot), `"position"` (`(S, 3)`, m, in the
body frame) and `"rotation"` (`(S, 3, 3)`, body_R_sensor), S being the sensor slots of the
observation; sensor `k` draws stream `k` of `"noise_seed"`, so a recorded run's noise can be made
again. `"imu_mounts"` and `"noise_seed"` are there when the spec has IMUs.
"""

AARIA_ENV = (
    r"""A random robot manipulator per episode, built from a spec and simulated exactly.

## Description
At every `reset`, `AariaEnv` builds a new serial robot from the randomised robot spec in `spec`
(modified Denavit-Hartenberg rows, joint types, link geometry and density, payload; see
docs/spec.md) and simulates it with articulated-body dynamics in Rust (`simulation.substeps` physics
steps of `simulation.dt` per control step, `"exponential"`, `"rk4"` or `"euler"`). The policy meets a
different body
every episode. The task is the spec's `task.kind`: `"reach"` (move the tool to a target), `"sysid"`
(excite the robot and state estimates of its parameters) or `"excite"` (excite a robot of known
kinematics so that the environment's least-squares estimate identifies it). The registered ids
are subclasses with a shipped spec, documented with index ranges: `Aaria-v0`
(`aaria.AariaSysidEnv`), `Aaria-v1` (`aaria.AariaSysidV1Env`), `AariaExcite-v0`
(`aaria.AariaExciteEnv`) and `AariaReach-v0` (`aaria.AariaReachEnv`).

## Action Space
`Box(-1, 1, (action_dim,), float32)`, padded to the spec's joint slots whatever the robot has (the
most joint rows its robots have, at least 6: 6 for every shipped spec, 7 with `robot="panda"`): 6
entries (one per joint) for `"reach"` and `"excite"`, 19 for `"sysid"` (6 joint entries, then 13
estimates; with n slots, n then 1 + 2n). A
torque-controlled joint's entry is its effort over `action.revolute_effort` (N·m) or
`action.prismatic_effort` (N), plus `g(q)` under `action.gravity_compensation`. A motion-controlled
joint's entry sets its position target, which the joint approaches critically damped at
`action.motion_bandwidth` rad/s over the control step: with `action.motion_targets` = `"absolute"`
-1 and 1 are the ends of the joint's range (its limits within ±`action.revolute_range` rad or
±`action.prismatic_range` m); with `"relative"` the target is the joint's position plus the entry
times `action.revolute_step` / `action.prismatic_step`. Entries are clipped to [-1, 1]; entries past
the robot's joints are ignored. A NaN or infinite entry raises `aaria.NonFiniteError`, a wrong shape
`aaria.ShapeError`; nothing moves then.

## Observation Space
`Box(low, high, (size,), float32)`: named parts, always in this order, the joint parts padded to the
spec's joint slots (6 below; n slots make every 6 an n); `env.layout` maps each part to its
`(start, end)` slice. Every entry is clipped to ±100 (the masks to [0, 1]). The spec's
`observation.parts` or the `observation` argument choose the parts; by
default every available part but `qdd` is there.

| Part       | Size | Observation | Min  | Max | Unit |
|------------|------|-------------|------|-----|------|
| `q`        | 6    | joint positions (0 for padding) | -100 | 100 | rad or m |
| `qd`       | 6    | joint velocities | -100 | 100 | rad/s or m/s |
| `qdd`      | 6    | joint accelerations (not in the default set) | -100 | 100 | rad/s² or m/s² |
| `effort`   | 6    | actuator effort over its action scale | -100 | 100 | 1 |
| `mask`     | 6    | 1 for a joint the robot has, 0 for padding | 0 | 1 | 1 |
| `tool`     | 3    | tool position, world frame | -100 | 100 | m |
| `target`   | 3    | target position, world frame (`"reach"` only) | -100 | 100 | m |
| `imu`      | 36·k | gyro xyz, then accelerometer xyz, per sensor slot | -100 | 100 | rad/s, m/s² |
| `imu_mask` | 6·k  | 1 where a sensor is | 0 | 1 | 1 |
| `dh`       | 34   | the known MDH table (`"excite"` only) | -100 | 100 | rad, m |
| `information` | 66 | how much the data narrowed each parameter (`"excite"`) | 0 | 100 | 1 |

The effort of a motion-controlled joint is the one its motion needs, from hybrid dynamics. There are
k sensor slots per link (the spec's `imu` field; no `imu` parts without it); each reads its own frame,
the accelerometer the specific force. An unknown, unavailable (`target` without the reach task, `imu`
without IMUs) or repeated part raises `aaria.SpecError` with the path `observation.parts[i]`.

## Rewards
***reward*** *=* *task term + control term*, both in `info` after a step, as Gymnasium's MuJoCo
environments report theirs:
- `"reach"`: `info["reward_dist"]` = −(distance of the tool to the target after the step, m);
- `"sysid"`: `info["reward_estimate"]` = −(mean normalised error of the estimates), that is
  −`info["estimate_error"]`;
- `"excite"`: `info["reward_estimate"]` = ln(error before the step / error after it) of the
  environment's least-squares estimate, `info["estimate_error"]` the error after it;
- both: `info["reward_ctrl"]` = −`task.effort_cost` × the mean squared (clipped) action over the
  robot's joints (the first `dof` entries).

## Starting State
Each joint uniform in ±0.1 rad or m (within its limits), at rest; motion-controlled joints are held
there until the first step. The reach target is the tool position at joint values uniform within
each joint's limits and ±1.5. See *Reset Options* for the seeds and for fixing parts of an episode.

## Episode End
### Termination
The environment never terminates.
### Truncation
After `simulation.duration` s, that is `round(duration / (dt · substeps))` control steps
(`gymnasium.make` adds a `TimeLimit` of the same length). A step whose simulation diverges (the
state stops being finite, or the mass matrix becomes singular) is truncated with
`info["diverged"] = True`, and the state is the last finite one: no NaN is ever emitted.

## Info
`reset` returns the episode's labels; `step` returns `"diverged"` and the reward terms (and the
estimate's error), and the labels too with `step_labels=True` (`gymnasium.make(id,
step_labels=True)`); building them every step costs about a tenth of a step.
"""
    + INFO_COMMON
    + INFO_NOTES
    + r"""With `task.kind` `"sysid"` there are also `"parameters"` (float64 `(13,)`, the true values),
`"parameters_mask"` (bool `(13,)`, which exist), `"prior_low"`, `"prior_high"` (float64 `(13,)`) and
`"estimate_error"` (float, of the last step; 0 at reset). With `"excite"` there is
`"estimate_error"` (float, of the current least-squares estimate; the prior's at reset).
"""
    + RESET_OPTIONS
    + PICKLING
    + r"""
## Arguments
```python
import aaria
env = aaria.AariaEnv(spec="aaria-reach-v0", render_mode="rgb_array", observation=["q", "qd", "mask"])
```
"""
    + ENV_ARGUMENTS.replace("SPEC_DEFAULT", '"aaria-reach-v0"')
    + r"""
## Version History
* v0: initial version (aaria 0.1.0): the ids `Aaria-v0` and `AariaReach-v0`.
"""
)

ROBOTS = r"""
## Description
{what}

Every episode builds a new robot from the spec `{spec}` (`python/aaria/specs/{spec}.json`):
{base}, then 5 more joint slots,
each revolute (probability 1/2), prismatic (1/4, limits ±0.3 m) or removed (1/4), so 1 to 6 joints.
The MDH rows are on the thesis's grid: `alpha` ∈ {{0, ±π/2}}, `a` ∈ 0.1–0.5 m and `d` ∈ 0–0.3 m in
steps of 0.05 (`d` = 0 for a prismatic joint, whose variable it is), `theta` = 0; damping 0–1
N·m·s/rad (revolute) or 1–10 N·s/m (prismatic). Each link is a 0.04 × 0.04 m rod along the next
row's `a` and a cylinder of radius 0.02 m along its `d`, of density 1000–8000 kg/m³; the tool row has
`a` ∈ 0.1–0.3 m; a payload of 0–2 kg sits at the tool; gravity is −9.81 m/s² along z. The dynamics
are exact: 4 exponential-integrator steps of 2.5 ms per control step of 0.01 s (the step chosen
by accuracy: one control step is within 6e-5 of each channel's range of an exact integration
under the largest efforts; docs/dynamics.md).
"""

IMU_NOTES = r"""Readings are taken once per control step (100 Hz) from the exact ideal signals, with
the ADIS16485 error model; mounts, misalignments and noise come from the noise stream of the
episode seed."""

AARIA_REACH_V0 = (
    ROBOTS.format(
        what="Reaching with a body that changes every episode: move the tool of a randomly built robot\n"
        "to a random target it can reach. One policy for many bodies.",
        spec="aaria-reach-v0",
        base="a base yaw joint (revolute, vertical axis at the origin: `alpha` = `a` = 0)",
    )
    + r"""Every joint is motion-controlled (`"control": "motion"`, task `"reach"`).

## Action Space
The action space is a `Box(-1, 1, (6,), float32)`: one position target per joint.

| Num | Action | Control Min | Control Max | Unit |
|-----|--------|-------------|-------------|------|
| 0–5 | position target of joint `Num`: -1 and 1 are the ends of its range | -1 | 1 | rad or m |

An entry `a` sets the target `lo + (a + 1)/2 · (hi − lo)` (`action.motion_targets` = `"absolute"`),
`[lo, hi]` being the joint's limits within ±π rad (`action.revolute_range`; the revolute joints here
have no limits) or ±0.5 m (`action.prismatic_range`; the prismatic limits here are ±0.3 m). Over each
control step the joint follows the exact critically damped approach
$\ddot e + 2\omega\dot e + \omega^2 e = 0$ to its target from its current position and velocity,
$\omega$ = `action.motion_bandwidth` = 10 rad/s; the effort that motion needs comes from hybrid
dynamics. Entries past the robot's joints are ignored.

## Observation Space
The observation space is a `Box(low, high, (198,), float32)`, padded to 6 joints, every entry clipped
to ±100 (the masks to [0, 1]); `env.unwrapped.layout` gives the slices.

| Num     | Part       | Observation | Min  | Max | Unit |
|---------|------------|-------------|------|-----|------|
| 0–5     | `q`        | position of joint `Num` (0 for padding) | -100 | 100 | rad or m |
| 6–11    | `qd`       | velocity of joint `Num − 6` | -100 | 100 | rad/s or m/s |
| 12–17   | `effort`   | effort joint `Num − 12` needs, over 20 N·m or 100 N | -100 | 100 | 1 |
| 18–23   | `mask`     | 1 if the robot has joint `Num − 18`, 0 for padding | 0 | 1 | 1 |
| 24–26   | `tool`     | tool position x, y, z, world frame | -100 | 100 | m |
| 27–29   | `target`   | target position x, y, z, world frame | -100 | 100 | m |
| 30–173  | `imu`      | 6 link slots × 4 sensors × (gyro xyz, accel xyz) | -100 | 100 | rad/s, m/s² |
| 174–197 | `imu_mask` | 1 where a sensor is, per link slot and sensor | 0 | 1 | 1 |

The effort is the one the joint's motion needs (hybrid dynamics, damping acting) over 20 N·m
(revolute) or 100 N (prismatic). The IMUs (spec field `imu`: preset `adis16485`, placement
`fractions`) are the thesis's four sensors per link at 10, 40, 60 and 90 % of its length. Entry
`30 + 24·link + 6·sensor + c` is channel `c` of a sensor (0–2 angular rate about its x, y, z axes,
3–5 specific force along them, in the sensor's own, slightly misaligned frame) and
`174 + 4·link + sensor` its mask entry.
"""
    + IMU_NOTES
    + r"""
The IMUs carry nothing a reaching policy needs: `observation=["q", "qd", "mask", "tool", "target"]`
learns faster (docs/envs.md).

## Rewards
The total reward is: ***reward*** *=* *reward_dist + reward_ctrl*, both in `info`.

- *reward_dist* = $-\lVert p_\text{tool} - p_\text{target}\rVert_2$: minus the distance of the tool
  to the target after the step, m.
- *reward_ctrl* = $-c\,\frac{1}{n}\sum_{k<n} a_k^2$ with $c$ = `task.effort_cost` = 0.01 and $n$ the
  robot's joints (`info["dof"]`): how far the targets are from the middle of their ranges.

## Starting State
Each joint uniform in ±0.1 rad or m (within its limits), at rest, held there until the first step.
The target is the tool position at joint values uniform within the limits and ±1.5 (±1.5 rad for a
revolute joint, ±0.3 m for a prismatic one), so the robot can reach it; it stays for the episode.
Robot, initial state, target and sensors come from separate named random streams of the episode
seed (structure, initial state, task, noise). See *Reset Options* to fix the robot, some of its
parameters or the initial state.

## Episode End
### Termination
The environment never terminates (reaching the target does not end the episode).
### Truncation
After `simulation.duration` = 2 s: 200 steps (control steps of 0.01 s, 4 × 2.5 ms exponential
integrator steps each).
A step whose simulation diverges is truncated with `info["diverged"] = True` and the last finite
state; no NaN is ever emitted.

## Info
"""
    + INFO_COMMON
    + r"""| `"reward_dist"` | float          | the task's reward term | no | yes |
| `"reward_ctrl"` | float          | the control cost term | no | yes |
"""
    + INFO_NOTES
    + r"""Here `"imu_mounts"` has 24 rows (6 link slots × 4 sensors).
"""
    + RESET_OPTIONS
    + PICKLING
    + r"""
## Arguments
```python
import gymnasium as gym
import aaria
env = gym.make("AariaReach-v0", observation=["q", "qd", "mask", "tool", "target"])
```
"""
    + ENV_ARGUMENTS.replace("SPEC_DEFAULT", '"aaria-reach-v0"')
    + r"""
## Version History
* v0: initial version (aaria 0.1.0, spec `aaria-reach-v0`). While at v0 in this repository the
  task changed once: it was torque-controlled (20 N·m at action 1, 5 s episodes), which PPO did not
  learn, and became motion-controlled with a base yaw joint and 2 s episodes.
  Then its physics step became 4 × 2.5 ms (from 10 × 1 ms, 2026-12-17), chosen by accuracy: each
  control step within 6e-5 of the exact motion's range (docs/dynamics.md); and `step`'s info holds
  the labels only with `step_labels=True`.
"""
)

AARIA_VECTOR_ENV = r"""`num_envs` Aaria environments stepped together in native code.

## Description
`AariaVectorEnv` is the native batch behind `gymnasium.make_vec(id, num_envs=n)` for both ids: one
Rust batch steps every sub-env in parallel (rayon) into one preallocated buffer, with no Python loop
over the sub-envs and no subprocesses; results do not depend on the number of threads. Each sub-env
behaves as an `aaria.AariaEnv` of the same spec (see its docstring for the spaces and the reward).

Sub-env `i` reset with seed `s + i` equals `AariaEnv` reset with seed `s + i`, step for step and
across autoresets: `reset(seed=s)` seeds sub-env `i` with `s + i`, and its own generator, from which
its later episodes draw their seeds as `AariaEnv` draws from `np_random`. `reset(seed=[s0, s1, ...])`
gives each sub-env its seed (`None`: drawn).

## Spaces
`single_observation_space` and `single_action_space` are those of `AariaEnv`; `observation_space`
is `Box(..., (num_envs, size), float32)`, `action_space` is `Box(-1, 1, (num_envs, action_dim),
float32)`. `env.layout` gives the observation's `(start, end)` slices.

## Autoreset
`autoreset_mode` (also `metadata["autoreset_mode"]`) is a `gymnasium.vector.AutoresetMode`:

| Mode                  | After a sub-env ends |
|-----------------------|----------------------|
| `NEXT_STEP` (default) | the next `step` resets it instead of stepping it |
| `SAME_STEP`           | the same `step` resets it; its last observation goes into `infos` |
| `DISABLED`            | `step` raises `aaria.ArgumentError` until it is reset |

Under `NEXT_STEP` the sub-env's action in that step is ignored, and it returns the new episode's
first observation, reward 0 and `terminated` = `truncated` = False; this equals
`make_vec(..., vectorization_mode="sync")` step for step. Under `SAME_STEP` the returned observation
is the new episode's; the last one is in `infos["final_obs"]` (mask `infos["_final_obs"]`), and
`infos["final_info"]` (mask `infos["_final_info"]`) is there but empty. Under `DISABLED` reset the
finished sub-envs with `options={"reset_mask": ...}`.

## Reset Options
`options["reset_mask"]`: a bool array of shape `(num_envs,)`, the sub-envs to reset (the others are
left as they are; all False is an error). The options of `AariaEnv.reset` (`"robot"`,
`"parameters"`, `"q"`, `"qd"`) are taken too and apply to every sub-env this call resets (choose
them with `reset_mask`; `"q"` and `"qd"` need each of those robots to have that many joints).
Autoresets draw from the spec again.

## Info
`step`'s `infos` hold the task's reward terms (`"reward_dist"` for reach or `"reward_estimate"` for
sysid and excite, and `"reward_ctrl"`) as float64 arrays of shape `(num_envs,)`, each with a bool
mask under its name with a leading underscore (`infos["_reward_ctrl"]`) saying which sub-envs have
the entry (those that stepped: under `NEXT_STEP` a sub-env reset instead has False and 0), as
`gymnasium.vector` aggregates the infos of its sub-envs; the identification and excitation tasks
add `"estimate_error"` (and its mask); `estimator(i)` gives sub-env `i`'s least-squares estimate
(excitation task; `None` otherwise). `labels(i)` gives sub-env `i`'s labels as the single env's
`info`: its robot, `dof`,
`target`, and for identification `parameters`, `parameters_mask`, `prior_low`, `prior_high`.

## Rendering
`render_mode` is `None` or `"rgb_array"`; `render()` then gives a tuple of one `(480, 480, 3)` uint8
frame per sub-env, each framing its robot. `metadata["render_fps"]` is the control rate.

## Arguments
```python
import gymnasium as gym
import aaria
venv = gym.make_vec("AariaReach-v0", num_envs=256)                 # this class
venv = aaria.AariaVectorEnv(64, "aaria-v0", autoreset_mode="SameStep")
```

| Parameter           | Type                     | Default                   | Description |
|---------------------|--------------------------|---------------------------|-------------|
| `num_envs`          | **int**                  | `1`                       | number of sub-envs |
| `spec`              | **str, Path or dict**    | `"aaria-reach-v0"`        | the spec, as for `AariaEnv` |
| `max_episode_steps` | **int or None**          | `None`                    | the spec's episode length |
| `render_mode`       | **str or None**          | `None`                    | `None` or `"rgb_array"` |
| `autoreset_mode`    | **AutoresetMode or str** | `AutoresetMode.NEXT_STEP` | see *Autoreset* |
| `observation`       | **list[str] or None**    | `None`                    | the parts, as for `AariaEnv` |
| `robot`             | **str, dict or None**    | `None`                    | the robot, as for `AariaEnv` |

`max_episode_steps` is what `make_vec` passes: given, it must equal the spec's episode length (it
cannot change it). `autoreset_mode` takes the mode or its value (`"NextStep"`, `"SameStep"`,
`"Disabled"`).

## Version History
* v0: initial version (aaria 0.1.0).
"""
