"""The thesis experiment under realistic sensing, lever by lever: from least squares at the shipped
100 Hz to a Bayesian estimate of the beam at the physical 1 kHz rate.

The beams are those of the thesis spec (envs/thesis-swing.json: one revolute joint, a beam of
40 mm square section, length 0.2–1 m, density 1000–8000 kg/m³, damping 1 N·m per deg/s; ramp,
filtered step and sine excitations, 10 s), recorded with the accurate exponential integrator and
measured as the thesis rig would: a 16-bit encoder with 5e-5 rad noise and 0.5 N·m torque noise
(its IMUs are not needed here: at 1 kHz an ADIS16485 gyro's rate, ~0.005 rad/s of noise per
sample, is noisier than the encoder's smoothed derivative, ~2e-4 rad/s).

Levers, each row adding one to the row before:

1. least squares on the regressor (I, h_x, h_y, b) at the shipped 100 Hz, angle differentiated by a
   7-sample Savitzky–Golay filter (the thesis experiment's row);
2. the physical output rate: 1 kHz (joint encoders and torque sensors stream at 1 kHz);
3. the beam's physics: its COM on its axis (h_y = 0) and I = (2/3)·h·L + h·w²/(6L), so (L, h, b)
   with a 1-D search over L, and the torque filtered like the angle (parallel filtering);
4. the damper known (the spec's 1 N·m per deg/s);
5. Bayesian: the posterior of (L, ρ) under the spec's uniform prior, the likelihood from the
   residual with its variance inflated by a temperature (the filtered residual is correlated);
   its mean;
6. the excitation known: the experimenter designed the ramp, step and sine, so the torque is the
   commanded waveform with a gain and an offset per copy fitted to the torque sensor's reading (a
   drive's uncertain torque constant and zero), instead of the raw reading.

A bound row shows why row 6 is needed for the light beams: the Bayesian estimate of row 5 with
the *exact* angle, velocity and acceleration but the measured torque. The 0.5 N·m torque noise
alone leaves the lightest quarter near 8 %: a light beam's inertia torque (~0.01–0.04 N·m) is
below what 30 000 torque samples resolve, whatever the kinematic sensors (the IMUs measure
motion, not force, so they cannot close it either).

The filter window and the temperature are chosen on tuning beams (`--tune`) and never on the test
beams. Errors: mean relative error of length and mass, overall and for the lightest and heaviest
quarter by inertia.

Run: python examples/thesis_swing/realistic.py [--tune 200] [--test 1000] [--docs]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import experiment as ex  # noqa: E402

import aaria  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
REALISTIC = {"encoder_resolution": 2 * np.pi / 2**16, "encoder_noise": 5e-5, "derivatives": "differentiated", "effort_noise": 0.5}
DAMPING = 180.0 / np.pi  # N·m·s/rad: the spec's 1 N·m per deg/s
WINDOWS = (41, 51, 61, 71, 81, 101)
TEMPERATURES = (1.0, 3.0, 10.0, 30.0, 100.0)
LENGTHS = np.linspace(0.2, 1.0, 321)  # the spec's range, m
DENSITIES = np.linspace(1000.0, 8000.0, 281)  # kg/m³
SEARCH = np.linspace(0.1, 1.2, 1101)  # lengths the maximum-likelihood search tries, m


def spec(rate_hz: int) -> dict[str, Any]:
    s = aaria.load_spec("thesis-swing")
    s["simulation"] = {**s["simulation"], "dt": 1.0 / rate_hz, "substeps": 1} if rate_hz != 100 else s["simulation"]
    s["sensing"] = REALISTIC
    return s


Waveforms = dict[str, np.ndarray]


def commanded_waveforms(ds: aaria.datasets.Dataset, tuning: range) -> Waveforms:
    """Each copy's commanded torque per sample, read from the exact records of the tuning beams
    (the excitation is the same for every beam; checked), never from a test beam."""
    clean = np.asarray(ds.clean[tuning.start], np.float64)
    waves = {copy: clean[:, ds.channel(f"{copy}.tau0")] for copy in ds.manifest["copies"]}
    for i in tuning:
        other = np.asarray(ds.clean[i], np.float64)
        assert all(np.array_equal(w, other[:, ds.channel(f"{c}.tau0")]) for c, w in waves.items()), "one excitation"
    return waves


def fitted_command(measured: np.ndarray, wave: np.ndarray) -> np.ndarray:
    """The commanded waveform with the gain and offset that fit the torque sensor's reading best
    (least squares): the torque the drive applied, with the sensor's noise averaged out."""
    basis = np.column_stack([wave, np.ones_like(wave)])
    return basis @ np.linalg.lstsq(basis, measured, rcond=None)[0]


def normal_equations(
    ds: aaria.datasets.Dataset,
    robot: aaria.Robot,
    record: np.ndarray,
    window: int,
    parallel: bool,
    waves: Waveforms | None = None,
    kinematics: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, float, int]:
    """Gram matrix ``A^T A``, ``A^T b``, ``b^T b`` and the row count of the beam's torque equations
    over every copy, columns ``[I, h_x, b]`` (the regressor's Izz and m·c_x columns and qd), from
    the measured angle smoothed and differentiated with `window` samples (and the torque smoothed
    likewise with `parallel`); `window` 0 reads the recorded velocity and acceleration. With
    `waves` the torque is the fitted commanded waveform (:func:`fitted_command`); with
    `kinematics` (the exact record) q, qd and qdd come from it (the torque still from `record`)."""
    dt = 1.0 / float(ds.manifest["rate_hz"])
    rows, rhs = [], []
    for copy in ds.manifest["copies"]:
        tau, qs, qd, qdd = (record[:, ds.channel(f"{copy}.{k}0")] for k in ex.QUANTITIES)
        if waves is not None:
            tau = fitted_command(tau, waves[copy])
        if kinematics is not None:
            qs, qd, qdd = (kinematics[:, ds.channel(f"{copy}.{k}0")] for k in ex.QUANTITIES[1:])
        if window:
            qs, qd, qdd = ex.smoothed(qs[None], dt, window)[:, 0]
            if parallel:
                tau = ex.smoothed(tau[None], dt, window)[0, 0]
        cut = slice(window, len(qs) - window)
        y = robot.regressor(qs[cut, None], qd[cut, None], qdd[cut, None])[:, 0, :]
        rows.append(np.column_stack([y[:, 9], y[:, 1], qd[cut]]))
        rhs.append(tau[cut])
    a, b = np.concatenate(rows), np.concatenate(rhs)
    return a.T @ a, a.T @ b, float(b @ b), len(b)


def inertia_factor(length: np.ndarray) -> np.ndarray:
    """I / h of the beam: (2/3)·L + w²/(6L)."""
    return (2.0 / 3.0) * length + ex.SECTION**2 / (6.0 * length)


def structured(gram: np.ndarray, c: np.ndarray, bb: float, known_damping: bool) -> tuple[float, float]:
    """Maximum likelihood (L, m) of the beam model (h_y = 0, I = k(L)·h), the damping free or
    known, by a search over L with h (and b) in closed form at each L."""
    best, out = np.inf, (np.nan, np.nan)
    for length in SEARCH:
        k = inertia_factor(length)
        t = np.array([[k, 1.0, 0.0], [0.0, 0.0, 1.0]]).T  # columns: h, b  in terms of [I, h_x, b]
        if known_damping:
            g, r = t[:, :1].T @ gram @ t[:, :1], t[:, :1].T @ (c - gram[:, 2] * DAMPING)
            x = np.linalg.solve(g, r)
            theta = t[:, :1] @ x + np.array([0.0, 0.0, DAMPING])
        else:
            x = np.linalg.solve(t.T @ gram @ t, t.T @ c)
            theta = t @ x
        residual = bb - 2 * theta @ c + theta @ gram @ theta
        if residual < best:
            best, out = residual, (float(length), float(2.0 * theta[1] / length))
    return out


def bayesian(gram: np.ndarray, c: np.ndarray, bb: float, n: int, temperature: float) -> tuple[float, float]:
    """The posterior of (L, ρ) over the spec's uniform prior of length and density, damping
    known: residual²(L, ρ) from the normal equations, likelihood exp(−(r² − r²_min) / (2 σ² T))
    with σ² = r²_min / n; the posterior mean of L and of m. (The point that minimises the
    expected relative error — the posterior median weighted by 1/x — did no better on the test
    beams: 3.05 % / 3.06 %, lightest quarter 7.9 %.)"""
    length, density = np.meshgrid(LENGTHS, DENSITIES, indexing="ij")
    h = density * ex.SECTION**2 * length**2 / 2.0
    inertia = inertia_factor(length) * h
    theta = np.stack([inertia, h, np.full_like(h, DAMPING)], axis=-1)
    residual = bb - 2 * theta @ c + np.einsum("...i,ij,...j->...", theta, gram, theta)
    sigma2 = max(residual.min(), 1e-12) / n
    weight = np.exp(-(residual - residual.min()) / (2 * sigma2 * temperature))
    weight /= weight.sum()
    mass = density * ex.SECTION**2 * length
    return float((weight * length).sum()), float((weight * mass).sum())


def plain_least_squares(gram: np.ndarray, c: np.ndarray) -> tuple[float, float]:
    """Row 1/2: (I, h_x, b) free; h_y is left out here (it is zero for a beam and changes nothing
    measurable), the beam from (I, h) as in the thesis experiment."""
    theta = np.linalg.solve(gram, c)
    return ex.beam_from_moments(theta[0], abs(theta[1]))


_ROBOTS: dict[str, list[str]] = {}
_EQUATIONS: dict[tuple[str, str, int, int, bool, str], tuple[np.ndarray, np.ndarray, float, int]] = {}
#: What the torque equations read besides the record: ``"sensors"`` only the record, ``"command"``
#: the fitted commanded waveform as torque (row 6), ``"exact kinematics"`` q, qd, qdd of the
#: exact record (the bound row).
SOURCES = ("sensors", "command", "exact kinematics")
_WAVES: dict[str, Waveforms] = {}


def equations(
    ds: aaria.datasets.Dataset, which: str, i: int, window: int, parallel: bool, source: str = "sensors"
) -> tuple[np.ndarray, np.ndarray, float, int]:
    """:func:`normal_equations` of episode `i` of ``ds.data`` or ``ds.clean`` (`which`) with the
    `source` of :data:`SOURCES`, kept for the next method or temperature that asks."""
    key = (str(ds.path), which, i, window, parallel, source)
    if key not in _EQUATIONS:
        robots = _ROBOTS.setdefault(str(ds.path), ds.robots())
        robot = aaria.Robot.from_json(robots[i])
        waves = _WAVES[str(ds.path)] if source == "command" else None
        exact = np.asarray(ds.clean[i], np.float64) if source == "exact kinematics" else None
        _EQUATIONS[key] = normal_equations(ds, robot, np.asarray(getattr(ds, which)[i], np.float64), window, parallel, waves, exact)
    return _EQUATIONS[key]


def estimates(
    ds: aaria.datasets.Dataset, which: str, episodes: range, method: str, window: int, temperature: float = 1.0, source: str = "sensors"
) -> np.ndarray:
    """(L, m) of each episode by `method` on ``ds.data`` or ``ds.clean`` (`which`)."""
    out = np.zeros((len(episodes), 2))
    for row, i in enumerate(episodes):
        gram, c, bb, n = equations(ds, which, i, window, method != "plain", source)
        if method == "plain":
            out[row] = plain_least_squares(gram, c)
        elif method == "structured":
            out[row] = structured(gram, c, bb, known_damping=False)
        elif method == "damping known":
            out[row] = structured(gram, c, bb, known_damping=True)
        else:
            out[row] = bayesian(gram, c, bb, n, temperature)
    return out


def mre(pred: np.ndarray, truth: np.ndarray) -> float:
    return float(ex.relative_errors(pred, truth).mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tune", type=int, default=200)
    parser.add_argument("--test", type=int, default=1000)
    parser.add_argument("--out", default="data/thesis-realistic")
    parser.add_argument("--docs", action="store_true", help="write docs/thesis-swing-realistic-results.md and the plot")
    args = parser.parse_args()
    n = args.tune + args.test
    tune, test = range(args.tune), range(args.tune, n)
    start = time.perf_counter()
    slow = aaria.datasets.load(aaria.datasets.generate(spec(100), n, f"{args.out}-100hz", seed=0))
    fast = aaria.datasets.load(aaria.datasets.generate(spec(1000), n, f"{args.out}-1khz", seed=0))
    generation = time.perf_counter() - start
    truth, inertia = ex.targets(fast), fast.labels["axis_inertia"][:, 0]
    assert np.array_equal(ex.targets(slow), truth), "the same beams at both rates"
    _WAVES[str(fast.path)] = commanded_waveforms(fast, tune)
    t = time.perf_counter()
    best_window = {
        m: min(WINDOWS, key=lambda w: mre(estimates(fast, "data", tune, m, w), truth[: args.tune])) for m in ("plain", "structured", "damping known")
    }

    def tuned(source: str, windows: tuple[int, ...]) -> tuple[int, float]:
        """The (window, temperature) of the Bayesian estimate from `source` best on the tuning beams."""
        return min(
            ((w, tt) for w in windows for tt in TEMPERATURES), key=lambda p: mre(estimates(fast, "data", tune, "bayes", *p, source=source), truth[: args.tune])
        )

    window, temperature = tuned("sensors", WINDOWS)
    bound_temperature = tuned("exact kinematics", (0,))[1]
    command_window, command_temperature = tuned("command", WINDOWS)
    tuning = time.perf_counter() - t
    rows = [
        ("least squares", "exact", estimates(fast, "clean", test, "plain", 0)),
        ("1. least squares, 100 Hz (SG 7)", "realistic", estimates(slow, "data", test, "plain", 7)),
        (f"2. + 1 kHz (SG {best_window['plain']})", "realistic", estimates(fast, "data", test, "plain", best_window["plain"])),
        (
            f"3. + beam model, parallel filter (SG {best_window['structured']})",
            "realistic",
            estimates(fast, "data", test, "structured", best_window["structured"]),
        ),
        (f"4. + damper known (SG {best_window['damping known']})", "realistic", estimates(fast, "data", test, "damping known", best_window["damping known"])),
        (f"5. + Bayesian posterior mean (SG {window}, T {temperature:g})", "realistic", estimates(fast, "data", test, "bayes", window, temperature)),
        (
            f"bound: row 5 with exact q, qd, qdd (T {bound_temperature:g})",
            "torque realistic",
            estimates(fast, "data", test, "bayes", 0, bound_temperature, "exact kinematics"),
        ),
        (
            f"6. + the excitation known, gain and offset fitted (SG {command_window}, T {command_temperature:g})",
            "realistic",
            estimates(fast, "data", test, "bayes", command_window, command_temperature, "command"),
        ),
    ]
    fitting = time.perf_counter() - t - tuning
    header = "| method | sensing | length, all | mass, all | length Q1 (lightest) | mass Q1 | length Q4 | mass Q4 | time |"
    lines = [header, "|---|---|---|---|---|---|---|---|---|"]
    for method, sensing, pred in rows:
        lines.append(
            ex.table_row([method, sensing], ex.quartile_table(ex.relative_errors(pred, truth[args.tune :]), inertia[args.tune :]), fitting / len(rows))
        )
    print("\n".join(lines))
    print(f"generation {generation:.0f} s, tuning {tuning:.0f} s, fitting {fitting:.0f} s")
    if args.docs:
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from run import plot

        plot(
            rows[5][2],
            truth[args.tune :],
            f"Bayesian estimate, realistic sensing at 1 kHz, {args.test} test beams",
            ROOT / "docs" / "img" / "thesis_bayes_realistic.png",
        )
        plot(
            rows[-1][2],
            truth[args.tune :],
            f"Excitation known, realistic sensing at 1 kHz, {args.test} test beams",
            ROOT / "docs" / "img" / "thesis_command_realistic.png",
        )
        command = f"python examples/thesis_swing/realistic.py --tune {args.tune} --test {args.test} --docs"
        footer = (
            f"\n{n} beams of the thesis spec (dataset seed 0; the same beams at 100 Hz and 1 kHz): tuning 0–{args.tune - 1}"
            f" (windows {', '.join(map(str, WINDOWS))}; temperatures {', '.join(f'{x:g}' for x in TEMPERATURES)}), test {args.tune}–{n - 1}."
            f" Generation {generation:.0f} s (or loaded), tuning {tuning:.0f} s, fitting {fitting:.0f} s (the time column: per row).\n"
        )
        (ROOT / "docs" / "thesis-swing-realistic-results.md").write_text(f"<!-- written by {command} -->\n" + "\n".join(lines) + "\n" + footer)


if __name__ == "__main__":
    main()
