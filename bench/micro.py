"""In-process benchmarks: modal analysis, the simulator, what one sweep task computes (``generate``,
``generate_random_speed``) and the per-case rebuild baseline (``naive``)."""

from __future__ import annotations

import cProfile
import io
import os
import pstats
import sys
import time

import numpy as np
import scipy.linalg as sla
from common import (
    FAULT_SETS,
    GENERATE_GRID,
    RANDOM_RANGES,
    SIGNAL,
    batches,
    median,
    plan_and_rows,
    spec_data,
    timed,
)

import cbmsynth
from cbmsynth.numerics import single_threaded
from cbmsynth.signals.case import Case, SignalSettings
from cbmsynth.signals.simulate import Simulator
from cbmsynth.sweep.worker import simulate_rows


# ---------------------------------------------------------------------------------- modal
def bench_modal(repeat: int = 7) -> dict:
    """Assembly + modal analysis against a plain eig of the same first-order state matrix; the two
    are timed alternately (side by side) and the ratio is of the medians."""
    config = cbmsynth.load_config("oh58c")
    out = {}
    for n in (3, 4):

        def ours(n=n):
            cbmsynth.modal_analysis(cbmsynth.build_model(config, n_planets=n), 6060.0)

        model = cbmsynth.build_model(config, n_planets=n)
        g = model.gyroscopic(6060.0)
        nd = model.n_dof

        def plain(model=model, g=g, nd=nd):  # the textbook baseline: eig of the state matrix
            minv = np.linalg.inv(model.M)
            a = np.block([[np.zeros((nd, nd)), np.eye(nd)], [-minv @ model.K, -minv @ g]])
            sla.eig(a)

        ours(), plain()  # warm-up
        t_ours, t_plain = [], []
        for _ in range(repeat):
            t_ours.append(timed(ours)[0])
            t_plain.append(timed(plain)[0])
        t_o, t_p = median(t_ours), median(t_plain)
        out[f"n{n}"] = {
            "n_dof": nd,
            "seconds": t_o,
            "scipy_eig_seconds": t_p,
            "ratio_to_scipy_eig": t_o / t_p,
            "repeats": repeat,
        }
    return {
        "seconds": out["n4"]["seconds"],
        "ratio_to_scipy_eig": out["n4"]["ratio_to_scipy_eig"],
        "by_planets": out,
    }


# ------------------------------------------------------------------------------- simulate
def bench_simulate() -> dict:
    """Simulator.accelerations only (no indicators): first case (damping + receptance) against the
    amortised cost of further cases at the same speed."""
    model = cbmsynth.build_model(cbmsynth.load_config("oh58c"), n_planets=4)
    signal = SignalSettings(noise_g=0.02)
    cases = [
        Case(wear_severity=(k % 5) / 4, input_torque_nm=300 + k, seed=k, signal=signal)
        for k in range(100)
    ]
    sim = Simulator(model)
    sim.accelerations(cases[0])

    def first():
        Simulator(model).accelerations(cases[0])

    def amortised():
        for c in cases:
            sim.accelerations(c)

    t_first = median([timed(first)[0] for _ in range(5)])
    t_many = median([timed(amortised)[0] for _ in range(3)]) / len(cases)
    return {
        "first_case_seconds": t_first,
        "amortised_seconds_per_case": t_many,
        "ratio_first_to_amortised": t_first / t_many,
    }


# ------------------------------------------------------------------------------- generate
def _run_task_compute(plan, rows) -> tuple[float, int]:
    """What the sweep tasks compute for these rows, minus I/O: simulate_rows per batch of the
    plan's batch size, each under single_threaded() as run_batch does. Returns (seconds, n_ok)."""
    n_ok = 0
    t0 = time.perf_counter()
    for chunk in batches(rows, plan.batch_size):
        with single_threaded():
            _, _, _, status, _, _ = simulate_rows(plan, chunk)
        n_ok += int((status == "ok").sum())
    return time.perf_counter() - t0, n_ok


#: packages whose process-level caches hold a model, a simulator or a response basis: cleared before
#: every naive case (indicator caches keyed by record length and the BLAS controller are kept)
_MODEL_PACKAGES = (
    "cbmsynth.sweep",
    "cbmsynth.model",
    "cbmsynth.signals",
    "cbmsynth.solve",
    "cbmsynth.config",
)


def model_caches() -> list[tuple[str, object]]:
    """Every functools cache in the model-side modules (e.g. the worker's per-process simulator)."""
    found = {}
    for name, mod in list(sys.modules.items()):
        if mod is None or not name.startswith(_MODEL_PACKAGES):
            continue
        for attr, obj in vars(mod).items():
            if (
                callable(getattr(obj, "cache_clear", None))
                and getattr(obj, "__module__", name) == name
            ):
                found[f"{name}.{attr}"] = obj
    return sorted(found.items())


def _naive_rows(plan, rows, caches) -> float:
    """Per case, nothing reused: the model caches emptied, then the worker's own simulate_rows on
    that one case (model build, simulator, receptance solve, signals, reference, indicators)."""
    t0 = time.perf_counter()
    for row in rows:
        for _, c in caches:
            c.cache_clear()
        with single_threaded():
            simulate_rows(plan, [row])
    return time.perf_counter() - t0


def bench_generate(
    rounds: int = 5, n_grid_replicates: int = 16, n_random: int = 160, n_naive: int = 20
) -> dict:
    """``generate`` (grid at one speed), ``generate_random_speed`` (every case its own speed) and
    ``naive`` (per-case rebuild), interleaved round by round in this one process (one core)."""
    grid_plan, grid_rows, _ = plan_and_rows(
        spec_data("bench-generate", {**GENERATE_GRID, "replicates": n_grid_replicates})
    )
    # warm-up: the worker's per-process model/simulator cache and the one speed's basis, as a
    # worker has after its first task
    _run_task_compute(grid_plan, grid_rows[: grid_plan.batch_size])
    # every random round gets its own design seed: its speeds are new to the simulator cache
    random_sets = [
        plan_and_rows(
            spec_data(
                "bench-random", {"n": n_random, **RANDOM_RANGES}, kind="random", seed=1000 + r
            )
        )
        for r in range(rounds + 1)
    ]
    _run_task_compute(random_sets[-1][0], random_sets[-1][1][: grid_plan.batch_size])
    # the same grid on gearbox units, with the default sweep's floor: 4 units x 5 x 2 points
    units_plan, units_rows, _ = plan_and_rows(
        spec_data("bench-units", {**GENERATE_GRID, "units": 4, "replicates": 4},
                  signal={**SIGNAL, "floor_g": 1.5})
    )
    _run_task_compute(units_plan, units_rows)  # warm-up: the units' draws and speed nodes
    # the same grid with one local fault per case, each type in turn (nominal design)
    faults_plan, faults_rows, _ = plan_and_rows(
        spec_data("bench-faults", {**GENERATE_GRID, "faults": FAULT_SETS, "replicates": 2})
    )
    _run_task_compute(faults_plan, faults_rows)  # warm-up: the PEM losses, bearing responses
    # the same grid with every channel of the config: the 4 casing channels too
    casing_plan, casing_rows, _ = plan_and_rows(
        spec_data("bench-casing", {**GENERATE_GRID, "replicates": 2},
                  signal={k: v for k, v in SIGNAL.items() if k != "channels"})
    )
    _run_task_compute(casing_plan, casing_rows)
    naive_rows = grid_rows[:: max(1, len(grid_rows) // n_naive)][:n_naive]
    caches = model_caches()

    g_rate, r_rate, n_per_case, g_ok, r_ok, u_rate, f_rate = [], [], [], [], [], [], []
    c_rate = []
    for r in range(rounds):
        dt, ok = _run_task_compute(casing_plan, casing_rows)
        c_rate.append(len(casing_rows) / dt if ok == len(casing_rows) else 0.0)
        dt, ok = _run_task_compute(units_plan, units_rows)
        u_rate.append(len(units_rows) / dt if ok == len(units_rows) else 0.0)
        dt, ok = _run_task_compute(faults_plan, faults_rows)
        f_rate.append(len(faults_rows) / dt if ok == len(faults_rows) else 0.0)
        dt, ok = _run_task_compute(grid_plan, grid_rows)
        g_rate.append(len(grid_rows) / dt)
        g_ok.append(ok)
        plan, rows, _ = random_sets[r]
        dt, ok = _run_task_compute(plan, rows)
        r_rate.append(len(rows) / dt)
        r_ok.append(ok)
    # after the rounds: the naive baseline empties the worker's caches (its simulators, their
    # speed lattices), which a sweep's worker keeps for all its tasks
    for _ in range(rounds):
        n_per_case.append(_naive_rows(grid_plan, naive_rows, caches) / len(naive_rows))
    g, rr = median(g_rate), median(r_rate)
    sig = grid_plan.signal
    settings = {
        "channels": list(grid_plan.channels),
        "duration_s": sig["duration_s"],
        "fs_hz": sig["fs_hz"],
        "noise_g": sig["noise_g"],
        "batch_size": grid_plan.batch_size,
    }
    naive_s = median(n_per_case)
    return {
        "generate": {
            "cases_per_s_per_core": g,
            "seconds_per_case": 1 / g,
            "rounds": g_rate,
            "n_cases": len(grid_rows),
            "n_ok": min(g_ok),
            "settings": settings,
            "design": {**GENERATE_GRID, "replicates": n_grid_replicates},
        },
        "generate_random_speed": {
            "cases_per_s_per_core": rr,
            "seconds_per_case": 1 / rr,
            "rounds": r_rate,
            "n_cases": n_random,
            "n_ok": min(r_ok),
            "ratio_to_generate": g / rr,
            "settings": settings,
            "design": {"n": n_random, **RANDOM_RANGES},
        },
        "generate_units": {
            "cases_per_s_per_core": median(u_rate),
            "seconds_per_case": 1 / median(u_rate),
            "rounds": u_rate,
            "n_cases": len(units_rows),
            "ratio_to_generate": g / median(u_rate),
            "design": {**GENERATE_GRID, "units": 4, "replicates": 4, "floor_g": 1.5},
        },
        "generate_faults": {
            "cases_per_s_per_core": median(f_rate),
            "seconds_per_case": 1 / median(f_rate),
            "rounds": f_rate,
            "n_cases": len(faults_rows),
            "ratio_to_generate": g / median(f_rate),
            "design": {**GENERATE_GRID, "faults": FAULT_SETS, "replicates": 2},
        },
        "generate_casing": {
            "cases_per_s_per_core": median(c_rate),
            "seconds_per_case": 1 / median(c_rate),
            "rounds": c_rate,
            "n_cases": len(casing_rows),
            "channels": list(casing_plan.channels),
            "ratio_to_generate": g / median(c_rate),
            "design": {**GENERATE_GRID, "replicates": 2},
        },
        "naive": {
            "seconds_per_case": naive_s,
            "generate_seconds_per_case": 1 / g,
            "ratio": naive_s * g,
            "n_cases": len(naive_rows),
            "rounds": n_per_case,
            "caches_cleared_per_case": [n for n, _ in caches],
        },
    }


# -------------------------------------------------------------------------------- profile
def profile_generate(top: int = 10) -> dict:
    """cProfile of one generate pass and of one random-speed batch: where a task's time goes."""
    out = {}
    for label, data in (
        ("generate", spec_data("bench-prof", {**GENERATE_GRID, "replicates": 4})),
        (
            "generate_random_speed",
            spec_data("bench-prof-r", {"n": 16, **RANDOM_RANGES}, kind="random", seed=99),
        ),
    ):
        plan, rows, _ = plan_and_rows(data)
        _run_task_compute(plan, rows[:1])
        prof = cProfile.Profile()
        prof.enable()
        _run_task_compute(plan, rows)
        prof.disable()
        stats = pstats.Stats(prof, stream=io.StringIO())
        total = stats.total_tt
        rows_out = []
        for (file, line, func), (_, ncalls, tt, ct, _) in stats.stats.items():
            rows_out.append(
                {
                    "function": f"{file.rsplit('/', 2)[-1]}:{line}({func})",
                    "ncalls": ncalls,
                    "tottime": tt,
                    "cumtime": ct,
                }
            )
        rows_out.sort(key=lambda r: -r["tottime"])
        out[label] = {"n_cases": len(rows), "total_seconds": total, "top_tottime": rows_out[:top]}
    return out


# ------------------------------------------------------------------------- parallel compute
def _generate_proc(barrier, queue, rounds: int, replicates: int) -> None:
    plan, rows, _ = plan_and_rows(spec_data(
        "bench-generate", {**GENERATE_GRID, "replicates": replicates}))
    _run_task_compute(plan, rows[:plan.batch_size])
    barrier.wait()
    rates = []
    for _ in range(rounds):
        dt, _ = _run_task_compute(plan, rows)
        rates.append(len(rows) / dt)
    queue.put(rates)


def dask_worker_environ() -> dict[str, str]:
    """The environment a Dask Nanny gives the worker processes it spawns (from dask's config;
    e.g. MALLOC_TRIM_THRESHOLD_, which changes glibc malloc's behaviour for large arrays)."""
    import dask
    import distributed  # noqa: F401  (loads the distributed config defaults)
    env = {}
    for key in ("distributed.nanny.pre-spawn-environ", "distributed.nanny.environ"):
        env.update({k: str(v) for k, v in (dask.config.get(key, {}) or {}).items()})
    return env


def _spawn_generate(ctx, n: int, rounds: int, replicates: int, env: dict) -> list[float]:
    """Median cases/s of each of ``n`` processes running generate at the same time."""
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)  # a spawned child takes its environment at start
    try:
        barrier, queue = ctx.Barrier(n), ctx.Queue()
        procs = [ctx.Process(target=_generate_proc, args=(barrier, queue, rounds, replicates))
                 for _ in range(n)]
        for p in procs:
            p.start()
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    rates = [queue.get(timeout=600) for _ in procs]
    for p in procs:
        p.join()
    return [median(r) for r in rates]


def bench_generate_parallel(rounds: int = 3, replicates: int = 16) -> dict:
    """``generate`` in 1 process, then in 2 processes at once (both cores busy, started together):
    the compute-only scaling, with no Dask and no I/O — the ceiling of ``scaling``. Then the same
    1 process in the environment Dask gives its workers (compute cost of that environment)."""
    import multiprocessing as mp
    ctx = mp.get_context("spawn")
    denv = dask_worker_environ()
    one = _spawn_generate(ctx, 1, rounds, replicates, {})
    two = _spawn_generate(ctx, 2, rounds, replicates, {})
    one_d = _spawn_generate(ctx, 1, rounds, replicates, denv)
    return {"cases_per_s_1_process": one[0], "cases_per_s_2_processes_total": sum(two),
            "per_process_2": two, "speedup": sum(two) / one[0],
            "cases_per_s_1_process_dask_env": one_d[0], "dask_worker_environ": denv,
            "dask_env_slowdown": one[0] / one_d[0], "rounds": rounds,
            "n_cases": len(GENERATE_GRID["wear_severity"]) * len(GENERATE_GRID["input_torque_nm"])
            * replicates}
