"""The Gymnasium-style docstrings of the identification ids ``Aaria-v0`` (``aaria.AariaSysidEnv``)
and ``Aaria-v1`` (``aaria.AariaSysidV1Env``), checked against the code by ``tests/envs/test_env_docstrings.py``."""

from __future__ import annotations

from aaria.envs.docs import ENV_ARGUMENTS, IMU_NOTES, INFO_COMMON, INFO_NOTES, PICKLING, RESET_OPTIONS, ROBOTS, section_of

AARIA_V0 = (
    ROBOTS.format(
        what="Active system identification: the agent drives a robot it has never seen and, at every\n"
        "step, states its current estimate of the robot's payload mass, link masses and link lengths.",
        spec="aaria-v0",
        base="a revolute base joint",
    )
    + r"""Every joint is torque-controlled (task `"sysid"`).

## Action Space
The action space is a `Box(-1, 1, (19,), float32)`: 6 excitation efforts, then 13 estimates.

| Num   | Action | Control Min | Control Max | Unit |
|-------|--------|-------------|-------------|------|
| 0–5   | effort of joint `Num` over 20 N·m (revolute) or 100 N (prismatic) | -1 | 1 | N·m or N |
| 6     | estimate of the payload mass | -1 | 1 | kg |
| 7–12  | estimate of the mass of link `Num − 7` | -1 | 1 | kg |
| 13–18 | estimate of the length of link `Num − 13` | -1 | 1 | m |

Link `j` is the body joint `j` moves; its length is the absolute value of the `a` of the next MDH
row (of the tool row for the last joint). There is **no** gravity compensation
(`action.gravity_compensation` is false): it would give the masses away through the effort channel.
An estimate `a` stands for `lo + (a + 1)/2 · (hi − lo)` over its prior range
`[info["prior_low"][k], info["prior_high"][k]]` (k = Num − 6): the range of that quantity over 512
robots drawn from the spec, pooled over the links, here 0–2 kg (payload), 0.16–9.3 kg (link masses)
and 0.1–0.5 m (link lengths). Entries past the robot's joints are ignored; so are the estimates of
quantities the robot does not have (`info["parameters_mask"]`).

## Observation Space
The observation space is a `Box(low, high, (111,), float32)`, padded to 6 joints, every entry clipped
to ±100 (the masks to [0, 1]); `env.unwrapped.layout` gives the slices.

| Num    | Part       | Observation | Min  | Max | Unit |
|--------|------------|-------------|------|-----|------|
| 0–5    | `q`        | position of joint `Num` (0 for padding) | -100 | 100 | rad or m |
| 6–11   | `qd`       | velocity of joint `Num − 6` | -100 | 100 | rad/s or m/s |
| 12–17  | `effort`   | applied effort of joint `Num − 12` over its scale | -100 | 100 | 1 |
| 18–23  | `mask`     | 1 if the robot has joint `Num − 18`, 0 for padding | 0 | 1 | 1 |
| 24–26  | `tool`     | tool position x, y, z, world frame | -100 | 100 | m |
| 27–98  | `imu`      | 6 link slots × 2 sensors × (gyro xyz, accel xyz) | -100 | 100 | rad/s, m/s² |
| 99–110 | `imu_mask` | 1 where a sensor is, per link slot and sensor | 0 | 1 | 1 |

The applied effort over its scale is the clipped action entry. The IMUs (spec field `imu`: preset
`adis16485`, placement `distances`, values 0.05 and 0.1) sit 0.05 m and 0.1 m from the joint along
every link, whatever its length, so their layout does not leak the link length. Entry
`27 + 12·link + 6·sensor + c` is channel `c` of a sensor (0–2 angular rate about its x, y, z axes,
3–5 specific force along them, in the sensor's own, slightly misaligned frame: 1 g at rest) and
`99 + 2·link + sensor` its mask entry.
"""
    + IMU_NOTES
    + r"""
`observation=["imu", "imu_mask", "mask"]` makes the task IMU-only.

## Rewards
The total reward is: ***reward*** *=* *reward_estimate + reward_ctrl*, both in `info`.

- *reward_estimate* = $-\frac{1}{K}\sum_k \frac{|\hat{p}_k - p_k|}{\mathrm{hi}_k - \mathrm{lo}_k}$:
  minus the mean normalised error of the decoded estimates $\hat p$ against the true values $p$
  (`info["parameters"]`) over the $K$ quantities the robot has (`info["parameters_mask"]`: the
  payload, and a mass and a length per joint). It is 0 for exact estimates and equals
  −`info["estimate_error"]`; always stating the middle of the prior scores about −0.27 a step.
- *reward_ctrl* = $-c\,\frac{1}{n}\sum_{k<n} a_k^2$ with $c$ = `task.effort_cost` = 0.01 and $n$ the
  robot's joints (`info["dof"]`): only the excitation entries count.

## Starting State
Each joint uniform in ±0.1 rad or m (within its limits), at rest. The robot comes from the structure
stream, the initial state from the initial-state stream and the sensors from the noise stream of the
episode seed. `info["target"]` is drawn as in `AariaReach-v0` but plays no part in this task. See
*Reset Options* to fix the robot, some of its parameters or the initial state.

## Episode End
### Termination
The environment never terminates.
### Truncation
After `simulation.duration` = 5 s: 500 steps (control steps of 0.01 s, 4 × 2.5 ms exponential
integrator steps each).
A step whose simulation diverges is truncated with `info["diverged"] = True` and the last finite
state; no NaN is ever emitted.

## Info
"""
    + INFO_COMMON
    + r"""| `"parameters"`      | float64 `(13,)` | the true values, as action entries 6–18 | yes | `step_labels` |
| `"parameters_mask"` | bool `(13,)`    | which of them the robot has | yes | `step_labels` |
| `"prior_low"`       | float64 `(13,)` | the low end of each estimate's prior range | yes | `step_labels` |
| `"prior_high"`      | float64 `(13,)` | the high end of each estimate's prior range | yes | `step_labels` |
| `"estimate_error"`  | float           | the last step's normalised estimate error | yes | yes |
| `"reward_estimate"` | float           | the task's reward term | no | yes |
| `"reward_ctrl"`     | float           | the control cost term | no | yes |
"""
    + INFO_NOTES
    + r"""Here `"imu_mounts"` has 12 rows (6 link slots × 2 sensors).
"""
    + RESET_OPTIONS
    + PICKLING
    + r"""
## Arguments
```python
import gymnasium as gym
import aaria
env = gym.make("Aaria-v0", observation=["imu", "imu_mask", "mask"], render_mode="rgb_array")
```
"""
    + ENV_ARGUMENTS.replace("SPEC_DEFAULT", '"aaria-v0"')
    + r"""
## Version History
* v0: initial version (aaria 0.1.0, spec `aaria-v0`).
  While at v0 its physics step became 4 × 2.5 ms (from 10 × 1 ms, 2026-12-17), chosen by accuracy:
  each control step within 6e-5 of the exact motion's range (docs/dynamics.md); and `step`'s info
  holds the labels only with `step_labels=True`.
"""
)


_V0_OBSERVATION = section_of(AARIA_V0, "Observation Space")

_V1_OBSERVATION = (
    _V0_OBSERVATION.replace("`Box(low, high, (111,), float32)`", "`Box(low, high, (297,), float32)`")
    .replace(
        "| 99–110 | `imu_mask` | 1 where a sensor is, per link slot and sensor | 0 | 1 | 1 |\n",
        """| 99–110 | `imu_mask` | 1 where a sensor is, per link slot and sensor | 0 | 1 | 1 |
| 111–116 | `mean.q`      | mean of `q` over every step since the reset | -100 | 100 | rad or m |
| 117–122 | `mean.qd`     | mean of `qd` | -100 | 100 | rad/s or m/s |
| 123–128 | `mean.effort` | mean of `effort` | -100 | 100 | 1 |
| 129–131 | `mean.tool`   | mean of `tool` | -100 | 100 | m |
| 132–203 | `mean.imu`    | mean of every `imu` channel | -100 | 100 | rad/s, m/s² |
| 204–209 | `rms.q`       | root mean square of `q` over every step since the reset | 0 | 100 | rad or m |
| 210–215 | `rms.qd`      | root mean square of `qd` | 0 | 100 | rad/s or m/s |
| 216–221 | `rms.effort`  | root mean square of `effort` | 0 | 100 | 1 |
| 222–224 | `rms.tool`    | root mean square of `tool` | 0 | 100 | m |
| 225–296 | `rms.imu`     | root mean square of every `imu` channel | 0 | 100 | rad/s, m/s² |
""",
    )
    .replace(
        '`observation=["imu", "imu_mask", "mask"]` makes the task IMU-only.',
        """The running statistics (spec field `observation.statistics`) are over the samples of the reset
and of every step since, each in its part's units: what a memoryless policy needs to accumulate
evidence of the masses and lengths (how hard the robot is to accelerate, where the tool goes, what
the accelerometers feel), which one instant does not show. They restart at every reset.
`observation=["imu", "imu_mask", "mask"]` makes the task IMU-only (the statistics stay).""",
    )
)

_V1_BASELINES = r"""
## Baselines
Last-step normalised error on the 256 held-out robots (env seeds 50 000–50 255;
`aaria.leaderboards.sysid.score`,
`python benches/sysid.py`; docs/envs.md has every group and the wall times):

| Method | Overall error |
|--------|---------------|
| prior's middle (no excitation) | 0.269 |
| random actions | 0.353 |
| supervised MLP on passive `aaria generate` records | 0.186 |
| PPO `MlpPolicy`, 2 M steps (two seeds) | 0.236 / 0.242 |
| RecurrentPPO on `Aaria-v0`, 200 k steps | 0.256 |
"""

AARIA_V1 = (
    AARIA_V0.replace(_V0_OBSERVATION, _V1_OBSERVATION)
    .replace('gym.make("Aaria-v0"', 'gym.make("Aaria-v1"')
    .replace("`aaria-v0` (`python/aaria/specs/aaria-v0.json`)", "`aaria-v1` (`python/aaria/specs/aaria-v1.json`)")
    .replace(
        "* v0: initial version (aaria 0.1.0, spec `aaria-v0`).",
        """* v1: the observation adds the running mean and root mean square of `q`, `qd`, `effort`, `tool`
  and `imu` over the episode (297 values; spec `aaria-v1`): with them an `MlpPolicy` identifies
  (docs/envs.md, the leaderboard). Robots, actions, reward and episodes are v0's (its physics
  step stays the 1 ms of before 2026-12-17, with which its leaderboard was measured).
* v0: initial version (aaria 0.1.0, spec `aaria-v0`): the observation of one instant (111 values),
  from which PPO learns only to state the prior's middle. Still registered.""",
    )
    .replace('| `spec`          | **str, Path or dict** | `"aaria-v0"`', '| `spec`          | **str, Path or dict** | `"aaria-v1"`')
    # Its leaderboard and learning test were measured at the 1 ms step; choosing its step by
    # accuracy as v0's (docs/dynamics.md) waits for the leaderboard to be run again.
    .replace(
        "are exact: 4 exponential-integrator steps of 2.5 ms per control step of 0.01 s (the step chosen\nby accuracy",
        "are exact: 10 exponential-integrator steps of 1 ms per control step of 0.01 s (v0 steps 2.5 ms,\nchosen by accuracy",
    )
    .replace("4 × 2.5 ms exponential\nintegrator steps each)", "10 × 1 ms exponential\nintegrator steps each, the step its leaderboard was measured with)")
    .replace("\n## Info\n", _V1_BASELINES + "\n## Info\n", 1)
)
