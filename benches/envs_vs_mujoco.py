"""Aaria's environments against MuJoCo's, side by side in one run.

Run: python benches/envs_vs_mujoco.py [--quick]   (after pip install ".[bench]": mujoco, and
imageio for Gymnasium's Reacher-v5)

Measures, with the same random actions drawn up front:
- the benchmark variant of Aaria-v0 (6 revolute joints, 24 IMUs with ADIS16485 noise, 5 substeps
  of semi-implicit Euler at 2 ms per control step) as the native vector env, N = 1 … 4096 on 1
  and 2 threads (one subprocess per thread count, RAYON_NUM_THREADS), and its memory per env;
- gymnasium.make_vec("Reacher-v5", 64, vectorization_mode="sync") and gymnasium.make("Reacher-v5");
- gymnasium.make_vec("Aaria-v0", 64, vectorization_mode="sync") on the same benchmark variant,
  which the native vector env must beat (async is left out: 64 worker processes on 2 cores);
- gymnasium.make("Aaria-v0") (the shipped spec, one env);
- the shipped Aaria-v0 as users get it (its spec: random 1-6 joints, 4 IMUs per link, 4 × 2.5 ms
  exponential-integrator steps per control step) as the native vector env, N = 64 and 1024, and
  its memory per env after reset and at the end of a 500-step episode;
- mujoco.rollout on a 6-hinge arm with 12 IMU sites (gyro + accelerometer: 72 sensor values),
  semi-implicit Euler at 2 ms, 64 rollouts on 2 threads;
- MuJoCo's own native batch, mujoco.batch.Batch (C++ thread pool), on the same arm: per env-step
  new controls, 5 × 2 ms, the 72 sensor values read, N = 64 and 1024 on 2 threads.
Prints every figure and the ratios the issue sets targets for; see docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import aaria  # noqa: F401  (registers the Aaria env ids with Gymnasium)
from aaria.envs import AariaVectorEnv

SIZES = [1, 4, 16, 64, 256, 1024, 4096]
BENCH_SPEC = Path(__file__).resolve().parent / "aaria-v0-bench.json"
SUBSTEPS = 5


def bench_spec() -> dict[str, Any]:
    """benches/aaria-v0-bench.json: Aaria-v0 with 6 revolute joints, 4 IMUs per link and
    5 × 2 ms semi-implicit Euler steps."""
    spec: dict[str, Any] = json.loads(BENCH_SPEC.read_text())
    return spec


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def vector_env_rate(num_envs: int, seconds: float, spec: Any = None) -> float:
    """Env-steps per second of the native vector env (NEXT_STEP autoreset, random actions) of
    `spec` (default the benchmark variant)."""
    venv = AariaVectorEnv(num_envs=num_envs, spec=bench_spec() if spec is None else spec)
    venv.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (16, num_envs, venv.single_action_space.shape[0])).astype(np.float32)
    steps, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds or steps < 4:
        venv.step(actions[steps % 16])
        steps += 1
    return steps * num_envs / elapsed


def worker(seconds: float) -> None:
    """Child process: memory per env (measured first, before the allocator holds freed memory),
    then the scaling row of this thread count, as JSON."""
    per_env = memory_per_env(bench_spec())
    rates = {n: vector_env_rate(n, seconds) for n in SIZES}
    shipped = {n: vector_env_rate(n, seconds, "aaria-v0") for n in (64, 1024)}
    print(json.dumps({"rates": rates, "shipped": shipped, "bytes_per_env": per_env}))


def shipped_memory_per_env(steps: int = 0) -> float:
    """`memory_per_env` of the shipped Aaria-v0 (after `steps` steps), in a fresh process of its
    own."""
    code = f"from envs_vs_mujoco import memory_per_env; print(memory_per_env('aaria-v0', {steps}))"
    command = [sys.executable, "-c", f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); {code}"]
    return float(subprocess.run(command, capture_output=True, text=True, check=True).stdout.strip().splitlines()[-1])


def memory_per_env(spec: Any, steps: int = 0) -> float:
    """RSS growth per env of 4096 envs of `spec` made and reset (after one env, so that the
    module, the spec's realised sensor model and the thread pool are already there), then
    stepped `steps` times with random actions (1024 envs when stepped, to keep it short). The
    benchmark's own action buffer is made before the baseline: it is not the envs' memory."""
    first = AariaVectorEnv(num_envs=1, spec=spec)
    first.reset(seed=0)
    num_envs = 1024 if steps else 4096
    actions = np.random.default_rng(0).uniform(-1, 1, (16, num_envs, first.single_action_space.shape[0])).astype(np.float32)
    base = rss_bytes()
    venv = AariaVectorEnv(num_envs=num_envs, spec=spec)
    venv.reset(seed=0)
    for k in range(steps):
        venv.step(actions[k % 16])
    per_env = (rss_bytes() - base) / num_envs
    del venv
    return per_env


def scaling(threads: int, seconds: float) -> dict[str, Any]:
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    out = subprocess.run([sys.executable, __file__, "--worker", str(seconds)], env=env, capture_output=True, text=True, check=True)
    result: dict[str, Any] = json.loads(out.stdout.strip().splitlines()[-1])
    return result


def gym_vector_rate(env_id: str, num_envs: int, seconds: float, **env_kwargs: Any) -> float:
    """Env-steps per second of Gymnasium's SyncVectorEnv over `num_envs` single envs."""
    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="sync", **env_kwargs)
    venv.reset(seed=0)
    actions = [venv.action_space.sample() for _ in range(16)]
    steps, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        venv.step(actions[steps % 16])
        steps += 1
    return steps * num_envs / elapsed


def gym_single_rate(env_id: str, seconds: float) -> float:
    env = gym.make(env_id)
    env.reset(seed=0)
    actions = [env.action_space.sample() for _ in range(16)]
    steps, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        _, _, terminated, truncated, _ = env.step(actions[steps % 16])
        if terminated or truncated:
            env.reset()
        steps += 1
    return steps / elapsed


def arm_mjcf() -> str:
    """A 6-hinge arm of 0.3 m capsules with alternating axes, joint damping, torque motors, and
    two IMU sites (gyro + accelerometer) per link: 12 × 6 = 72 sensor values."""
    bodies, close, sensors = "", "", ""
    for i in range(6):
        axis = "0 0 1" if i % 2 == 0 else "0 1 0"
        sites = "".join(f'<site name="s{i}{k}" pos="{0.1 + 0.1 * k} 0 0"/>' for k in range(2))
        bodies += (
            f'<body name="b{i}" pos="{0.0 if i == 0 else 0.3} 0 0"><joint name="j{i}" type="hinge" axis="{axis}" damping="0.5"/>'
            f'<geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" density="4000"/>{sites}'
        )
        close += "</body>"
        sensors += "".join(f'<gyro site="s{i}{k}"/><accelerometer site="s{i}{k}"/>' for k in range(2))
    motors = "".join(f'<motor joint="j{i}" gear="20" ctrllimited="true" ctrlrange="-1 1"/>' for i in range(6))
    return (
        '<mujoco><option timestep="0.002" integrator="Euler"><flag contact="disable"/></option>'
        f"<worldbody>{bodies}{close}</worldbody><actuator>{motors}</actuator><sensor>{sensors}</sensor></mujoco>"
    )


def mujoco_rollout_rate(nbatch: int, nstep: int, threads: int) -> float:
    """Physics steps per second of mujoco.rollout (open-loop random controls)."""
    import mujoco
    from mujoco import rollout

    model = mujoco.MjModel.from_xml_string(arm_mjcf())
    assert model.nsensordata == 72
    datas = [mujoco.MjData(model) for _ in range(threads)]
    state = np.zeros((nbatch, mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    control = np.random.default_rng(0).uniform(-1, 1, (nbatch, nstep, model.nu))
    rollout.rollout(model, datas, state, control[:, :10])  # warm up the pool
    best = np.inf
    for _ in range(3):
        start = time.perf_counter()
        rollout.rollout(model, datas, state, control)
        best = min(best, time.perf_counter() - start)
    return nbatch * nstep / best


def mujoco_batch_rate(nsim: int, seconds: float, threads: int = 2) -> float:
    """Env-steps per second of mujoco.batch.Batch on the arm: each env-step writes new controls,
    steps 5 × 2 ms and reads the 72 sensor values, as an env's step does."""
    import mujoco
    from mujoco.batch import Batch

    model = mujoco.MjModel.from_xml_string(arm_mjcf())
    batch = Batch(model, nsim=nsim, nthread=threads)
    ctrl, sensors = batch.bind("ctrl"), batch.bind("sensordata")
    controls = np.random.default_rng(0).uniform(-1, 1, (16, nsim, model.nu))
    steps, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds or steps < 4:
        ctrl[:] = controls[steps % 16]
        batch.step(nstep=SUBSTEPS)
        np.array(sensors)  # the observation a learner gets
        steps += 1
    return steps * nsim / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="shorter timings (noisier)")
    parser.add_argument("--worker", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker is not None:
        worker(args.worker)
        return
    seconds = 0.3 if args.quick else 1.0
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    rows = {threads: scaling(threads, seconds) for threads in (1, 2)}
    reacher_vec = gym_vector_rate("Reacher-v5", 64, 2 * seconds)
    aaria_sync = gym_vector_rate("Aaria-v0", 64, 2 * seconds, spec=bench_spec())
    reacher_one = gym_single_rate("Reacher-v5", 2 * seconds)
    aaria_one = gym_single_rate("Aaria-v0", 2 * seconds)
    mujoco_rate = mujoco_rollout_rate(64, 500 if args.quick else 2000, threads=2)
    mujoco_batch = {n: mujoco_batch_rate(n, 2 * seconds) for n in (64, 1024)}

    print("\nAaria-v0 benchmark variant, native vector env, env-steps/s (physics steps/s = 5x):")
    print(f"{'N':>6} " + " ".join(f"{f'{t} thread' + ('s' if t > 1 else ''):>14}" for t in rows))
    for n in SIZES:
        print(f"{n:>6} " + " ".join(f"{rows[t]['rates'][str(n)]:>14,.0f}" for t in rows))
    print(f"memory per env: {rows[2]['bytes_per_env'] / 1024:.1f} KiB (RSS growth over 4096 envs)")
    shipped = rows[2]["shipped"]
    print(f"\nshipped Aaria-v0, native vector env, 2 threads: N=64 {shipped['64']:,.0f}, N=1024 {shipped['1024']:,.0f} env-steps/s")
    print(
        f"memory per env, shipped Aaria-v0: {shipped_memory_per_env() / 1024:.1f} KiB after reset, {shipped_memory_per_env(499) / 1024:.1f} KiB at the end of the episode (target <= 16 KiB)"
    )
    aaria64 = rows[2]["rates"]["64"]
    best_physics = max(rows[2]["rates"].values()) * SUBSTEPS
    print(f"\nReacher-v5 make_vec sync N=64   {reacher_vec:>12,.0f} env-steps/s")
    print(f"Aaria-v0 variant native N=64     {aaria64:>12,.0f} env-steps/s   ratio {aaria64 / reacher_vec:6.1f}x (target >= 30x)")
    print(f"Aaria-v0 variant make_vec sync   {aaria_sync:>12,.0f} env-steps/s   native/sync {aaria64 / aaria_sync:6.1f}x (must be >= 1)")
    print(f"shipped Aaria-v0 native N=64     {shipped['64']:>12,.0f} env-steps/s   ratio {shipped['64'] / reacher_vec:6.1f}x (target >= 30x)")
    for n in (64, 1024):
        print(
            f"mujoco.batch.Batch N={n:<5} 2 thr {mujoco_batch[n]:>11,.0f} env-steps/s   variant {rows[2]['rates'][str(n)] / mujoco_batch[n]:5.2f}x, shipped {shipped[str(n)] / mujoco_batch[n]:5.2f}x (target >= 10x)"
        )
    print(f"mujoco.rollout 6-hinge, 2 thr    {mujoco_rate:>12,.0f} physics steps/s")
    print(f"Aaria best N, 2 threads          {best_physics:>12,.0f} physics steps/s ratio {best_physics / mujoco_rate:6.1f}x (target >= 10x)")
    print(f"Reacher-v5 gym.make              {reacher_one:>12,.0f} steps/s")
    print(f"Aaria-v0 gym.make                {aaria_one:>12,.0f} steps/s       ratio {aaria_one / reacher_one:6.1f}x (target >= 3x)")


if __name__ == "__main__":
    main()
