"""End-to-end benchmarks on the local Dask cluster: ``sweep`` (with its Dask overhead), ``io_floor``
(the same bytes written the same way with no physics), ``scaling`` (1 worker against 2) and
``scheduler`` (the same sweep on a cluster started apart, as ``--scheduler`` users run it)."""

from __future__ import annotations

import contextlib
import io
import json
import multiprocessing as mp
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import dask_probe
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import zarr
from common import SWEEP_GRID, median, spec_data, write_spec

from cbmsynth.catalog.store import CatalogStore, batch_name
from cbmsynth.sweep.engine import run_sweep


def enable_task_recorder() -> None:
    """Make every scheduler the engine starts (in this process) record task compute intervals."""
    import dask

    preload = list(dask.config.get("distributed.scheduler.preload", []) or [])
    if "dask_probe" not in preload:
        dask.config.set({"distributed.scheduler.preload": preload + ["dask_probe"]})


def du(path: Path) -> int:
    return sum(f.stat().st_size for f in Path(path).rglob("*") if f.is_file())


def sweep_spec(replicates: int, duration_s: float, name: str = "bench-sweep") -> dict:
    return spec_data(
        name,
        {**SWEEP_GRID, "replicates": replicates},
        signal={"fs_hz": 25600.0, "duration_s": duration_s, "noise_g": 0.02},
    )


@contextlib.contextmanager
def loopback_cluster(folder: Path, workers: int):
    """A scheduler and ``workers`` single-threaded workers on 127.0.0.1, started as a user starts
    them (``dask scheduler``, ``dask worker``: nannies and their environment); the scheduler
    records task intervals (``dask_probe``). Yields the scheduler file once every worker is up."""
    from dask.distributed import Client

    file = folder / "scheduler.json"
    dask_cli = Path(sys.executable).with_name("dask")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(Path(__file__).resolve().parent), os.environ.get("PYTHONPATH", "")])}
    quiet = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    procs = [subprocess.Popen([dask_cli, "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(file),
                               "--preload", "dask_probe"], **quiet)]
    try:
        t0 = time.perf_counter()
        while not file.exists():
            if time.perf_counter() - t0 > 60 or procs[0].poll() is not None:
                raise RuntimeError("the loopback scheduler did not start")
            time.sleep(0.1)
        procs.append(subprocess.Popen([dask_cli, "worker", "--scheduler-file", str(file),
                                       "--nworkers", str(workers), "--nthreads", "1",
                                       "--no-dashboard"], **quiet))
        with Client(scheduler_file=str(file)) as client:
            client.wait_for_workers(workers, timeout=120)
        yield file
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            p.wait(timeout=60)
        file.unlink(missing_ok=True)


def _scheduler_records(file: Path, clear: bool = False) -> list:
    from dask.distributed import Client

    def records(dask_scheduler=None, clear=clear):
        import dask_probe as probe
        out = list(probe.RECORDS)
        if clear:
            probe.RECORDS.clear()
        return out

    with Client(scheduler_file=str(file)) as client:
        return client.run_on_scheduler(records)


def measured_sweep(spec_path: Path, catalog: Path, workers: int,
                   scheduler: Path | None = None) -> dict:
    """run_sweep as a user calls it (on its own cluster, or on ``scheduler``'s), plus what the
    scheduler saw of its tasks."""
    dask_probe.RECORDS.clear()
    if scheduler is not None:
        _scheduler_records(scheduler, clear=True)
    t0 = time.perf_counter()
    report = run_sweep(str(spec_path), catalog=str(catalog), workers=workers, progress=False,
                       scheduler=None if scheduler is None else str(scheduler))
    wall = time.perf_counter() - t0
    n = report.n_ok + report.n_failed
    out = {
        "workers": workers,
        "n_cases": report.n_cases,
        "n_ok": report.n_ok,
        "n_failed": report.n_failed,
        "n_batches": report.n_batches,
        "seconds": report.seconds,
        "cases_per_s": n / report.seconds,
        "call_seconds": wall,
        "call_cases_per_s": n / wall,
    }
    recs = list(dask_probe.RECORDS) if scheduler is None else _scheduler_records(scheduler)
    if recs:
        starts = np.array([r[2] for r in recs])
        stops = np.array([r[3] for r in recs])
        dur = stops - starts
        span = float(stops.max() - starts.min())
        n_workers = len({r[1] for r in recs})
        busy = float(dur.sum()) / (workers * span)
        out.update(
            {
                "n_tasks": len(recs),
                "workers_used": n_workers,
                "task_seconds_median": float(np.median(dur)),
                "task_seconds_sum": float(dur.sum()),
                "task_span_seconds": span,
                "cases_per_s_task_span": n / span,
                # idle share of the workers between the first task start and the last task end
                "dask_overhead": 1.0 - busy,
                # the same against the whole run_sweep clock (cluster start-up and shut-down included)
                "dask_overhead_incl_startup": 1.0 - float(dur.sum()) / (workers * report.seconds),
                "startup_teardown_seconds": report.seconds - span,
            }
        )
    return out


# ----------------------------------------------------------------------------- io floor
_BLOCK: np.ndarray | None = None
_FRAME: pd.DataFrame | None = None


def _floor_init(mean, std, shape, frame_bytes, seed):
    global _BLOCK, _FRAME
    rng = np.random.default_rng([seed, os.getpid()])
    block = rng.standard_normal(shape, dtype=np.float32)
    block *= np.asarray(std, np.float32)[None, :, None]
    block += np.asarray(mean, np.float32)[None, :, None]
    _BLOCK = block
    _FRAME = pq.read_table(io.BytesIO(frame_bytes)).to_pandas()


def _floor_ready(_):
    return os.getpid()


def _floor_task(args) -> float:
    """One batch's I/O as run_batch does it: its Zarr region (one chunk), its Parquet fragment
    (same columns, zstd, atomic rename) and its commit marker."""
    url, array_path, cases_dir, batch, start, stop = args
    t0 = time.perf_counter()
    store = CatalogStore(url)
    signals = store.open_array(array_path, mode="r+")
    signals[start:stop] = _BLOCK[: stop - start]
    table = pa.Table.from_pandas(_FRAME, preserve_index=False)
    sink = io.BytesIO()
    pq.write_table(table, sink, compression="zstd")
    store.write_bytes_atomic(f"{cases_dir}/{batch_name('part', batch, '.parquet')}",
                             sink.getvalue())
    store.write_json(f"commits/{batch_name('batch', batch, '.json')}",
                     {"batch": batch, "start": start, "stop": stop})
    return time.perf_counter() - t0


def find_signals(catalog: Path) -> str:
    """Relative path of the largest Zarr array of a catalog (the signals), whatever the layout."""
    best, size = None, -1
    for meta in catalog.rglob("zarr.json"):
        doc = json.loads(meta.read_text())
        if doc.get("node_type") == "array":
            n = int(np.prod(doc.get("shape", [0])))
            if n > size:
                best, size = meta.parent.relative_to(catalog).as_posix(), n
    if best is None:
        raise FileNotFoundError(f"no Zarr array in {catalog}")
    return best


def find_fragment(catalog: Path) -> Path:
    """The first Parquet fragment of the folder holding most of them (one per batch)."""
    folders: dict[Path, list[Path]] = {}
    for f in catalog.rglob("*.parquet"):
        folders.setdefault(f.parent, []).append(f)
    if not folders:
        raise FileNotFoundError(f"no Parquet fragment in {catalog}")
    return sorted(max(folders.values(), key=len))[0]


def io_floor(template: Path, out: Path, processes: int = 2) -> dict:
    """Write what the sweep in ``template`` wrote — the same array (shape, chunks, dtype, codecs,
    fill value, at the same path), random float32 of the sweep's per-channel mean and rms, one
    Parquet fragment per batch with the sweep's own first fragment as content, one commit marker
    per batch — from ``processes`` processes."""
    array_path = find_signals(template)
    fragment = find_fragment(template)
    cases_dir = fragment.parent.relative_to(template).as_posix()
    src = zarr.open_array(zarr.storage.LocalStore(str(template / array_path)), mode="r")
    shape, chunks = src.shape, src.chunks
    first = np.asarray(src[: chunks[0]], np.float64)
    axes = tuple(i for i in range(first.ndim) if i != 1)
    mean, std = first.mean(axis=axes), first.std(axis=axes)
    out.mkdir(parents=True, exist_ok=True)
    zarr.create_array(
        store=zarr.storage.LocalStore(str(out / array_path)), shape=shape, chunks=chunks,
        dtype=src.dtype, fill_value=src.metadata.fill_value, compressors=src.compressors,
        filters=src.filters, serializer=src.serializer,
        dimension_names=src.metadata.dimension_names, attributes=dict(src.attrs),
        overwrite=True)
    b = chunks[0]
    jobs = [(str(out), array_path, cases_dir, k, s, min(s + b, shape[0]))
            for k, s in enumerate(range(0, shape[0], b))]
    ctx = mp.get_context("spawn")  # no fork under zarr's event-loop thread
    with ctx.Pool(processes, initializer=_floor_init,
                  initargs=(mean, std, (b, *shape[1:]), fragment.read_bytes(), 12345)) as pool:
        pool.map(_floor_ready, range(4 * processes), chunksize=1)  # workers up and initialised
        t0 = time.perf_counter()
        per_task = list(pool.imap_unordered(_floor_task, jobs, chunksize=1))
        seconds = time.perf_counter() - t0
    return {
        "seconds": seconds,
        "n_arrays": shape[0],
        "n_batches": len(jobs),
        "processes": processes,
        "task_seconds_median": float(np.median(per_task)),
        "array_path": array_path,
        "bytes_on_disk": du(out / array_path),
        "sweep_bytes_on_disk": du(template / array_path),
        "raw_bytes": int(np.prod(shape)) * np.dtype(src.dtype).itemsize,
        "signal_rms": std.tolist(),
    }


# --------------------------------------------------------------------------- breakdown
def task_breakdown(spec_data_: dict, catalog: Path, n_batches: int = 4) -> dict:
    """In this process, no Dask: run_batch (compute + write + commit) against simulate_rows alone
    on the same batches of a finished catalog (rewriting its own bytes): a task's I/O share."""
    from common import plan_and_rows

    from cbmsynth.numerics import single_threaded
    from cbmsynth.sweep.worker import run_batch, simulate_rows
    try:
        plan, rows, _ = plan_and_rows(spec_data_, url=str(catalog.resolve()))
        with single_threaded():
            simulate_rows(plan, rows[:1])  # warm the per-process caches, as a worker's first task
        t_batch, t_sim = [], []
        for b in range(1, 1 + n_batches):
            start, stop = plan.bounds(b)
            t0 = time.perf_counter()
            run_batch(plan, b, rows[start:stop], {})
            t_batch.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            with single_threaded():
                simulate_rows(plan, rows[start:stop])
            t_sim.append(time.perf_counter() - t0)
    except Exception as err:  # the engine's internals are someone else's moving target
        return {"error": f"{err.__class__.__name__}: {err}"}
    tb, ts = median(t_batch), median(t_sim)
    return {"run_batch_seconds": tb, "simulate_rows_seconds": ts, "io_seconds": tb - ts,
            "io_fraction": (tb - ts) / tb, "batch_size": plan.batch_size, "n_batches": n_batches}


# ------------------------------------------------------------------------------- driver
def bench_sweep(replicates: int, duration_s: float, rounds: int,
                budget_s: float = 330.0) -> dict:
    """Rounds of, side by side: the sweep on a 2-worker local cluster, its io floor, the same
    sweep on a 2-worker cluster started apart (``--scheduler``; a fresh one each round, started
    outside the clock) and on 1 worker (scaling). Stops early (after >= 2 rounds) if the next
    round would overrun ``budget_s``."""
    enable_task_recorder()
    two, one, apart, floors, breakdown = [], [], [], [], None
    t_begin = time.perf_counter()
    data = sweep_spec(replicates, duration_s)
    with tempfile.TemporaryDirectory(prefix="cbmsynth-bench-") as tmp:
        tmp = Path(tmp)
        spec = write_spec(tmp / "sweep.toml", data)
        for r in range(rounds):
            t_round = time.perf_counter()
            cat = tmp / f"catalog-{r}"
            two.append(measured_sweep(spec, cat, 2))
            floors.append(io_floor(cat, tmp / f"floor-{r}", processes=2))
            shutil.rmtree(tmp / f"floor-{r}")
            if breakdown is None:
                breakdown = task_breakdown(data, cat)
            shutil.rmtree(cat)
            with loopback_cluster(tmp, 2) as scheduler:
                apart.append(measured_sweep(spec, cat, 2, scheduler))
            shutil.rmtree(cat)
            one.append(measured_sweep(spec, cat, 1))
            shutil.rmtree(cat)
            spent, last = time.perf_counter() - t_begin, time.perf_counter() - t_round
            if r + 1 < rounds and r + 1 >= 2 and spent + last > budget_s:
                break
    t_sweep = median([r["seconds"] for r in two])
    t_floor = median([f["seconds"] for f in floors])
    has_tasks = all("dask_overhead" in r for r in two + one)
    settings = {"duration_s": duration_s, "fs_hz": 25600.0, "noise_g": 0.02, "channels": 3,
                "workers": 2, "batch_size": two[0]["n_cases"] // two[0]["n_batches"],
                "design": {**SWEEP_GRID, "replicates": replicates}, "rounds": len(two)}
    sweep = {"cases_per_s": median([r["cases_per_s"] for r in two]), "seconds": t_sweep,
             "n_cases": two[0]["n_cases"], "settings": settings, "runs": two,
             "task_breakdown": breakdown}
    out = {"sweep": sweep,
           "io_floor": {"seconds": t_floor, "n_arrays": floors[0]["n_arrays"],
                        "processes": 2, "settings": settings, "runs": floors},
           "sweep_over_floor": t_sweep / t_floor,
           "sweep_over_floor_pairs": [r["seconds"] / f["seconds"]
                                      for r, f in zip(two, floors, strict=True)],
           "dask_overhead": None}
    rate1 = median([r["cases_per_s"] for r in one])
    scaling = {"speedup": sweep["cases_per_s"] / rate1, "cases_per_s_1_worker": rate1,
               "cases_per_s_2_workers": sweep["cases_per_s"], "n_cases": sweep["n_cases"],
               "duration_s": duration_s, "runs_1_worker": one,
               "note": "the 2-worker runs are the sweep runs; 1 and 2 alternate round by round"}
    if has_tasks:
        med = {k: median([r[k] for r in two]) for k in
               ("task_seconds_median", "cases_per_s_task_span", "startup_teardown_seconds",
                "task_span_seconds", "dask_overhead", "dask_overhead_incl_startup")}
        sweep.update({k: med[k] for k in ("task_seconds_median", "cases_per_s_task_span",
                                          "startup_teardown_seconds")})
        out["sweep_over_floor_task_span"] = med["task_span_seconds"] / t_floor
        out["dask_overhead"] = {
            "fraction": med["dask_overhead"], "fraction_incl_startup":
            med["dask_overhead_incl_startup"], "task_seconds_median": med["task_seconds_median"],
            "fraction_1_worker": median([r["dask_overhead"] for r in one]),
            "method": "1 - sum(task compute) / (workers x span from first task start to last "
                      "task end), from the scheduler's task records; incl_startup: against "
                      "run_sweep's whole clock (cluster start-up and shut-down)"}
        s1 = median([r["cases_per_s_task_span"] for r in one])
        scaling.update({
            "speedup_task_span": sweep["cases_per_s_task_span"] / s1,
            "task_seconds_median_1_worker": median([r["task_seconds_median"] for r in one]),
            "task_seconds_median_2_workers": med["task_seconds_median"],
            "startup_teardown_seconds_1_worker": median([r["startup_teardown_seconds"]
                                                         for r in one]),
            "startup_teardown_seconds_2_workers": med["startup_teardown_seconds"]})
    out["scaling"] = scaling
    rate_apart = median([r["cases_per_s"] for r in apart])
    out["scheduler"] = {
        "cases_per_s": rate_apart, "cases_per_s_embedded": sweep["cases_per_s"],
        "ratio": sweep["cases_per_s"] / rate_apart, "n_cases": sweep["n_cases"], "runs": apart,
        "note": "embedded / apart, run_sweep's clock (the embedded one includes its cluster's "
                "start and stop; the apart cluster is started before it, as a user's is)"}
    if has_tasks and all("cases_per_s_task_span" in r for r in apart):
        out["scheduler"]["ratio_task_span"] = sweep["cases_per_s_task_span"] / median(
            [r["cases_per_s_task_span"] for r in apart])
    return out
