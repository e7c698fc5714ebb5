"""The README's main job, `aaria generate`, writes a dataset; `aaria demo` runs the environment
and reports; bad specs exit with a
clear message and code 2."""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

import numpy as np
import pytest

import aaria
from aaria.cli import EXAMPLES, build_parser, main


def test_demo_runs_an_episode_of_the_default_environment(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--envs", "4", "--seed", "3"]) == 0
    out = capsys.readouterr().out
    assert "4 robots from aaria-v0, seeds 3..6" in out
    assert "observation: q 0:6" in out and "imu" in out
    assert "mean return" in out and "env steps/s" in out


def test_demo_of_a_missing_spec_fails_cleanly(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "no-such-spec"]) == 2
    assert "no shipped spec of that name" in capsys.readouterr().err


def test_generate_writes_a_dataset_of_the_default_spec(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The README's main job, small: `aaria generate --episodes N --out DIR`."""
    out = tmp_path / "ds"
    assert main(["generate", "--episodes", "3", "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    assert "3 episodes x 500 samples x 96 channels" in printed
    ds = aaria.datasets.load(out)
    assert ds.manifest["spec"]["name"] == "Aaria-v0" and ds.channels[0] == "random.tau0"
    assert main(["generate", "--episodes", "4", "--out", str(out), "--quiet"]) == 2
    assert "another dataset" in capsys.readouterr().err


def test_generate_refuses_unknown_backends(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["generate", "--backend", "dask"])
    assert "invalid choice" in capsys.readouterr().err


def test_view_prints_dh_tables_and_writes_pictures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import imageio.v3 as iio

    assert main(["view", "--seed", "4", "--count", "2", "--out", str(tmp_path), "--imus"]) == 0
    printed = capsys.readouterr().out
    assert "seed 4:" in printed and "seed 5:" in printed and "alpha" in printed
    picture = iio.imread(tmp_path / "robot-5.png")[..., :3]
    assert picture.shape == (480, 480, 3)
    assert (picture.max(axis=-1) < 40).sum() > 200, "the seed, joint types and scale bar are written in black"
    assert (np.abs(picture.astype(int) - [220, 30, 30]).max(axis=-1) < 40).any(), "the tool is drawn red"


def test_plot_writes_an_episode_figure(tmp_path: Path) -> None:
    import imageio.v3 as iio

    out = tmp_path / "episode.png"
    assert main(["plot", "thesis-swing", "--seed", "1", "--out", str(out)]) == 0
    assert iio.imread(out).ndim == 3


def test_a_missing_folder_or_file_is_an_error_message_not_a_traceback(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["export", "aaria-v0", "--mjcf", str(tmp_path / "nodir" / "arm.xml")]) == 2
    assert "the folder" in capsys.readouterr().err and not (tmp_path / "nodir").exists()
    assert main(["replay", str(tmp_path / "missing.jsonl")]) == 2
    assert "No such file" in capsys.readouterr().err


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_version_and_help_say_what_a_newcomer_needs(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0 and capsys.readouterr().out.strip() == f"aaria {aaria.__version__}"
    text = build_parser().format_help()
    assert "examples:" in text and "``" not in text, "plain text, not reStructuredText"
    assert all(name in text for name in aaria.spec_names()), "the shipped specs are listed"


@pytest.mark.parametrize("command", sorted(EXAMPLES))
def test_every_command_has_examples_that_parse_and_every_option_a_description(command: str) -> None:
    parser = _commands()[command]
    assert "examples:" in parser.format_help()
    undocumented = [a.dest for a in parser._actions if not a.help]
    assert not undocumented, f"aaria {command}: options without a description: {undocumented}"
    for example in EXAMPLES[command]:
        words = shlex.split(example, comments=True)
        assert words[:2] == ["aaria", command]
        build_parser().parse_args(words[1:])  # exits (a test failure) if the example is wrong


def test_generate_on_a_complete_dataset_says_so(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / "ds")
    assert main(["generate", "thesis-swing", "--episodes", "2", "--out", out, "--quiet"]) == 0
    assert "already complete" not in capsys.readouterr().out
    assert main(["generate", "thesis-swing", "--episodes", "2", "--out", out, "--quiet"]) == 0
    assert "already complete, nothing generated" in capsys.readouterr().out
