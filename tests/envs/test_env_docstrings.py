"""The environments' Gymnasium-style docstrings (``aaria/envs/docs*.py``) state what the code does: the
per-id classes carry them, their tables match the layouts, action sizes, bounds, constructor
parameters, info keys and episode lengths, and the documented reward terms, reset options and
pickling behave as written."""

from __future__ import annotations

import copy
import enum
import inspect
import json
import pickle
import re
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import aaria
from aaria.envs import docs as _docs
from aaria.envs import docs_active as _docs_active
from aaria.envs import docs_excite as _docs_excite
from aaria.envs import docs_sysid as _docs_sysid

# id -> (spec name, class name in aaria, its docstring)
IDS = {
    "Aaria-v0": ("aaria-v0", "AariaSysidEnv", _docs_sysid.AARIA_V0),
    "Aaria-v1": ("aaria-v1", "AariaSysidV1Env", _docs_sysid.AARIA_V1),
    "AariaExcite-v0": ("aaria-excite-v0", "AariaExciteEnv", _docs_excite.AARIA_EXCITE_V0),
    "AariaActive-v0": ("aaria-active-v0", "AariaActiveEnv", _docs_active.AARIA_ACTIVE_V0),
    "AariaReach-v0": ("aaria-reach-v0", "AariaReachEnv", _docs.AARIA_REACH_V0),
}
GYMNASIUM_SECTIONS = [
    "Description",
    "Action Space",
    "Observation Space",
    "Rewards",
    "Starting State",
    "Episode End",
    "Arguments",
    "Version History",
]
TERMS = {
    "Aaria-v0": "reward_estimate",
    "Aaria-v1": "reward_estimate",
    "AariaExcite-v0": "reward_estimate",
    "AariaActive-v0": "reward_estimate",
    "AariaReach-v0": "reward_dist",
}
SINGLE_DOCS = [_docs.AARIA_ENV, _docs_sysid.AARIA_V0, _docs_sysid.AARIA_V1, _docs_excite.AARIA_EXCITE_V0, _docs_active.AARIA_ACTIVE_V0, _docs.AARIA_REACH_V0]


def section(doc: str, title: str) -> str:
    """The text of ``## title`` up to the next ``## `` heading."""
    start = doc.index(f"## {title}\n")
    end = doc.find("\n## ", start + 3)
    return doc[start : end if end > 0 else None]


def first_table(text: str) -> list[dict[str, str]]:
    """The first markdown table of ``text``: one dict per body row, keyed by the header cells."""
    lines = [line.strip() for line in text.splitlines()]
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in re.split(r"(?<!\\)\|", line.strip("|"))])
    header, separator, body = rows[0], rows[1], rows[2:]
    assert all(set(c) <= set("-: ") for c in separator), "a table needs a separator row"
    for row in body:
        assert len(row) == len(header), f"row {row} has {len(row)} cells, the header {len(header)}"
    return [dict(zip(header, row, strict=True)) for row in body]


def code(cell: str) -> str:
    """``"`name`"`` -> ``"name"`` (a cell naming one thing in backticks)."""
    match = re.fullmatch(r"`([^`]+)`", cell)
    assert match, f"expected one name in backticks, got {cell!r}"
    return match.group(1)


def index_range(cell: str) -> range:
    """``"6"`` -> ``range(6, 7)``, ``"7–12"`` -> ``range(7, 13)``."""
    match = re.fullmatch(r"(\d+)(?:–(\d+))?", cell)
    assert match, f"expected an index or a range a–b, got {cell!r}"
    first = int(match.group(1))
    return range(first, int(match.group(2) or first) + 1)


def number(value: float) -> str:
    return f"{float(value):g}"


def default_text(value: Any) -> str:
    """How a default is written in an Arguments table."""
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, enum.Enum):
        return f"`{type(value).__name__}.{value.name}`"
    return f"`{value!r}`"


def parameters(cls: type) -> dict[str, Any]:
    """The constructor's parameters and defaults; a ``**kwargs`` passes on to the base class's."""
    out: dict[str, Any] = {}
    for klass in cls.__mro__:
        if "__init__" not in vars(klass):
            continue
        params = list(inspect.signature(vars(klass)["__init__"]).parameters.values())[1:]
        for p in params:
            if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
                out.setdefault(p.name, p.default)
        if not any(p.kind is p.VAR_KEYWORD for p in params):
            return out
    return out


def check_arguments(doc: str, params: dict[str, Any]) -> None:
    rows = first_table(section(doc, "Arguments"))
    documented = [code(row["Parameter"]) for row in rows]
    assert documented == list(params), "the Arguments table lists the constructor's parameters, in order"
    for row in rows:
        default = params[code(row["Parameter"])]
        assert row["Default"] == default_text(default), row["Parameter"]


def make(env_id: str, **kwargs: Any) -> aaria.AariaEnv:
    return gym.make(env_id, **kwargs).unwrapped


@pytest.mark.parametrize("env_id", IDS)
def test_each_id_is_its_own_subclass_with_its_docstring(env_id: str) -> None:
    _, cls_name, doc = IDS[env_id]
    env = make(env_id)
    cls = getattr(aaria, cls_name)
    assert type(env) is cls and issubclass(cls, aaria.AariaEnv)
    assert env.__doc__ == doc and cls.__doc__ == doc
    assert aaria.AariaEnv.__doc__ == _docs.AARIA_ENV
    assert aaria.AariaVectorEnv.__doc__ == _docs.AARIA_VECTOR_ENV


@pytest.mark.parametrize("doc", SINGLE_DOCS, ids=["env", "v0", "v1", "excite", "active", "reach"])
def test_the_gymnasium_sections_are_there_in_order(doc: str) -> None:
    positions = [doc.index(f"## {title}\n") for title in GYMNASIUM_SECTIONS]
    assert positions == sorted(positions)
    for title in ["Info", "Reset Options", "Pickling"]:
        assert f"## {title}\n" in doc
    episode_end = section(doc, "Episode End")
    assert "### Termination" in episode_end and "### Truncation" in episode_end
    for line in doc.splitlines():
        assert len(line) <= 110, line


def test_the_vector_docstring_has_its_sections() -> None:
    doc = _docs.AARIA_VECTOR_ENV
    for title in ["Description", "Autoreset", "Reset Options", "Info", "Arguments", "Version History"]:
        assert f"## {title}\n" in doc
    modes = [code(row["Mode"].split()[0]) for row in first_table(section(doc, "Autoreset"))]
    assert modes == [m.name for m in gym.vector.AutoresetMode]
    assert '"reset_mask"' in section(doc, "Reset Options")


@pytest.mark.parametrize("env_id", IDS)
def test_observation_table_matches_the_layout_and_bounds(env_id: str) -> None:
    env = make(env_id)
    text = section(IDS[env_id][2], "Observation Space")
    space = env.observation_space
    assert f"Box(low, high, ({space.shape[0]},), float32)" in text
    rows = {code(row["Part"]): row for row in first_table(text)}
    assert list(rows) == list(env.layout), "every part, in layout order"
    for name, (start, end) in env.layout.items():
        row = rows[name]
        assert index_range(row["Num"]) == range(start, end), name
        low, high = space.low[start:end], space.high[start:end]
        assert (low == low[0]).all() and (high == high[0]).all()
        assert (row["Min"], row["Max"]) == (number(low[0]), number(high[0])), name


@pytest.mark.parametrize("env_id", IDS)
def test_action_table_covers_every_entry_once(env_id: str) -> None:
    env = make(env_id)
    text = section(IDS[env_id][2], "Action Space")
    dim = env.action_space.shape[0]
    assert f"Box(-1, 1, ({dim},), float32)" in text
    covered = []
    for row in first_table(text):
        covered += list(index_range(row["Num"]))
        assert row["Control Min"] == number(env.action_space.low[0])
        assert row["Control Max"] == number(env.action_space.high[0])
    assert covered == list(range(dim))


@pytest.mark.parametrize("env_id", IDS)
def test_documented_scales_are_the_specs(env_id: str) -> None:
    spec_name, _, doc = IDS[env_id]
    action = aaria.load_spec(spec_name)["action"]
    text = section(doc, "Action Space") + section(doc, "Observation Space")
    if "motion_bandwidth" in action:
        assert f"{number(action['motion_bandwidth'])} rad/s" in text
    else:
        assert f"{number(action['revolute_effort'])} N·m" in text
        assert f"{number(action['prismatic_effort'])} N" in text
    effort_cost = aaria.load_spec(spec_name)["task"]["effort_cost"]
    assert f"`task.effort_cost` = {number(effort_cost)}" in section(doc, "Rewards")


def test_aaria_v0_states_the_prior_ranges_it_uses() -> None:
    _, info = make("Aaria-v0").reset(seed=0)
    text = section(_docs_sysid.AARIA_V0, "Action Space")
    for k, unit in [(0, "kg"), (1, "kg"), (1 + 6, "m")]:
        lo, hi = info["prior_low"][k], info["prior_high"][k]
        assert f"{lo:.2g}–{hi:.2g} {unit}" in text, (k, lo, hi)


@pytest.mark.parametrize("env_id", IDS)
def test_episode_end_states_the_length(env_id: str) -> None:
    spec_name, _, doc = IDS[env_id]
    sim = aaria.load_spec(spec_name)["simulation"]
    steps = gym.spec(env_id).max_episode_steps
    text = section(doc, "Episode End")
    assert f"`simulation.duration` = {number(sim['duration'])} s: {steps} steps" in text
    assert f"control steps of {number(sim['dt'] * sim['substeps'])} s" in text
    assert f"{sim['substeps']} × {number(sim['dt'] * 1000)} ms" in text
    env = make(env_id)
    env.reset(seed=1)
    zeros = np.zeros(env.action_space.shape, np.float32)
    for t in range(steps):
        _, _, terminated, truncated, info = env.step(zeros)
        assert not terminated and truncated == (t == steps - 1) and not info["diverged"]


@pytest.mark.parametrize("env_id", IDS)
def test_the_info_table_lists_exactly_the_keys(env_id: str) -> None:
    env = make(env_id)
    rows = first_table(section(IDS[env_id][2], "Info"))
    documented = {code(row["Key"]).strip('"'): row for row in rows}
    _, reset_info = env.reset(seed=2)
    *_, step_info = env.step(env.action_space.sample())
    assert {k for k, row in documented.items() if row["Reset"] == "yes"} == set(reset_info)
    assert {k for k, row in documented.items() if row["Step"] == "yes"} == set(step_info)
    labelled = make(env_id, step_labels=True)
    labelled.reset(seed=2)
    *_, step_info = labelled.step(labelled.action_space.sample())
    assert {k for k, row in documented.items() if row["Step"] in ("yes", "`step_labels`")} == set(step_info)
    if "imu_mask" not in env.layout:  # no IMUs: no mounts either
        assert "imu_mounts" not in reset_info and "imu_mounts" not in section(IDS[env_id][2], "Info")
        return
    mounts = reset_info["imu_mounts"]
    slots = env.layout["imu_mask"][1] - env.layout["imu_mask"][0]
    assert set(mounts) == {"body", "position", "rotation"} and mounts["body"].shape == (slots,)
    assert f'`"imu_mounts"` has {slots} rows' in section(IDS[env_id][2], "Info")


@pytest.mark.parametrize("env_id", IDS)
def test_the_reward_is_the_sum_of_the_documented_terms(env_id: str) -> None:
    spec_name, _, doc = IDS[env_id]
    term = TERMS[env_id]
    text = section(doc, "Rewards")
    assert f"***reward*** *=* *{term} + reward_ctrl*" in text
    effort_cost = aaria.load_spec(spec_name)["task"]["effort_cost"]
    env = make(env_id, step_labels=True)
    _, info = env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(5):
        before = info.get("estimate_error")
        action = rng.uniform(-1.5, 1.5, env.action_space.shape).astype(np.float32)  # clipped
        obs, reward, _, _, info = env.step(action)
        a = np.clip(action.astype(np.float64), -1, 1)
        n = info["dof"]
        assert reward == pytest.approx(info[term] + info["reward_ctrl"], abs=1e-12)
        assert info["reward_ctrl"] == pytest.approx(-effort_cost * np.mean(a[:n] ** 2), rel=1e-9)
        if term == "reward_dist":
            tool = obs[slice(*env.layout["tool"])]
            assert info[term] == pytest.approx(-np.linalg.norm(tool - info["target"]), abs=1e-5)
        elif env_id == "AariaActive-v0":  # the estimator is outside: nothing but the control cost
            assert info[term] == 0.0 and "estimate_error" not in info
        elif env_id == "AariaExcite-v0":  # ln(error before / error after), the errors in info
            assert info["estimate_error"] > 0  # (one measurement may also make it worse)
            assert info[term] == pytest.approx(np.log(before / info["estimate_error"]), rel=1e-9)
        else:
            lo, hi = info["prior_low"], info["prior_high"]
            truth, mask = info["parameters"], info["parameters_mask"]
            estimate = lo + 0.5 * (a[6:] + 1) * (hi - lo)
            error = np.mean((np.abs(estimate - truth) / (hi - lo))[mask])
            assert info[term] == pytest.approx(-error, rel=1e-9) == -info["estimate_error"]


def test_the_generic_parts_table_matches_the_code() -> None:
    rows = first_table(section(_docs.AARIA_ENV, "Observation Space"))
    names = [code(row["Part"]) for row in rows]
    with pytest.raises(aaria.SpecError) as bad:
        aaria.AariaEnv(observation=["no-such-part"])
    expected = str(bad.value).split("expected one of", 1)[1].split(";")[0]
    assert re.findall(r"[`\"]([a-z_]+)[`\"]", expected) == names, "every part, in layout order"
    per_link = 4  # aaria-reach-v0 has four sensors per link
    for row in rows:
        name = code(row["Part"])
        base, per_sensor = row["Size"].removesuffix("·k"), row["Size"].endswith("·k")
        size = int(base) * (per_link if per_sensor else 1)  # "36·k" -> 36 · 4
        spec = "aaria-excite-v0" if name in ("dh", "information") else "aaria-reach-v0"  # excitation only
        assert aaria.AariaEnv(spec, observation=[name]).layout == {name: (0, size)}, name
    reach_names = [n for n in names if n not in ("dh", "information")]
    assert list(aaria.AariaEnv(observation=list(reversed(reach_names))).layout) == reach_names


def test_arguments_tables_name_the_constructor_parameters() -> None:
    check_arguments(_docs.AARIA_ENV, parameters(aaria.AariaEnv))
    check_arguments(_docs.AARIA_VECTOR_ENV, parameters(aaria.AariaVectorEnv))
    for env_id, (_, _, doc) in IDS.items():
        # What gym.make(env_id) passes by default: the id's spec.
        check_arguments(doc, {**parameters(type(make(env_id))), **gym.spec(env_id).kwargs})


@pytest.mark.parametrize("doc", [*SINGLE_DOCS, _docs.AARIA_VECTOR_ENV], ids=["env", "v0", "v1", "excite", "active", "reach", "vector"])
def test_the_examples_run(doc: str) -> None:
    blocks = re.findall(r"```python\n(.*?)```", doc, flags=re.S)
    assert blocks
    for block in blocks:
        namespace: dict[str, Any] = {}
        exec(compile(block, "<docstring>", "exec"), namespace)  # noqa: S102
        for value in namespace.values():
            if isinstance(value, (gym.Env, gym.vector.VectorEnv)):
                value.close()


@pytest.mark.parametrize("doc", SINGLE_DOCS, ids=["env", "v0", "v1", "excite", "active", "reach"])
def test_every_reset_option_is_documented(doc: str) -> None:
    options = [code(row["Option"].split(",")[0]) for row in first_table(section(doc, "Reset Options"))]
    assert options == ['"robot"', '"parameters"', '"q"']
    assert '`"qd"`' in section(doc, "Reset Options")


@pytest.mark.parametrize("spec", ["aaria-reach-v0", "aaria-v0"])
def test_the_robot_option_sets_the_episodes_robot(spec: str) -> None:
    robot = aaria.Robot.sample(aaria.spec_path(spec), seed=11)
    env = aaria.AariaEnv(spec)
    obs, info = env.reset(seed=0, options={"robot": robot})
    assert aaria.Robot.from_json(info["robot"]).to_json() == robot.to_json()
    for form in (json.loads(robot.to_json()), robot.to_json()):
        again, _ = env.reset(seed=0, options={"robot": form})
        np.testing.assert_array_equal(again, obs)
    randomised = json.dumps(aaria.load_spec(spec)["robot"])
    _, drawn = env.reset(seed=5, options={"robot": randomised})
    _, plain = env.reset(seed=5)
    assert drawn["robot"] == plain["robot"], "a randomised robot spec is drawn with the seed"


def test_the_parameters_option_fixes_fields_of_the_robot_section() -> None:
    env = aaria.AariaEnv("aaria-v0")
    _, info = env.reset(seed=4, options={"parameters": {"payload.mass": 1.0, "joints[0].d": 0.2}})
    robot = json.loads(info["robot"])
    assert robot["payload"]["mass"] == 1.0 and robot["joints"][0]["d"] == 0.2
    assert info["parameters"][0] == 1.0, "the payload label follows"
    robot = aaria.Robot.sample(aaria.spec_path("aaria-v0"), seed=1)
    with pytest.raises(aaria.AariaError):
        env.reset(seed=4, options={"parameters": {"payload.mass": 1.0}, "robot": robot})


def test_the_q_and_qd_options_set_the_initial_state() -> None:
    env = aaria.AariaEnv("aaria-reach-v0")
    _, info = env.reset(seed=6)
    n = info["dof"]
    q, qd = np.linspace(-0.25, 0.25, n), np.linspace(0.2, -0.2, n)  # within every joint's limits
    obs, _ = env.reset(seed=6, options={"q": q.tolist(), "qd": qd.tolist()})
    np.testing.assert_allclose(obs[slice(*env.layout["q"])][:n], q, rtol=1e-6)
    np.testing.assert_allclose(obs[slice(*env.layout["qd"])][:n], qd, rtol=1e-6)
    obs, _ = env.reset(seed=6, options={"q": q.tolist()})
    assert not obs[slice(*env.layout["qd"])].any(), "a missing qd is zeros"
    with pytest.raises(aaria.AariaError):
        env.reset(seed=6, options={"q": [0.0] * (n + 1)})


def test_the_vector_env_applies_the_options_to_the_sub_envs_it_resets() -> None:
    robot = aaria.Robot.sample(aaria.spec_path("aaria-reach-v0"), seed=12)
    venv = aaria.AariaVectorEnv(3)
    before, _ = venv.reset(seed=0)
    mask = np.array([False, True, False])
    after, _ = venv.reset(seed=[None, 7, None], options={"robot": robot, "reset_mask": mask})
    single, _ = aaria.AariaEnv().reset(seed=7, options={"robot": robot})
    np.testing.assert_array_equal(after[1], single)
    plain, _ = aaria.AariaEnv().reset(seed=7)
    assert not np.array_equal(after[1], plain), "the given robot, not seed 7's"
    np.testing.assert_array_equal(after[~mask], before[~mask])


@pytest.mark.parametrize("env_id", IDS)
def test_the_vector_infos_hold_the_reward_terms_with_masks(env_id: str) -> None:
    venv = gym.make_vec(env_id, num_envs=3)
    venv.reset(seed=0)
    _, reward, _, _, infos = venv.step(venv.action_space.sample())
    term = TERMS[env_id]
    assert f'`"{term}"`' in section(_docs.AARIA_VECTOR_ENV, "Info")
    for name in (term, "reward_ctrl"):
        assert infos[name].shape == (3,) and infos[f"_{name}"].all()
    np.testing.assert_allclose(reward, infos[term] + infos["reward_ctrl"], atol=1e-12)
    if env_id == "AariaActive-v0":
        assert "estimate_error" not in infos, "the environment keeps no estimate"
    elif term == "reward_estimate":
        assert '`"estimate_error"`' in section(_docs.AARIA_VECTOR_ENV, "Info") and infos["_estimate_error"].all()
        errors = [venv.unwrapped.labels(i)["estimate_error"] for i in range(3)]
        np.testing.assert_array_equal(infos["estimate_error"], errors)
        if env_id == "AariaExcite-v0":
            assert all(venv.unwrapped.estimator(i)["error"] == errors[i] for i in range(3))
        else:
            np.testing.assert_array_equal(infos["estimate_error"], -infos[term])
            labels = venv.unwrapped.labels(2)
            assert set(labels) >= {"parameters", "parameters_mask", "prior_low", "prior_high"}


@pytest.mark.parametrize("spec", ["aaria-reach-v0", "aaria-v0", "aaria-v1"])
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
@pytest.mark.parametrize("given_robot", [False, True])
def test_pickling_restores_the_exact_state(spec: str, how: str, given_robot: bool) -> None:
    env = aaria.AariaEnv(spec, step_labels=True)  # (which the copy keeps: its steps have labels)
    robot = aaria.Robot.sample(aaria.spec_path(spec), seed=13)
    env.reset(seed=9, options={"robot": robot, "q": [0.05] * robot.dof} if given_robot else None)
    rng = np.random.default_rng(1)
    for _ in range(7):
        env.step(env.action_space.sample())
    twin = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    for _ in range(5):
        action = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        a, b = env.step(action), twin.step(action)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1:4] == b[1:4] and a[4]["robot"] == b[4]["robot"]
