"""cbmsynth benchmarks: medians of repeated runs, each against a baseline measured in the same run.

Run with ``make bench`` (or ``.venv/bin/python bench/run.py [--quick] [--only NAME ...]``); prints a
table and writes ``bench/results.json``. The suite measures whatever ``src/`` holds when it runs.

    modal                  build + modal analysis of oh58c (3, 4 planets) vs scipy.linalg.eig
    simulate               Simulator.accelerations: first case vs amortised
    generate               simulate_rows (what a task computes, minus I/O), grid at one speed
    generate_random_speed  the same, every case its own speed ([random] design)
    naive                  per-case rebuild of model + simulator (ratio to generate)
    sweep / io_floor       run_sweep on a 2-worker LocalCluster vs writing the same bytes
    scaling                1 worker vs 2
    scheduler              the sweep on a cluster started apart (--scheduler) vs the embedded one
    memory                 peak RSS of client and workers, 20,000 vs 200,000 cases (as many batches)
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import memory  # noqa: E402
import micro  # noqa: E402
import sweeps  # noqa: E402

TARGETS = {
    "generate": 200.0,
    "generate_random_speed": 200.0,  # issue 10: >= 200 cases/s/core ...
    "random_over_fixed": 1.5,  # ... and within 1.5x of the fixed-speed figure
    "sweep_over_floor": 2.0,
    "scaling": 1.7,
    "memory": 1.1,
    "dask_overhead": 0.05,
    "scheduler": 1.2,
}

PARTS = ("modal", "simulate", "generate", "parallel", "profile", "sweep", "memory")


def _ms(s):
    return f"{s * 1e3:.1f} ms"


def table(res: dict) -> list[tuple]:
    """(benchmark, median, baseline, ratio, target, pass) rows of what was run."""
    rows = []

    def ok(flag):
        return "PASS" if flag else "FAIL"

    if "modal" in res:
        for n, r in res["modal"]["by_planets"].items():
            rows.append(
                (
                    f"modal oh58c {n} ({r['n_dof']} dof, build+modes)",
                    _ms(r["seconds"]),
                    f"eig {_ms(r['scipy_eig_seconds'])}",
                    f"x{r['ratio_to_scipy_eig']:.2f}",
                    "-",
                    "-",
                )
            )
    if "simulate" in res:
        s = res["simulate"]
        rows.append(
            (
                "simulate accelerations, amortised",
                _ms(s["amortised_seconds_per_case"]),
                f"first {_ms(s['first_case_seconds'])}",
                f"x{s['ratio_first_to_amortised']:.1f} faster",
                "-",
                "-",
            )
        )
    if "generate" in res:
        g, r, n = res["generate"], res["generate_random_speed"], res["naive"]
        st = g["settings"]
        lab = f"{len(st['channels'])} ch, {st['duration_s']:g} s, {st['fs_hz'] / 1e3:g} kHz, noise"
        rows.append(
            (
                f"generate ({lab})",
                f"{g['cases_per_s_per_core']:.1f} cases/s/core",
                "-",
                "-",
                f">= {TARGETS['generate']:g}",
                ok(g["cases_per_s_per_core"] >= TARGETS["generate"]),
            )
        )
        rows.append(
            (
                "generate_random_speed",
                f"{r['cases_per_s_per_core']:.1f} cases/s/core",
                f"generate {g['cases_per_s_per_core']:.1f}",
                f"x{1 / r['ratio_to_generate']:.2f}",
                f">= {TARGETS['generate_random_speed']:g}, "
                f"x >= {1 / TARGETS['random_over_fixed']:.2f}",
                ok(r["cases_per_s_per_core"] >= TARGETS["generate_random_speed"]
                   and r["ratio_to_generate"] <= TARGETS["random_over_fixed"]),
            )
        )
        if "generate_units" in res:
            u = res["generate_units"]
            rows.append(
                (
                    "generate_units (4 gearbox units, floor; ~600 lines per case)",
                    f"{u['cases_per_s_per_core']:.1f} cases/s/core",
                    f"generate {g['cases_per_s_per_core']:.1f}",
                    f"x{1 / u['ratio_to_generate']:.2f}",
                    "-",
                    "-",
                )
            )
        if "generate_casing" in res:
            c = res["generate_casing"]
            rows.append(
                (
                    f"generate_casing ({len(c['channels'])} ch: shaft + casing + ring gear)",
                    f"{c['cases_per_s_per_core']:.1f} cases/s/core",
                    f"generate {g['cases_per_s_per_core']:.1f}",
                    f"x{1 / c['ratio_to_generate']:.2f}",
                    "-",
                    "-",
                )
            )
        if "generate_faults" in res:
            fl = res["generate_faults"]
            rows.append(
                (
                    "generate_faults (one local fault per case, each type)",
                    f"{fl['cases_per_s_per_core']:.1f} cases/s/core",
                    f"generate {g['cases_per_s_per_core']:.1f}",
                    f"x{1 / fl['ratio_to_generate']:.2f}",
                    f">= {TARGETS['generate']:g}",
                    ok(fl["cases_per_s_per_core"] >= TARGETS["generate"]),
                )
            )
        rows.append(
            (
                "naive (rebuild per case)",
                _ms(n["seconds_per_case"]) + "/case",
                f"generate {_ms(n['generate_seconds_per_case'])}/case",
                f"x{n['ratio']:.1f} slower",
                "-",
                "-",
            )
        )
    if "generate_parallel" in res:
        gp = res["generate_parallel"]
        rows.append(("generate, 2 processes at once (no Dask, no I/O)",
                     f"{gp['cases_per_s_2_processes_total']:.1f} cases/s",
                     f"1 process {gp['cases_per_s_1_process']:.1f}", f"x{gp['speedup']:.2f}",
                     "(ceiling of scaling)", "-"))
        env = " ".join(f"{k}={v}" for k, v in gp["dask_worker_environ"].items()
                       if k.startswith("MALLOC")) or "dask worker env"
        rows.append((f"generate in Dask's worker env ({env})",
                     f"{gp['cases_per_s_1_process_dask_env']:.1f} cases/s",
                     f"plain env {gp['cases_per_s_1_process']:.1f}",
                     f"x{1 / gp['dask_env_slowdown']:.2f}", "-", "-"))
    if "sweep" in res:
        sw, fl = res["sweep"], res["io_floor"]
        st = sw["settings"]
        lab = f"{sw['n_cases']} cases, {st['duration_s']:g} s, {st['workers']} workers"
        rows.append(
            (
                f"sweep ({lab})",
                f"{sw['cases_per_s']:.1f} cases/s",
                f"{sw['seconds']:.1f} s",
                "-",
                "-",
                "-",
            )
        )
        tb = sw.get("task_breakdown") or {}
        if "run_batch_seconds" in tb:
            rows.append((f"run_batch in-process ({tb['batch_size']} cases: compute + write)",
                         _ms(tb["run_batch_seconds"]),
                         f"simulate_rows {_ms(tb['simulate_rows_seconds'])}",
                         f"I/O {100 * tb['io_fraction']:.0f} %", "-", "-"))
            sc = res.get("scaling", {})
            if "task_seconds_median_1_worker" in sc:
                rows.append(("run_batch as a sweep task (1 worker) vs in-process",
                             _ms(sc["task_seconds_median_1_worker"]),
                             f"in-process {_ms(tb['run_batch_seconds'])}",
                             f"x{sc['task_seconds_median_1_worker'] / tb['run_batch_seconds']:.2f}",
                             "-", "-"))
        rows.append(
            (
                f"io_floor ({fl['n_arrays']} arrays, same layout, 2 procs)",
                f"{fl['seconds']:.2f} s",
                f"sweep {sw['seconds']:.1f} s",
                f"x{res['sweep_over_floor']:.2f}",
                f"<= {TARGETS['sweep_over_floor']:g}",
                ok(res["sweep_over_floor"] <= TARGETS["sweep_over_floor"]),
            )
        )
        if "sweep_over_floor_task_span" in res:
            rows.append(("sweep_over_floor, task span only (no cluster start/stop)", "-", "-",
                         f"x{res['sweep_over_floor_task_span']:.2f}",
                         f"<= {TARGETS['sweep_over_floor']:g}",
                         ok(res["sweep_over_floor_task_span"] <= TARGETS["sweep_over_floor"])))
        ov = res.get("dask_overhead")
        if ov:
            rows.append(
                (
                    f"dask overhead (tasks {ov['task_seconds_median'] * 1e3:.0f} ms, gaps)",
                    f"{100 * ov['fraction']:.1f} %",
                    "-",
                    "-",
                    f"< {100 * TARGETS['dask_overhead']:g} %",
                    ok(ov["fraction"] < TARGETS["dask_overhead"]),
                )
            )
            rows.append(
                (
                    "dask overhead incl. cluster start/stop",
                    f"{100 * ov['fraction_incl_startup']:.1f} %",
                    f"start/stop {sw['startup_teardown_seconds']:.1f} s",
                    "-",
                    f"< {100 * TARGETS['dask_overhead']:g} %",
                    ok(ov["fraction_incl_startup"] < TARGETS["dask_overhead"]),
                )
            )
    if "scaling" in res:
        sc = res["scaling"]
        rows.append(
            (
                f"scaling 2 vs 1 worker ({sc['n_cases']} cases, {sc['duration_s']:g} s)",
                f"{sc['cases_per_s_2_workers']:.1f} cases/s",
                f"1 worker {sc['cases_per_s_1_worker']:.1f}",
                f"x{sc['speedup']:.2f}",
                f">= {TARGETS['scaling']:g}",
                ok(sc["speedup"] >= TARGETS["scaling"]),
            )
        )
        if "speedup_task_span" in sc:
            rows.append(
                (
                    "scaling, task span only (no cluster start/stop)",
                    "-",
                    "-",
                    f"x{sc['speedup_task_span']:.2f}",
                    f">= {TARGETS['scaling']:g}",
                    ok(sc["speedup_task_span"] >= TARGETS["scaling"]),
                )
            )
    if "scheduler" in res:
        sc = res["scheduler"]
        rows.append((f"sweep on a --scheduler cluster (2 workers, {sc['n_cases']} cases)",
                     f"{sc['cases_per_s']:.1f} cases/s",
                     f"embedded {sc['cases_per_s_embedded']:.1f}", f"x{sc['ratio']:.2f} slower",
                     f"<= {TARGETS['scheduler']:g}", ok(sc["ratio"] <= TARGETS["scheduler"])))
        if "ratio_task_span" in sc:
            rows.append(("--scheduler vs embedded, task span only", "-", "-",
                         f"x{sc['ratio_task_span']:.2f} slower", f"<= {TARGETS['scheduler']:g}",
                         ok(sc["ratio_task_span"] <= TARGETS["scheduler"])))
    if "memory" in res:
        m = res["memory"]
        (n1, p1), (n2, p2) = list(m["peak_mib"].items())[:2]
        for who, key, ratio in (
            ("client", "client", m["ratio_client"]),
            ("max worker", "worker_max", m["ratio_worker"]),
        ):
            rows.append(
                (
                    f"memory peak {who} ({int(n2):,} vs {int(n1):,} cases, {m['batches']:,} "
                    f"batches of {m['duration_s']:g} s)",
                    f"{p2[key]:.0f} MiB",
                    f"{p1[key]:.0f} MiB",
                    f"x{ratio:.2f}",
                    f"<= {TARGETS['memory']:g}",
                    ok(ratio <= TARGETS["memory"]),
                )
            )
    return rows


def failed_cases(res: dict) -> list[str]:
    """Benchmarks in which some case did not compute (their numbers flatter the code)."""
    out = []
    for name in ("generate", "generate_random_speed"):
        if name in res and res[name]["n_ok"] < res[name]["n_cases"]:
            out.append(f"{name}: {res[name]['n_cases'] - res[name]['n_ok']} failed")
    runs = [("sweep", r) for r in res.get("sweep", {}).get("runs", [])]
    runs += [("scheduler", r) for r in res.get("scheduler", {}).get("runs", [])]
    runs += [
        ("scaling", r)
        for k in ("runs_1_worker", "runs_2_workers")
        for r in res.get("scaling", {}).get(k, [])
    ]
    runs += [(f"memory {n}", r) for n, r in res.get("memory", {}).get("runs", {}).items()]
    out += [
        f"{name}: {r['n_failed']} of {r['n_cases']} failed" for name, r in runs if r.get("n_failed")
    ]
    return out


def print_table(rows) -> str:
    head = ("benchmark", "median", "baseline", "ratio", "target", "pass")
    widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    lines = [
        "  ".join(
            str(c).ljust(w) if i == 0 else str(c).rjust(w)
            for i, (c, w) in enumerate(zip(r, widths, strict=True))
        )
        for r in [head, *rows]
    ]
    lines.insert(1, "-" * len(lines[0]))
    text = "\n".join(lines)
    print(text)
    return text


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes: a smoke run, not numbers")
    ap.add_argument("--only", nargs="+", choices=PARTS, help="run only these parts")
    ap.add_argument(
        "--sweep-duration",
        type=float,
        default=1.0,
        help="signal length of sweep / io_floor / scaling (s, default 1)",
    )
    ap.add_argument("--out", default=str(Path(__file__).with_name("results.json")))
    args = ap.parse_args(argv)
    parts = set(args.only or PARTS)
    q = args.quick
    t_start = time.perf_counter()
    res: dict = {
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "platform": platform.platform(),
        }
    }
    timings = {}

    errors: dict[str, str] = {}
    loads: dict[str, float] = {}

    def step(name, func):
        """Run one part; a part that raises (src/ is a moving target) is reported, not fatal."""
        t0 = time.perf_counter()
        print(f"[bench] {name} ...", file=sys.stderr, flush=True)
        try:
            out = func()
        except Exception as err:  # noqa: BLE001
            out = None
            errors[name] = f"{err.__class__.__name__}: {err}"
            traceback.print_exc()
        timings[name] = time.perf_counter() - t0
        loads[name] = os.getloadavg()[0]
        print(f"[bench] {name} {'FAILED' if name in errors else 'done'} in {timings[name]:.1f} s",
              file=sys.stderr, flush=True)
        return out

    if "modal" in parts:
        res["modal"] = step("modal", lambda: micro.bench_modal(3 if q else 7))
    if "simulate" in parts:
        res["simulate"] = step("simulate", micro.bench_simulate)
    if "generate" in parts:  # generate, generate_random_speed and naive, round by round
        res.update(step("generate", lambda: micro.bench_generate(
            rounds=2 if q else 5, n_grid_replicates=4 if q else 16, n_random=32 if q else 160,
            n_naive=5 if q else 20)) or {})
    if "parallel" in parts:
        res["generate_parallel"] = step("parallel", lambda: micro.bench_generate_parallel(
            rounds=2 if q else 3, replicates=4 if q else 16))
    if "profile" in parts:
        res["profile"] = step("profile", micro.profile_generate)
    if "sweep" in parts:  # sweep, io_floor, scheduler and scaling (1 vs 2 workers), round by round
        res.update(step("sweep", lambda: sweeps.bench_sweep(
            replicates=2 if q else 50, duration_s=args.sweep_duration,
            rounds=1 if q else 3)) or {})
    if "memory" in parts:
        res["memory"] = step("memory", lambda: memory.bench_memory(
            sizes=(2000, 20000) if q else (20000, 200000)))
    res = {k: v for k, v in res.items() if v is not None}
    res["errors"] = errors

    res["seconds_by_part"] = timings
    res["load_average_1min_after_part"] = loads
    res["total_seconds"] = time.perf_counter() - t_start
    print()
    res["table"] = print_table(table(res))
    res["failed_cases"] = failed_cases(res)
    for name, msg in errors.items():
        print(f"ERROR in {name} (not measured): {msg}")
    for line in res["failed_cases"]:
        print(f"WARNING: {line}")
    if "profile" in res:
        for label, p in res["profile"].items():
            print(
                f"\nprofile {label} ({p['n_cases']} cases, {p['total_seconds']:.2f} s under "
                "cProfile), top by own time:"
            )
            print("    own s    cum s    calls  function")
            for r in p["top_tottime"][:6]:
                print(f"  {r['tottime']:7.3f}  {r['cumtime']:7.3f}  {r['ncalls']:>7}  "
                      f"{r['function']}")
    print(f"\ntotal {res['total_seconds']:.0f} s; "
          + ", ".join(f"{k} {v:.0f} s" for k, v in timings.items()))
    print(f"1-min load average after each part ({os.cpu_count()} cpus): "
          + ", ".join(f"{k} {v:.1f}" for k, v in loads.items()))
    Path(args.out).write_text(json.dumps(res, indent=2, default=float))
    print(f"results written to {args.out}")


if __name__ == "__main__":
    main()
