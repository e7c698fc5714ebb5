"""The Gymnasium-style docstring of ``AariaExcite-v0`` (``aaria.AariaExciteEnv``), checked against
the code by ``tests/envs/test_env_docstrings.py`` as the other ids' are."""

from __future__ import annotations

from aaria.envs.docs import ENV_ARGUMENTS, INFO_COMMON, PICKLING, RESET_OPTIONS, ROBOTS

#: The common info rows without the IMU ones (this id has no IMUs).
_INFO_COMMON_NO_IMU = "\n".join(line for line in INFO_COMMON.splitlines() if "imu_mounts" not in line and "noise_seed" not in line) + "\n"

AARIA_EXCITE_V0 = (
    ROBOTS.format(
        what="Learning to excite for classical identification (optimal experiment design, as in ASID,\n"
        "ICLR 2024): the kinematics of the robot are known, the agent chooses the torques, and the\n"
        "environment identifies the rest by least squares as the data come in. The better the\n"
        "excitation, the better the estimate predicts the robot's efforts.",
        spec="aaria-excite-v0",
        base="a revolute base joint",
    )
    + r"""Every joint is torque-controlled (task `"excite"`); the robots are those of `Aaria-v0`, without
IMUs.

**What is estimated.** θ: the 10 standard inertial parameters of every body (mass, first moments
m·c, the inertia about the joint frame's origin; the payload is part of the tool's body) and the
viscous damping of every joint, `10·dof + dof` values. Efforts are linear in them,
`τ = Y(q, q̇, q̈)·θ` (`aaria.Robot.regressor` plus a damping column per joint).

**What is measured.** After every control step the state (q, q̇, q̈, exact) and the actuator efforts
with Gaussian noise of standard deviation `task.effort_noise` = 0.025 of the action scale (0.5 N·m,
2.5 N).

**The estimate** is the posterior mean under a Gaussian prior centred on the *nominal robot* (the
known kinematics with the spec's mean link density, payload and damping; standard deviation the
nominal value plus a tenth of the body's largest value of the same kind): regularised least squares,
defined from the first step. `env.unwrapped.estimator()` returns it with the truth, the prior mean,
the information matrix and the validation Gram matrix;
`aaria.leaderboards.excite.consistent_estimate` projects it
onto physically consistent parameters.

**The error** `e` = ‖Φ(θ̂ − θ)‖ / ‖Φθ‖ over `task.validation_states` = 32 joint states drawn per
episode (positions within the limits and ±π, velocities ±2 rad/s or ±0.5 m/s, accelerations
±10 rad/s² or ±2 m/s²), each row over its noise level: the relative error of the efforts the estimate
predicts (1: nothing, 0: exact; the prior alone about 0.26). Parameters the efforts do not depend on
do not count. `aaria.leaderboards.excite.score` runs the leaderboard (docs/envs.md, *Excitation leaderboard*).

## Action Space
The action space is a `Box(-1, 1, (6,), float32)`: the efforts, nothing else.

| Num | Action | Control Min | Control Max | Unit |
|-----|--------|-------------|-------------|------|
| 0–5 | effort of joint `Num` over 20 N·m (revolute) or 100 N (prismatic) | -1 | 1 | N·m or N |

There is no gravity compensation (`action.gravity_compensation` is false). Entries past the robot's
joints are ignored.

## Observation Space
The observation space is a `Box(low, high, (127,), float32)`, padded to 6 joints, every entry clipped
to ±100 (the mask to [0, 1], the information to [0, 100]); `env.unwrapped.layout` gives the slices.

| Num    | Part          | Observation | Min  | Max | Unit |
|--------|---------------|-------------|------|-----|------|
| 0–5    | `q`           | position of joint `Num` (0 for padding) | -100 | 100 | rad or m |
| 6–11   | `qd`          | velocity of joint `Num − 6` | -100 | 100 | rad/s or m/s |
| 12–17  | `effort`      | applied effort of joint `Num − 12` over its scale | -100 | 100 | 1 |
| 18–23  | `mask`        | 1 if the robot has joint `Num − 18`, 0 for padding | 0 | 1 | 1 |
| 24–26  | `tool`        | tool position x, y, z, world frame | -100 | 100 | m |
| 27–60  | `dh`          | the known MDH table | -100 | 100 | rad, m |
| 61–126 | `information` | how much the data have narrowed each parameter | 0 | 100 | 1 |

Entry `27 + 5·j + c` of `dh` is joint `j`'s type (1 revolute, −1 prismatic, 0.5 fixed, 0 no
joint), `alpha`, `a`, `theta`, `d` for c = 0…4; entries 57–60 the tool row's `alpha`, `a`, `theta`, `d`. Entry
`61 + 10·b + p` of `information` is `ln(A_jj·s_j²)` for parameter `p` of body `b` (A the
information matrix, s_j the prior standard deviation: 0 before any data, growing as the data
constrain the parameter) and `121 + k` the same for the damping of joint `k`.

## Rewards
The total reward is: ***reward*** *=* *reward_estimate + reward_ctrl*, both in `info`.

- *reward_estimate* = $\ln(e_{t-1} / e_t)$: how much the step's measurement reduced the logarithm of
  the estimate's error, so an episode's sum is $\ln(e_0 / e_T)$ and the late, small improvements
  count as much as the first ones.
- *reward_ctrl* = $-c\,\frac{1}{n}\sum_{k<n} a_k^2$ with $c$ = `task.effort_cost` = 0.001 and $n$ the
  robot's joints (`info["dof"]`).

## Starting State
Each joint uniform in ±0.1 rad or m (within its limits), at rest. The robot comes from the structure
stream, the initial state from the initial-state stream, the validation states and the measurement
noise from the estimation stream of the episode seed. See *Reset Options* to fix the robot, some of
its parameters or the initial state.

## Episode End
### Termination
The environment never terminates.
### Truncation
After `simulation.duration` = 2 s: 200 steps (control steps of 0.01 s, 4 × 2.5 ms exponential
integrator steps each).
A step whose simulation diverges is truncated with `info["diverged"] = True` and the last finite
state; no NaN is ever emitted.

## Baselines
Final error on the 256 held-out robots (env seeds 50 000–50 255; `aaria.leaderboards.excite.score`,
`python benches/excite.py`, docs/envs.md has the whole table):

| Excitation | Error, mean | Error, geometric mean | Mean a² |
|------------|-------------|-----------------------|---------|
| none | 0.181 | 0.141 | 0 |
| random torques | 0.0040 | 0.0027 | 0.33 |
| Fourier, 5 harmonics of 0.5 Hz | 0.0030 | 0.0025 | 0.23 |
| PPO `MlpPolicy`, 1.5 M steps (two seeds) | 0.0028 / 0.0033 | 0.0020 / 0.0022 | 0.68 |
| velocity feedback `clip(5 q̇)` (hand-made) | 0.0019 | 0.0014 | 0.97 |

## Info
"""
    + _INFO_COMMON_NO_IMU
    + r"""| `"estimate_error"`  | float | the estimate's error now (the prior's at reset) | yes | yes |
| `"reward_estimate"` | float | the task's reward term | no | yes |
| `"reward_ctrl"`     | float | the control cost term | no | yes |

`aaria.Robot.from_json(info["robot"])` rebuilds the robot (MDH table, joint types, masses, payload).
"""
    + RESET_OPTIONS
    + PICKLING
    + r"""
## Arguments
```python
import gymnasium as gym
import aaria
env = gym.make("AariaExcite-v0")
```
"""
    + ENV_ARGUMENTS.replace("SPEC_DEFAULT", '"aaria-excite-v0"')
    + r"""
## Version History
* v0: initial version (aaria 0.1.0, spec `aaria-excite-v0`).
  While at v0 its physics step became 4 × 2.5 ms (from 10 × 1 ms, 2026-12-17), chosen by accuracy:
  each control step within 6e-5 of the exact motion's range (docs/dynamics.md); and `step`'s info
  holds the labels only with `step_labels=True`.
"""
)
