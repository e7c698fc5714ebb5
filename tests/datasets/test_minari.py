"""Minari export (aaria.minari, `aaria export --minari`): rollouts of both registered envs and a
dataset directory are written with Minari's own API, load with ``minari.load_dataset``, equal
what the env produced (an independent rollout) or the source data bit for bit, and recover their
env; a missing minari names the extra to install."""

from __future__ import annotations

import copy
import sys
from pathlib import Path
from typing import Any

import gymnasium
import minari  # type: ignore[import-untyped]
import numpy as np
import pytest

import aaria
import aaria.minari as export
from aaria.cli import main
from aaria.errors import MissingDependencyError

STEPS = 12  # short episodes: the env's own TimeLimit, recorded in the env spec


@pytest.fixture(autouse=True)
def minari_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Every Minari dataset of a test goes to its tmp_path, never to ~/.minari."""
    home = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(home))
    return home


def fresh_rollouts(env_id: str, episodes: int, seed: int, policy: Any = None) -> list[dict[str, Any]]:
    """The episodes written independently of aaria.minari: reset with seed + k, the action space
    copied and seeded seed + k as the default policy."""
    env = gymnasium.make(env_id, max_episode_steps=STEPS)
    runs = []
    for k in range(episodes):
        obs, info = env.reset(seed=seed + k)
        space = copy.deepcopy(env.action_space)
        space.seed(seed + k)
        run: dict[str, list[Any]] = {"obs": [obs], "act": [], "rew": [], "term": [], "trunc": [], "diverged": [False], "dof": [info["dof"]]}
        run["robot"] = info["robot"]
        while True:
            action = np.asarray(space.sample() if policy is None else policy(obs), dtype=np.float32)
            obs, reward, terminated, truncated, info = env.step(action)
            for key, value in zip(
                ["obs", "act", "rew", "term", "trunc", "diverged", "dof"], [obs, action, reward, terminated, truncated, info["diverged"], run["dof"][0]]
            ):
                run[key].append(value)
            if terminated or truncated:
                break
        runs.append(run)
    env.close()
    return runs


def assert_same(episode: Any, run: dict[str, Any]) -> None:
    assert episode.observations.dtype == np.float32 and episode.actions.dtype == np.float32
    np.testing.assert_array_equal(episode.observations, np.stack(run["obs"]), strict=True)
    np.testing.assert_array_equal(episode.actions, np.stack(run["act"]), strict=True)
    np.testing.assert_array_equal(episode.rewards, np.array(run["rew"], dtype=np.float64), strict=True)
    np.testing.assert_array_equal(episode.terminations, np.array(run["term"]), strict=True)
    np.testing.assert_array_equal(episode.truncations, np.array(run["trunc"]), strict=True)
    np.testing.assert_array_equal(episode.infos["diverged"], np.array(run["diverged"]))
    np.testing.assert_array_equal(episode.infos["dof"], np.array(run["dof"]))


@pytest.mark.parametrize("env_id", ["Aaria-v0", "AariaReach-v0"])
def test_rollouts_export_load_and_equal_a_fresh_rollout(env_id: str) -> None:
    dataset_id = f"aaria/{env_id.lower()}-random-v0"
    export.export_rollouts(env_id, dataset_id, 3, seed=5, max_episode_steps=STEPS)
    dataset = minari.load_dataset(dataset_id)
    assert dataset.total_episodes == 3 and dataset.total_steps == 3 * STEPS
    runs = fresh_rollouts(env_id, 3, seed=5)
    metas = list(dataset.storage.get_episode_metadata(range(3)))
    for k, (episode, run, meta) in enumerate(zip(dataset.iterate_episodes(), runs, metas)):
        assert_same(episode, run)
        assert meta["seed"] == 5 + k and meta["robot"] == run["robot"]
        assert aaria.Robot.from_json(meta["robot"]).dof == run["dof"][0]
    assert episode.truncations[-1] and not episode.terminations.any()
    assert dataset.storage.metadata["aaria"]["env_id"] == env_id

    env = dataset.recover_environment()
    assert env.spec is not None and env.spec.id == env_id and env.spec.max_episode_steps == STEPS
    obs, _ = env.reset(seed=5)
    np.testing.assert_array_equal(obs, runs[0]["obs"][0])  # the recovered env is the same env
    obs, *_ = env.step(env.action_space.sample())
    assert obs.shape == env.observation_space.shape
    env.close()


def test_a_policy_and_an_env_instance_are_recorded_as_given() -> None:
    """An env made with gymnasium.make is used (not closed); a float64 policy's actions are what
    the env applied, float32; the same call twice gives the same bytes."""

    env = gymnasium.make("AariaReach-v0", max_episode_steps=STEPS)
    assert env.action_space.shape is not None
    dim = env.action_space.shape[0]

    def policy(obs: np.ndarray) -> np.ndarray:
        return np.tanh(np.arange(dim) * 0.1 + float(obs[0]))  # float64

    a = export.export_rollouts(env, "aaria/reach-policy-v0", 2, policy=policy, seed=1)
    env.reset(seed=0)  # still open
    env.close()
    runs = fresh_rollouts("AariaReach-v0", 2, seed=1, policy=policy)
    for episode, run in zip(a.iterate_episodes(), runs):
        assert_same(episode, run)
    b = export.export_rollouts("AariaReach-v0", "aaria/reach-policy-v1", 2, policy=policy, seed=1, max_episode_steps=STEPS)
    for x, y in zip(a.iterate_episodes(), b.iterate_episodes()):
        np.testing.assert_array_equal(x.observations, y.observations)
    assert a.storage.metadata["algorithm_name"] == "test_a_policy_and_an_env_instance_are_recorded_as_given.<locals>.policy"


def test_existing_ids_and_malformed_ids_are_refused() -> None:
    export.export_rollouts("AariaReach-v0", "reach-v0", 1, max_episode_steps=3)
    with pytest.raises(aaria.ArgumentError, match="exists"):
        export.export_rollouts("AariaReach-v0", "reach-v0", 1, max_episode_steps=3)
    again = export.export_rollouts("AariaReach-v0", "reach-v0", 2, max_episode_steps=3, overwrite=True)
    assert again.total_episodes == 2
    with pytest.raises(aaria.ArgumentError, match="name-vN"):
        export.export_rollouts("AariaReach-v0", "no-version", 1, max_episode_steps=3)
    with pytest.raises(aaria.ArgumentError, match="no registered env"):
        export.export_rollouts("NoSuchEnv-v0", "x-v0", 1)


def test_a_dataset_exports_bit_for_bit(tmp_path: Path) -> None:
    path = aaria.datasets.generate("thesis-swing", 4, tmp_path / "ds", seed=0, progress=False)
    ds = aaria.datasets.load(path)
    dataset = export.export_dataset(path, "aaria/thesis-swing-v0")
    assert minari.load_dataset("aaria/thesis-swing-v0").total_episodes == 4
    effort = [ds.channel(name) for name in ("ramp.tau0", "step.tau0", "sine.tau0")]
    samples = ds.data.shape[1]
    metas = list(dataset.storage.get_episode_metadata(range(4)))
    for e, (episode, meta) in enumerate(zip(dataset.iterate_episodes(), metas)):
        np.testing.assert_array_equal(episode.observations, ds.data[e], strict=True)
        np.testing.assert_array_equal(episode.actions, ds.data[e, :-1][:, effort], strict=True)
        assert len(episode) == samples - 1 and not episode.rewards.any()
        assert episode.truncations[-1] and episode.truncations.sum() == 1 and not episode.terminations.any()
        assert meta["seed"] == e and meta["robot"] == ds.robots()[e]
        np.testing.assert_array_equal(meta["labels"]["length"], ds.labels["length"][e])
    info = dataset.storage.metadata["aaria"]
    assert info["action_channels"] == ["ramp.tau0", "step.tau0", "sine.tau0"] and info["channels"] == ds.channels
    assert dataset.spec.env_spec is None  # thesis-swing has no task: no env to recover
    with pytest.raises(ValueError, match="cannot be recovered"):
        dataset.recover_environment()


def test_a_dataset_of_a_shipped_env_spec_records_its_env(tmp_path: Path) -> None:
    path = aaria.datasets.generate("aaria-v0", 1, tmp_path / "ds", seed=3, progress=False)
    dataset = export.export_dataset(path, "aaria-v0-excitation-v0")
    assert dataset.spec.env_spec is not None and dataset.spec.env_spec.id == "Aaria-v0"
    episode = next(iter(dataset.iterate_episodes()))
    np.testing.assert_array_equal(episode.observations, aaria.datasets.load(path).data[0], strict=True)
    env = dataset.recover_environment()
    assert env.spec is not None and env.spec.id == "Aaria-v0"
    env.close()


def test_the_export_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", "AariaReach-v0", "--minari", "aaria/cli-v0", "--episodes", "2", "--seed", "4", "--max-episode-steps", "5"]) == 0
    assert "aaria/cli-v0: 2 episodes, 10 steps, env AariaReach-v0" in capsys.readouterr().out
    assert minari.load_dataset("aaria/cli-v0").total_episodes == 2
    path = aaria.datasets.generate("thesis-swing", 2, tmp_path / "ds", seed=0, progress=False)
    assert main(["export", str(path), "--minari", "aaria/cli-ds-v0"]) == 0
    assert "aaria/cli-ds-v0: 2 episodes, 1998 steps, env none" in capsys.readouterr().out
    assert main(["export", str(path)]) == 2
    assert "--minari DATASET_ID" in capsys.readouterr().err
    assert main(["export", str(path), "--minari", "aaria/cli-ds-v1", "--seed", "3"]) == 2
    assert main(["export", "NoSuchEnv-v0", "--minari", "x-v0"]) == 2


def test_a_missing_minari_names_the_extra(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "minari", None)
    with pytest.raises(MissingDependencyError, match=r"aaria\[minari\]"):
        export.export_rollouts("AariaReach-v0", "aaria/missing-v0", 1)
    assert main(["export", "AariaReach-v0", "--minari", "aaria/missing-v0"]) == 2
    assert 'pip install "aaria[minari]"' in capsys.readouterr().err
