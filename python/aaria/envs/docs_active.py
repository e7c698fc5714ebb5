"""The Gymnasium-style docstring of ``AariaActive-v0`` (``aaria.AariaActiveEnv``), checked against
the code by ``tests/envs/test_env_docstrings.py`` as the other ids' are."""

from __future__ import annotations

from aaria.envs.docs import ENV_ARGUMENTS, IMU_NOTES, INFO_COMMON, INFO_NOTES, PICKLING, RESET_OPTIONS, ROBOTS, section_of
from aaria.envs.docs_sysid import AARIA_V0

AARIA_ACTIVE_V0 = (
    ROBOTS.format(
        what="Active identification for a learned estimator (as ASID chooses the excitation for its\n"
        "identifier): the agent only chooses the torques; an estimator outside the environment reads\n"
        "the episode's record at its end and states the robot's payload mass, link masses and link\n"
        "lengths. `aaria.active.ActiveReward` (and `aaria.active.make_vec_env` for SB3) adds its\n"
        "improvement over the prior's middle to the reward of the episode's last step.",
        spec="aaria-active-v0",
        base="a revolute base joint",
    )
    + r"""Every joint is torque-controlled (task `"active"`) through a motor: the robots are those of
`Aaria-v0`, each joint driven as the datasets drive theirs (spec `excitation.no_load_speed`:
2π rad/s and 1 m/s). A joint commanded `a·E` receives `a·E − (E/ω₀)·q̇`, so a light link cannot be
spun up without limit and the records stay within an actuated arm's ranges.

## Action Space
The action space is a `Box(-1, 1, (6,), float32)`: the motor commands, nothing else.

| Num | Action | Control Min | Control Max | Unit |
|-----|--------|-------------|-------------|------|
| 0–5 | command of joint `Num`'s motor over 20 N·m (revolute) or 100 N (prismatic) | -1 | 1 | N·m or N |

`E` = 20 N·m or 100 N is the motor's stall effort, `ω₀` its no-load speed. There is no gravity
compensation (`action.gravity_compensation` is false). Entries past the robot's joints are ignored.

## Observation Space
The observation space is a `Box(low, high, (303,), float32)`, padded to 6 joints, every entry clipped
to ±100 (the masks to [0, 1]); `env.unwrapped.layout` gives the slices.

| Num     | Part          | Observation | Min  | Max | Unit |
|---------|---------------|-------------|------|-----|------|
| 0–5     | `q`           | position of joint `Num` (0 for padding) | -100 | 100 | rad or m |
| 6–11    | `qd`          | velocity of joint `Num − 6` | -100 | 100 | rad/s or m/s |
| 12–17   | `qdd`         | acceleration of joint `Num − 12` | -100 | 100 | rad/s² or m/s² |
| 18–23   | `effort`      | effort joint `Num − 18` receives, over its scale | -100 | 100 | 1 |
| 24–29   | `mask`        | 1 if the robot has joint `Num − 24`, 0 for padding | 0 | 1 | 1 |
| 30–32   | `tool`        | tool position x, y, z, world frame | -100 | 100 | m |
| 33–104  | `imu`         | 6 link slots × 2 sensors × (gyro xyz, accel xyz) | -100 | 100 | rad/s, m/s² |
| 105–116 | `imu_mask`    | 1 where a sensor is, per link slot and sensor | 0 | 1 | 1 |
| 117–122 | `mean.q`      | mean of `q` over every step since the reset | -100 | 100 | rad or m |
| 123–128 | `mean.qd`     | mean of `qd` | -100 | 100 | rad/s or m/s |
| 129–134 | `mean.effort` | mean of `effort` | -100 | 100 | 1 |
| 135–137 | `mean.tool`   | mean of `tool` | -100 | 100 | m |
| 138–209 | `mean.imu`    | mean of every `imu` channel | -100 | 100 | rad/s, m/s² |
| 210–215 | `rms.q`       | root mean square of `q` over every step since the reset | 0 | 100 | rad or m |
| 216–221 | `rms.qd`      | root mean square of `qd` | 0 | 100 | rad/s or m/s |
| 222–227 | `rms.effort`  | root mean square of `effort` | 0 | 100 | 1 |
| 228–230 | `rms.tool`    | root mean square of `tool` | 0 | 100 | m |
| 231–302 | `rms.imu`     | root mean square of every `imu` channel | 0 | 100 | rad/s, m/s² |

The effort a joint receives is its command less the motor's back-EMF at the step's end velocity,
`a − q̇/ω₀` over the scale. The IMUs are `Aaria-v0`'s (0.05 m and 0.1 m from the joint along every
link); entry `33 + 12·link + 6·sensor + c` is channel `c` of a sensor (0–2 angular rate, 3–5
specific force, in its own slightly misaligned frame). The running statistics are `Aaria-v1`'s.
"""
    + IMU_NOTES
    + r"""

**The record** an estimator reads (`aaria.active.record`, `aaria.active.RecordLayout`) is the
episode's 500 step observations (t = 0.01 … 5 s), each sample the parts `effort`, `q`, `qd`, `qdd`,
`imu`, `tool` in that order: 99 channels.

## Rewards
The total reward is: ***reward*** *=* *reward_estimate + reward_ctrl*, both in `info`.

- *reward_estimate* is 0 in the environment itself. Behind `aaria.active.ActiveReward` it is, on the
  step an episode ends, $e_\mathrm{prior} - e$: the mean normalised error
  $\frac{1}{K}\sum_k |\hat{p}_k - p_k| / (\mathrm{hi}_k - \mathrm{lo}_k)$ of the prior's middle
  (about 0.27) less that of the estimator's estimates $\hat p$ from the episode's record, over the
  $K$ quantities the robot has (as `Aaria-v0` scores its estimates), and 0 on every other step.
- *reward_ctrl* = $-c\,\frac{1}{n}\sum_{k<n} a_k^2$ with $c$ = `task.effort_cost` = 0 (the motors
  bound the effort) and $n$ the robot's joints (`info["dof"]`).

"""
    + section_of(AARIA_V0, "Starting State")
    + section_of(AARIA_V0, "Episode End")
    + r"""## Baselines
The estimator's overall error on the 256 held-out robots (env seeds 50 000–50 255;
`aaria.active.score`, `python examples/active_identification.py`; docs/envs.md has every group):

| Policy | Overall error |
|--------|---------------|
| prior's middle | 0.269 |
| no excitation | 0.136 |
| random actions | 0.134 |
| PPO `MlpPolicy`, 1 M steps (two seeds) | 0.156 / 0.159 |

## Info
"""
    + INFO_COMMON
    + r"""| `"parameters"`      | float64 `(13,)` | true payload mass, link masses, link lengths | yes | `step_labels` |
| `"parameters_mask"` | bool `(13,)`    | which of them the robot has | yes | `step_labels` |
| `"prior_low"`       | float64 `(13,)` | the low end of each quantity's prior range | yes | `step_labels` |
| `"prior_high"`      | float64 `(13,)` | the high end of each quantity's prior range | yes | `step_labels` |
| `"reward_estimate"` | float           | the task's reward term | no | yes |
| `"reward_ctrl"`     | float           | the control cost term | no | yes |
"""
    + INFO_NOTES
    + r"""Here `"imu_mounts"` has 12 rows (6 link slots × 2 sensors). Behind `aaria.active.ActiveReward`
the step an episode ends also reports `"estimate_error"` (the estimator's error) and
`"prior_error"` (the prior's middle's) for that sub-env.
"""
    + RESET_OPTIONS
    + PICKLING
    + r"""
## Arguments
```python
import gymnasium as gym
import aaria
env = gym.make("AariaActive-v0")
```
"""
    + ENV_ARGUMENTS.replace("SPEC_DEFAULT", '"aaria-active-v0"')
    + r"""
## Version History
* v0: initial version (aaria 0.1.0, spec `aaria-active-v0`).
"""
)
