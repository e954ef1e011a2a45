"""``memory``: peak RSS of the client and of each worker for sweeps of two sizes.

The engine runs in a child process (``python bench/memory.py SPEC CATALOG WORKERS``); a thread here
polls /proc/<pid>/status (VmHWM: the kernel's own peak RSS) of that process and of every worker
process under it until it exits. The smaller sweep runs to the end; the larger one (10 times the
cases) is stopped once it has committed as many batches: the two then differ only in the size of
the sweep (its expansion, labels, coordinates, conditions and bookkeeping), which is what must not
cost memory, and the bench takes minutes, not the larger sweep's half hour.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from common import write_spec

from cbmsynth.sweep.engine import DEFAULT_BATCH_SIZE

MIB = 1024 * 1024


def _status_kib(pid: int, field: str) -> int | None:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    return None


def _children() -> dict[int, list[int]]:
    kids: dict[int, list[int]] = {}
    for p in Path("/proc").iterdir():
        if not p.name.isdigit():
            continue
        try:
            ppid = int((p / "stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        kids.setdefault(ppid, []).append(int(p.name))
    return kids


def _descendants(pid: int) -> list[int]:
    kids, out, todo = _children(), [], [pid]
    while todo:
        for c in kids.get(todo.pop(), []):
            out.append(c)
            todo.append(c)
    return out


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def _commits(catalog: Path) -> int:
    try:
        return sum(1 for n in os.listdir(catalog / "commits") if n.endswith(".json"))
    except OSError:
        return 0


class Poller(threading.Thread):
    """Peak VmHWM of a process and of its Dask worker descendants (spawned processes); with
    ``stop_after``, kills the process's group once ``catalog`` holds that many commits."""

    def __init__(self, pid: int, interval: float = 0.05, catalog: Path | None = None,
                 stop_after: int | None = None):
        super().__init__(daemon=True)
        self.pid, self.interval = pid, interval
        self.catalog, self.stop_after = catalog, stop_after
        self.client_kib = 0
        self.workers: dict[int, int] = {}
        self.stopped = False
        self.done = threading.Event()

    def run(self):
        while not self.done.is_set():
            stop = self.stop_after is not None and _commits(self.catalog) >= self.stop_after
            v = _status_kib(self.pid, "VmHWM")
            if v:
                self.client_kib = max(self.client_kib, v)
            for c in _descendants(self.pid):
                cmd = _cmdline(c)
                if "spawn_main" not in cmd:  # skip the resource tracker and helpers
                    continue
                v = _status_kib(c, "VmHWM")
                if v:
                    self.workers[c] = max(self.workers.get(c, 0), v)
            if stop:  # the peaks are read: VmHWM holds every earlier one
                self.stopped = True
                os.killpg(self.pid, signal.SIGKILL)
                return
            time.sleep(self.interval)


def _failed(catalog: Path) -> int:
    """Failed cases in the committed fragments of a catalog."""
    import pyarrow.parquet as pq

    parts = sorted((catalog / "cases").glob("part-*.parquet"))
    return sum(int((pq.read_table(p, columns=["status"])["status"].to_numpy(zero_copy_only=False)
                    != "ok").sum()) for p in parts)


def measure(spec_path: Path, catalog: Path, workers: int, n_cases: int,
            stop_after: int | None = None) -> dict:
    """Peak RSS of a sweep run in a child process (its own process group), to the end or until
    ``stop_after`` batches are committed."""
    proc = subprocess.Popen(
        [sys.executable, __file__, str(spec_path), str(catalog), str(workers)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    poll = Poller(proc.pid, catalog=catalog, stop_after=stop_after)
    poll.start()
    out, err = proc.communicate()
    poll.done.set()
    poll.join()
    if poll.stopped:
        done = min(_commits(catalog) * DEFAULT_BATCH_SIZE, n_cases)
        child = {"n_cases": n_cases, "n_run": done, "n_failed": _failed(catalog),
                 "stopped_after_batches": stop_after, "vmhwm_self_kib": 0}
    elif proc.returncode != 0:
        raise RuntimeError(f"memory child failed ({proc.returncode}): {err[-2000:]}")
    else:
        child = json.loads(out.strip().splitlines()[-1])
    return {
        # VmHWM is per address space (reset by exec); getrusage's ru_maxrss is not (a child
        # spawned from a big parent starts with the parent's), so it is not used
        "client_peak_mib": max(poll.client_kib, child["vmhwm_self_kib"]) / 1024,
        "worker_peak_mib": {str(k): v / 1024 for k, v in poll.workers.items()},
        "worker_max_peak_mib": max(poll.workers.values(), default=0) / 1024,
        "n_worker_processes_seen": len(poll.workers),
        **child,
    }


def bench_memory(sizes=(20000, 200000), duration_s: float = 0.03, workers: int = 2) -> dict:
    """0.03 s records: about the shortest at which every case of the grid computes (the order
    tracking needs two pulses of the once-per-rev tachometer, whose phase is seeded per case: at
    0.02 s, 1.8 revolutions at 5,454 rpm, whole sweeps failed). The first size runs to the end,
    the second stops after as many batches (of DEFAULT_BATCH_SIZE)."""
    from sweeps import sweep_spec

    per_point = 40  # points of the sweep grid
    runs = {}
    with tempfile.TemporaryDirectory(prefix="cbmsynth-bench-mem-") as tmp:
        tmp = Path(tmp)
        for n in sizes:
            spec = write_spec(
                tmp / f"mem-{n}.toml",
                sweep_spec(max(1, n // per_point), duration_s, f"bench-mem-{n}"),
            )
            cat = tmp / f"catalog-{n}"
            stop = None if n == sizes[0] else -(-sizes[0] // DEFAULT_BATCH_SIZE)
            runs[str(n)] = measure(spec, cat, workers, n, stop)
            shutil.rmtree(cat, ignore_errors=True)
    small, large = runs[str(sizes[0])], runs[str(sizes[-1])]
    ratio_client = large["client_peak_mib"] / small["client_peak_mib"]
    ratio_worker = large["worker_max_peak_mib"] / small["worker_max_peak_mib"]
    return {
        "peak_mib": {
            k: {"client": v["client_peak_mib"], "worker_max": v["worker_max_peak_mib"]}
            for k, v in runs.items()
        },
        "ratio_client": ratio_client,
        "ratio_worker": ratio_worker,
        "ratio": max(ratio_client, ratio_worker),
        "duration_s": duration_s,
        "batches": -(-sizes[0] // DEFAULT_BATCH_SIZE),
        "workers": workers,
        "runs": runs,
    }


def _child(spec: str, catalog: str, workers: int) -> None:
    from cbmsynth.sweep.engine import run_sweep

    t0 = time.perf_counter()
    report = run_sweep(spec, catalog=catalog, workers=workers, progress=False)
    seconds = time.perf_counter() - t0
    print(
        json.dumps(
            {
                "n_cases": report.n_cases,
                "n_ok": report.n_ok,
                "n_failed": report.n_failed,
                "seconds": seconds,
                "cases_per_s": report.cases_per_s,
                "vmhwm_self_kib": _status_kib(os.getpid(), "VmHWM") or 0,
            }
        )
    )


if __name__ == "__main__":
    _child(sys.argv[1], sys.argv[2], int(sys.argv[3]))
