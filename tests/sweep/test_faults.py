"""Nothing lost under faults: a killed worker, a killed client, a failing case, two sweeps at once,
a write failure mid-batch. Each ends in a catalog that verifies and equals an uninterrupted run."""

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner

from cbmsynth.catalog.lock import LOCK
from cbmsynth.catalog.reader import Catalog
from cbmsynth.catalog.store import CatalogStore
from cbmsynth.catalog.verify import verify
from cbmsynth.cli import main
from cbmsynth.sweep.engine import run_sweep
from helpers import tree_digest

SPECS = Path(__file__).parents[1] / "data" / "specs"
SPEC = SPECS / "faults.toml"
BATCH = 4


def children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def descendants(pid: int) -> list[int]:
    found, todo = [], children(pid)
    while todo:
        p = todo.pop()
        found.append(p)
        todo += children(p)
    return found


def wait_for(predicate, timeout=60.0, step=0.05):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return True
        time.sleep(step)
    return False


def n_commits(path: Path) -> int:
    folder = path / "commits"
    return len(list(folder.glob("*.json"))) if folder.exists() else 0


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted run to compare against."""
    path = tmp_path_factory.mktemp("ref") / "faults"
    run_sweep(str(SPEC), catalog=str(path), workers=2, batch_size=BATCH, progress=False)
    assert verify(str(path)).ok
    return path


def test_worker_killed_mid_sweep(reference, tmp_path):
    path = tmp_path / "faults"
    killed = []

    def killer():
        if not wait_for(lambda: n_commits(path) >= 1):
            return
        workers = [
            p
            for p in descendants(os.getpid())
            if b"distributed" in Path(f"/proc/{p}/cmdline").read_bytes()
            or b"multiprocessing" in Path(f"/proc/{p}/cmdline").read_bytes()
        ]
        if workers:  # the deepest process is a worker (nanny -> worker)
            os.kill(workers[-1], signal.SIGKILL)
            killed.append((workers[-1], n_commits(path)))

    thread = threading.Thread(target=killer)
    thread.start()
    report = run_sweep(str(SPEC), catalog=str(path), workers=2, batch_size=BATCH, progress=False)
    thread.join()
    assert killed, "no worker process was found to kill"
    assert killed[0][1] < 8, "the worker died after the sweep had finished"
    assert report.n_ok == 32 and not report.batch_errors
    assert verify(str(path)).ok
    assert tree_digest(path) == tree_digest(reference)


def _sweep_command(path: Path, spec: Path = SPEC) -> list[str]:
    return [
        sys.executable,
        "-m",
        "cbmsynth.cli",
        "sweep",
        str(spec),
        "--catalog",
        str(path),
        "--workers",
        "2",
        "--batch-size",
        str(BATCH),
        "--quiet",
    ]


def test_client_killed_with_sigkill_then_resumed(reference, tmp_path):
    path = tmp_path / "faults"
    proc = subprocess.Popen(
        _sweep_command(path),
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        assert wait_for(lambda: n_commits(path) >= 1, timeout=120)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the client and its local workers die at once
        proc.wait()
    before = n_commits(path)
    assert before < 8
    report = run_sweep(str(SPEC), catalog=str(path), workers=2, batch_size=BATCH, progress=False)
    assert report.batches_run == 8 - before and report.n_failed == 0
    result = verify(str(path), repair=False)
    assert result.ok, result.problems
    assert tree_digest(path) == tree_digest(reference)


def test_a_failing_case_is_recorded_and_the_rest_completes(tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text(
        SPEC.read_text().replace("wear_severity = [0.0, 1.0]", "wear_severity = [0.0, 2.5]")
    )  # limit is 2.0
    path = tmp_path / "cat"
    result = CliRunner().invoke(
        main,
        [
            "sweep",
            str(spec),
            "--catalog",
            str(path),
            "--workers",
            "1",
            "--batch-size",
            str(BATCH),
            "--quiet",
        ],
    )
    assert result.exit_code == 1
    assert "16 ok, 16 failed" in result.output
    assert "wear_severity" in result.output and "Traceback" not in result.output
    cases = Catalog.open(str(path)).cases(include_failed=True)
    failed = cases[cases["status"] == "failed"]
    assert len(failed) == 16 and (failed["wear_severity"] == 2.5).all()
    assert failed["error"].str.contains("max_wear_severity").all()
    assert (cases.loc[cases["status"] == "ok", "wear_severity"] == 0.0).all()
    assert verify(str(path)).ok
    query = CliRunner().invoke(
        main,
        [
            "query",
            str(path),
            "--where",
            "status == 'failed'",
            "--columns",
            "case_id,error",
            "--format",
            "csv",
        ],
    )
    assert query.exit_code == 0 and len(query.output.strip().splitlines()) == 1 + 16


def test_two_sweeps_at_once_the_second_is_refused(reference, tmp_path):
    path = tmp_path / "faults"
    proc = subprocess.Popen(_sweep_command(path), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        assert wait_for(lambda: (path / LOCK).exists(), timeout=60)
        second = CliRunner().invoke(
            main,
            ["sweep", str(SPEC), "--catalog", str(path), "--batch-size", str(BATCH), "--quiet"],
        )
        assert second.exit_code == 2
        assert "being written by another sweep" in second.output
        assert len(second.output.strip().splitlines()) == 1
    finally:
        assert proc.wait(timeout=300) == 0
    assert not (path / LOCK).exists()
    assert verify(str(path)).ok
    assert tree_digest(path) == tree_digest(reference)


def test_a_stale_lock_of_a_dead_run_is_taken_over(tmp_path):
    path = tmp_path / "cat"
    path.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    import json
    import socket

    (path / LOCK).write_text(
        json.dumps(
            {"host": socket.gethostname(), "pid": dead.pid, "token": "x", "heartbeat": time.time()}
        )
    )
    report = run_sweep(
        str(SPECS / "small.toml"), catalog=str(path), workers=1, batch_size=BATCH, progress=False
    )
    assert report.n_ok == 16 and not (path / LOCK).exists()


def test_write_failure_mid_batch_commits_nothing_partial_and_resume_completes(
    reference, tmp_path, monkeypatch
):
    """A store that fails on its 3rd atomic write (in-process workers so the fault reaches them);
    an I/O error, which may pass: the sweep goes on (a full disk stops it: the test below)."""
    from dask.distributed import LocalCluster

    path = tmp_path / "faults"
    real = CatalogStore.write_bytes_atomic
    calls = {"n": 0}

    def flaky(self, rel, data):
        if rel.startswith("cases/"):
            calls["n"] += 1
            if calls["n"] in (3, 4):  # the task and its one retry both fail
                raise OSError(5, "Input/output error")
        return real(self, rel, data)

    monkeypatch.setattr(CatalogStore, "write_bytes_atomic", flaky)
    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        report = run_sweep(
            str(SPEC),
            catalog=str(path),
            scheduler=cluster.scheduler_address,
            batch_size=BATCH,
            progress=False,
            max_in_flight=1,
        )
    assert len(report.batch_errors) == 1 and "Input/output error" in report.batch_errors[0][1]
    assert n_commits(path) == 7
    assert Catalog.open(str(path)).manifest["status"] == "incomplete"
    # nothing partial is visible: the failed batch has no marker and no rows
    assert len(Catalog.open(str(path)).cases()) == 28
    monkeypatch.setattr(CatalogStore, "write_bytes_atomic", real)
    assert verify(str(path), repair=True).ok
    again = run_sweep(str(SPEC), catalog=str(path), workers=1, batch_size=BATCH, progress=False)
    assert again.batches_run == 1 and again.n_ok == 4
    assert tree_digest(path) == tree_digest(reference)
    assert pd.Series(Catalog.open(str(path)).cases()["case_id"]).is_unique


def test_a_full_disk_stops_the_sweep_at_the_first_batch_in_one_line():
    """ENOSPC on a batch's write: the sweep submits nothing more, cancels what is in flight and
    says so in one line (the CLI's exit 2); with space again the same command resumes, and the
    catalog equals an uninterrupted one. The disk is a memory filesystem that refuses the
    fragment of batch 1, shared with in-process workers."""
    import errno

    import fsspec
    from dask.distributed import LocalCluster
    from fsspec.implementations.memory import MemoryFileSystem

    from cbmsynth.errors import InputError

    class FullAfterBatch0(MemoryFileSystem):
        protocol = "fulldisk"
        store, pseudo_dirs = {}, [""]
        full = True
        opened: list[str] = []

        def _open(self, path, mode="rb", **kwargs):
            if "w" in mode:
                self.opened.append(path)
                if self.full and "/cases/part-000001" in path:
                    raise OSError(errno.ENOSPC, "No space left on device", path)
            return super()._open(path, mode, **kwargs)

    fsspec.register_implementation("fulldisk", FullAfterBatch0, clobber=True)
    url = "fulldisk://full/faults"
    with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        with pytest.raises(InputError) as caught:
            run_sweep(str(SPEC), catalog=url, scheduler=cluster.scheduler_address,
                      batch_size=BATCH, progress=False, max_in_flight=1)
        message = str(caught.value)
        assert "\n" not in message and message.startswith("catalog: the disk is full: batch 1")
        assert "free space and rerun the same command to resume" in message
        # nothing after batch 1 was started: one batch in flight at a time
        fragments = sorted({p.rsplit("/", 1)[-1][:11] for p in FullAfterBatch0.opened
                            if "/cases/part-" in p})
        assert fragments == ["part-000000", "part-000001"], fragments
        assert Catalog.open(url).committed_batches() == [0]

        FullAfterBatch0.full = False  # space again: the same command resumes
        report = run_sweep(str(SPEC), catalog=url, scheduler=cluster.scheduler_address,
                           batch_size=BATCH, progress=False)
    assert report.batches_run == report.n_batches - 1 and not report.batch_errors
    assert verify(url).ok
    cat = Catalog.open(url)
    assert cat.manifest["status"] == "complete"
    assert cat.committed_batches() == list(range(report.n_batches))
    FullAfterBatch0.store.clear()
