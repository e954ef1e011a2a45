"""More malformed inputs (issue 16, item 5): each gives one line ``error: ...`` naming the field
and the value, exit code 2, no traceback, within 10 s, and leaves the disk as it was. The tables of
tests/test_cli.py hold the first cases; these are the ones that printed tracebacks, hung, crashed
or were accepted silently: output paths that cannot be written, deeply nested or non-regular TOML,
overflowing and non-finite numbers, unreachable schedulers, unknown fsspec protocols, corrupt
manifests, huge or empty filters, and unbounded worker counts."""

import json
import os
import shutil
import socket
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from cbmsynth.cli import MAX_WORKERS, main
from cbmsynth.sweep.engine import run_sweep
from helpers import tree_digest
from test_cli import (
    ARGS,
    CATALOG_ARGS,
    CONFIGS,
    GOOD_SPEC,
    OH58C,
    SMALL,
    SPECS,
    check_one_line,
    config_with,
    spec_with,
)

TIME_LIMIT_S = 10.0


@pytest.fixture(scope="module")
def catalog(tmp_path_factory):
    path = tmp_path_factory.mktemp("bad") / "small"
    run_sweep(str(SMALL), catalog=str(path), workers=1, batch_size=4, progress=False)
    return path


def invoke(args):
    t0 = time.monotonic()
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert time.monotonic() - t0 < TIME_LIMIT_S, result.output
    return result


def nested_arrays(n: int) -> str:
    return "[" * n + "]" * n


def nested_tables(n: int) -> str:
    return "{a = " * n + "1" + "}" * n


def fifo(path: Path) -> None:
    os.mkfifo(path)


def folder(path: Path) -> None:
    path.mkdir()


def sparse_17_mib(path: Path) -> None:
    with open(path, "wb") as f:
        f.truncate(17 * 2**20)


def _random_design(body: str) -> str:
    return GOOD_SPEC[: GOOD_SPEC.index("[grid]")] + "[random]\n" + body


# (id, content: text, bytes or a function making the file at a path, expected fragment)
SPEC_FILES = [
    ("spec-2000-nested-arrays", GOOD_SPEC + f"\nx = {nested_arrays(2000)}\n", "nested"),
    ("spec-2000-nested-tables", GOOD_SPEC + f"\nx = {nested_tables(2000)}\n", "nested"),
    ("spec-40-nested-arrays", GOOD_SPEC + f"\nx = {nested_arrays(40)}\n", "nested"),
    ("spec-fifo", fifo, "not a regular file"),
    ("spec-folder", folder, "folder"),
    ("spec-17-mib", sparse_17_mib, "bytes"),
    ("spec-not-utf8", b"name = '\xff\xfe'\n", "UnicodeDecodeError"),
    ("spec-empty-file", "", "spec.name"),
    ("spec-fs-1e308", spec_with("fs_hz = 25600", "fs_hz = 1e308"), "fs_hz"),
    ("spec-fs-inf", spec_with("fs_hz = 25600", "fs_hz = inf"), "fs_hz"),
    ("spec-duration-nan", spec_with("duration_s = 0.1", "duration_s = nan"), "duration_s"),
    ("spec-seed-2**64", spec_with("seed = 11", f"seed = {2**64}"), "spec.seed"),
    ("spec-seed-2**63", spec_with("seed = 11", f"seed = {2**63}"), "spec.seed"),
    ("spec-seed-negative", spec_with("seed = 11", "seed = -1"), "spec.seed"),
    ("spec-seed-float", spec_with("seed = 11", "seed = 1.5"), "spec.seed"),
    ("spec-torque-1e308", spec_with("[350.1]", "[1e308]"), "input_torque_nm"),
    ("spec-speed-1e-300", spec_with("[5454, 6060]", "[1e-300, 6060]"), "input_speed_rpm"),
    ("spec-speed-2e6", spec_with("[5454, 6060]", "[5454, 2e6]"), "input_speed_rpm"),
    ("spec-speed-inf", spec_with("[5454, 6060]", "[5454, inf]"), "input_speed_rpm"),
    ("spec-speed-not-a-list", spec_with("[5454, 6060]", "6060"), "input_speed_rpm"),
    ("spec-speed-empty-list", spec_with("[5454, 6060]", "[]"), "input_speed_rpm"),
    ("spec-speed-duplicate", spec_with("[5454, 6060]", "[6060, 6060.0]"), "duplicate"),
    ("spec-planets-huge", spec_with("n_planets = [3, 4]", f"n_planets = [{2**62}]"), "n_planets"),
    ("spec-name-path", spec_with('name = "small"', 'name = "../up"'), "spec.name"),
    ("spec-name-empty", spec_with('name = "small"', 'name = ""'), "spec.name"),
    ("spec-model-empty", spec_with('model = "oh58c"', 'model = ""'), "spec.model"),
    ("spec-too-many-cases", spec_with("replicates = 2", "replicates = 10000000"), "cases"),
    ("spec-units-zero", spec_with("replicates = 2", "replicates = 2\nunits = 0"), "units"),
    ("spec-unit-id-2**63", spec_with("replicates = 2", f"replicates = 2\nunits = [{2**63}]"),
     "unit id"),
    ("spec-unit-count-2**62", spec_with("replicates = 2", f"replicates = 2\nunits = {2**62}"),
     "unit count"),
    ("spec-unknown-fault", spec_with("replicates = 2", 'replicates = 2\nfaults = ["dent:gear"]'),
     "faults"),
    ("spec-grid-fault-range",
     spec_with("replicates = 2", 'replicates = 2\nfaults = ["crack:pinion:depth=0.2..2mm"]'),
     "[random]"),
    ("spec-signal-units", spec_with("noise_g = 0.02", 'noise_g = 0.02\nunits = "mm"'), "units"),
    ("spec-noise-and-snr", spec_with("noise_g = 0.02", "noise_g = 0.02\nsnr_db = 20"), "snr_db"),
    ("spec-floor-modulation-2",
     spec_with("noise_g = 0.02", "noise_g = 0.02\nfloor_modulation = 2"), "floor_modulation"),
    ("spec-floor-band-reversed",
     spec_with("noise_g = 0.02", "noise_g = 0.02\nfloor_band_hz = [500, 50]"), "floor_band_hz"),
    ("spec-profile-kind", GOOD_SPEC + '\n[profile]\nspeed_fluctuation = "square"\n',
     "speed_fluctuation"),
    ("spec-profile-axis", GOOD_SPEC + "\n[profile]\nspeed_fluctuation_pct = 1.0\n",
     "sweep axis"),
    ("spec-profile-blades", GOOD_SPEC + "\n[profile]\nn_blades = 13\n", "n_blades"),
    ("spec-ramp-to-zero", GOOD_SPEC + "\n[profile]\nramp_to_rpm = 0\n", "ramp_to_rpm"),
    ("spec-ripple-to-zero",
     spec_with("replicates = 2", "replicates = 2\ntorque_fluctuation_pct = [60.0]")
     + "\n[profile]\ntorque_mast_pct = 50.0\n", "torque"),
    ("spec-random-ten-million",
     _random_design("n = 10000000\ninput_speed_rpm = [5000, 6000]\n"), "10,000,000 cases"),
    ("spec-random-n-zero", _random_design("n = 0\ninput_speed_rpm = [5000, 6000]\n"), "random.n"),
    ("spec-random-method", _random_design('n = 3\nmethod = "sobol"\ninput_speed_rpm = [5000, 6000]\n'),
     "method"),
    ("spec-random-three-values", _random_design("n = 3\ninput_speed_rpm = [5000, 5500, 6000]\n"),
     "[low, high]"),
    ("spec-random-all-fixed", _random_design("n = 3\n"), "every axis is fixed"),
    ("spec-random-healthy-one",
     _random_design("n = 3\ninput_speed_rpm = [5000, 6000]\nhealthy_fraction = 1.0\n"),
     "healthy_fraction"),
]

CONFIG_FILES = [
    ("config-2000-nested-tables", OH58C + f"\nx = {nested_tables(2000)}\n", "nested"),
    ("config-2000-nested-arrays", OH58C + f"\nx = {nested_arrays(2000)}\n", "nested"),
    ("config-fifo", fifo, "not a regular file"),
    ("config-folder", folder, "folder"),
    ("config-not-utf8", b"\xff\xfe\x00", "UnicodeDecodeError"),
    ("config-empty-file", "", "config"),
    ("config-density-inf", config_with("density = 7850.0", "density = inf"), "density"),
    ("config-planets-huge", config_with("n_planets = 4 ", f"n_planets = {2**62} "), "n_planets"),
]

# {spec}: the small spec; {closed}: a TCP port nobody listens on; run in a folder holding a file
# somefile.txt, a symlink loop 'loop', a FIFO pipe.nc and a text file notes.json (not a
# scheduler file)
CLI_ARGS = [
    ("simulate-out-too-long", ["simulate", "--out", "a" * 5000 + ".nc"], "too long"),
    ("simulate-out-name-too-long", ["simulate", "--out", "a" * 300 + ".nc"], "longer than"),
    ("simulate-out-through-file", ["simulate", "--out", "somefile.txt/x.nc"], "is a file"),
    ("simulate-out-symlink-loop", ["simulate", "--out", "loop/x.nc"], "symlink loop"),
    ("simulate-out-missing-folder", ["simulate", "--out", "nodir/x.nc"], "does not exist"),
    ("simulate-zarr-missing-folder", ["simulate", "--out", "nodir/x.zarr"], "does not exist"),
    ("simulate-out-read-only", ["simulate", "--duration", "0.05", "--out", "/sys/x.nc"], "--out"),
    ("simulate-plot-missing-folder", ["simulate", "--out", "x.nc", "--plot", "nodir/x.png"],
     "--plot"),
    ("modes-plot-through-file", ["modes", "--plot", "somefile.txt/m.png"], "--plot"),
    ("campbell-plot-missing-folder", ["campbell", "--speeds", "0:6000:3", "--plot", "no/c.png"],
     "--plot"),
    ("simulate-fs-1e308", ["simulate", "--fs", "1e308", "--out", "x.nc"], "fs_hz"),
    ("simulate-fs-1e308-long", ["simulate", "--fs", "1e308", "--duration", "60", "--out", "x.nc"],
     "fs_hz"),
    ("simulate-duration-inf", ["simulate", "--duration", "inf", "--out", "x.nc"], "--duration"),
    ("simulate-speed-nan", ["simulate", "--speed", "nan", "--out", "x.nc"], "--speed"),
    ("simulate-speed-1e-300", ["simulate", "--speed", "1e-300", "--out", "x.nc"],
     "input_speed_rpm"),
    ("simulate-torque-1e308", ["simulate", "--torque", "1e308", "--out", "x.nc"],
     "input_torque_nm"),
    ("simulate-noise-nan", ["simulate", "--noise", "nan", "--out", "x.nc"], "--noise"),
    ("simulate-seed-2**64", ["simulate", "--seed", str(2**64), "--out", "x.nc"], "case.seed"),
    ("simulate-unit-2**64", ["simulate", "--unit", str(2**64), "--out", "x.nc"], "case.unit"),
    ("simulate-floor-shape", ["simulate", "--floor", "1", "--floor-shape", "purple",
                              "--out", "x.nc"], "floor_shape"),
    ("simulate-floor-modulation", ["simulate", "--floor-modulation", "2", "--out", "x.nc"],
     "floor_modulation"),
    ("simulate-tacho-text-ppr", ["simulate", "--tacho", "A:x", "--out", "x.nc"], "--tacho"),
    ("simulate-ramp-to-1e308", ["simulate", "--profile", "ramp:6000:1e308", "--out", "x.nc"],
     "--profile"),
    ("simulate-ramp-below-1-rpm", ["simulate", "--profile", "ramp:6000:0.5", "--out", "x.nc"],
     "--profile"),
    ("simulate-fault-empty", ["simulate", "--fault", "", "--out", "x.nc"], "--fault"),
    ("simulate-channels-empty", ["simulate", "--channels", "", "--out", "x.nc"], "--channels"),
    ("indicators-fifo", ["indicators", "pipe.nc"], "not a regular file"),
    ("indicators-reference-fifo", ["indicators", "x.nc", "--reference", "pipe.nc"],
     "--reference"),
    ("modes-speed-1e308", ["modes", "--speed", "1e308"], "--speed"),
    ("kinematics-speed-1e308", ["kinematics", "--speed", "1e308"], "--speed"),
    ("sensitivity-speed-1e308", ["sensitivity", "--speed", "1e308", "--params", "all_stiffness",
                                 "--out", "s"], "--speed"),
    ("campbell-speeds-1e308", ["campbell", "--speeds", "0:1e308:3", "--plot", "c.png"],
     "--speeds"),
    ("modes-max-freq-nan", ["modes", "--max-freq", "nan"], "--max-freq"),
    ("modes-max-freq-inf", ["modes", "--max-freq", "inf"], "--max-freq"),
    ("modes-speed-inf", ["modes", "--speed", "inf"], "--speed"),
    ("kinematics-speed-nan", ["kinematics", "--speed", "nan"], "--speed"),
    ("campbell-speeds-nan-end", ["campbell", "--speeds", "0:nan:3", "--plot", "c.png"],
     "--speeds"),
    ("campbell-speeds-nan-start", ["campbell", "--speeds", "nan:10:3", "--plot", "c.png"],
     "--speeds"),
    ("campbell-speeds-fraction", ["campbell", "--speeds", "0:10:2.5", "--plot", "c.png"],
     "--speeds"),
    ("campbell-max-freq-nan", ["campbell", "--speeds", "0:10:3", "--max-freq", "nan",
                               "--plot", "c.png"], "--max-freq"),
    ("campbell-max-freq-zero", ["campbell", "--speeds", "0:10:3", "--max-freq", "0",
                                "--plot", "c.png"], "--max-freq"),
    ("population-speed-1e-300", ["population", "--speed", "1e-300"], "--speed"),
    ("population-torque-1e308", ["population", "--torque", "1e308"], "--torque"),
    ("population-noise-nan", ["population", "--noise", "nan"], "--noise"),
    ("sensitivity-step-too-big", ["sensitivity", "--step", "0.7", "--out", "s"], "step"),
    ("sensitivity-unknown-param", ["sensitivity", "--params", "nope", "--out", "s"], "--params"),
    ("sensitivity-out-through-file", ["sensitivity", "--params", "all_stiffness",
                                      "--out", "somefile.txt/s"], "--out"),
    ("reproduce-out-through-file", ["reproduce", "--out", "somefile.txt/r"], "--out"),
    ("reproduce-noise-nan", ["reproduce", "--out", "r", "--noise", "nan"], "--noise"),
    ("sweep-workers-unbounded", ["sweep", "{spec}", "--workers", "100000"], "--workers"),
    ("sweep-workers-over-limit", ["sweep", "{spec}", "--workers", str(MAX_WORKERS + 1)],
     "--workers"),
    ("run-workers-unbounded", ["run", "--spec", "{spec}", "--workers", "100000"], "--workers"),
    ("sweep-batch-size-zero", ["sweep", "{spec}", "--batch-size", "0"], "--batch-size"),
    ("sweep-scheduler-closed-port", ["sweep", "{spec}", "--scheduler", "tcp://127.0.0.1:{closed}"],
     "--scheduler"),
    ("sweep-scheduler-not-a-file", ["sweep", "{spec}", "--scheduler", "notes.json"],
     "not a Dask scheduler file"),
    ("sweep-scheduler-missing", ["sweep", "{spec}", "--scheduler", "nowhere.json"],
     "--scheduler"),
    ("sweep-scheduler-no-host", ["sweep", "{spec}", "--scheduler", "tcp://"], "--scheduler"),
    ("sweep-catalog-unknown-protocol", ["sweep", "{spec}", "--catalog", "foo://x"], "'foo'"),
    ("sweep-catalog-s3-uninstalled", ["sweep", "{spec}", "--catalog", "s3://bucket/x"], "'s3'"),
    ("sweep-catalog-through-file", ["sweep", "{spec}", "--catalog", "somefile.txt/cat",
                                    "--workers", "1"], "--catalog"),
    ("sweep-spec-char-device", ["sweep", "/dev/zero", "--workers", "1"], "not a regular file"),
    ("query-unknown-protocol", ["query", "foo://x"], "'foo'"),
    ("info-s3-uninstalled", ["info", "s3://bucket/x"], "'s3'"),
    ("verify-unknown-protocol", ["verify", "foo://x"], "'foo'"),
    ("evaluate-gcs-uninstalled", ["evaluate", "gs://bucket/x"], "'gs'"),
]

CATALOG_CASES = [  # {cat}: the shared catalog
    ("query-12000-term-chain",
     ["query", "{cat}", "--where", " or ".join(["wear_severity > 0"] * 12000)], "comparisons"),
    ("query-1001-term-chain",
     ["query", "{cat}", "--where", " and ".join(["wear_severity >= 0"] * 1001)], "comparisons"),
    ("query-where-empty", ["query", "{cat}", "--where", ""], "--where"),
    ("query-columns-empty", ["query", "{cat}", "--columns", ""], "--columns"),
    ("query-where-blank", ["query", "{cat}", "--where", "  \t "], "--where"),
    ("evaluate-where-empty", ["evaluate", "{cat}", "--where", ""], "--where"),
    ("query-where-huge-number", ["query", "{cat}", "--where", "wear_severity > 1e999"],
     "out of range"),
    ("query-where-string-vs-number", ["query", "{cat}", "--where", "wear_severity > 'high'"],
     "cannot compare"),
    ("query-where-100-parens",
     ["query", "{cat}", "--where", "(" * 100 + "wear_severity > 0" + ")" * 100], "nested"),
    ("query-parquet-out-missing-folder",
     ["query", "{cat}", "--format", "parquet", "--out", "{cat}/../nodir/x.parquet"], "--out"),
    ("signature-wear-inf", ["signature", "{cat}", "--speed", "6060", "--torque", "350.1",
                            "--planets", "4", "--wear", "inf"], "--wear"),
    ("signature-wear-nan", ["signature", "{cat}", "--speed", "6060", "--torque", "350.1",
                            "--planets", "4", "--wear", "nan"], "--wear"),
    ("signature-speed-nan", ["signature", "{cat}", "--speed", "nan", "--torque", "350.1",
                             "--planets", "4"], "--speed"),
    ("signature-planets-zero", ["signature", "{cat}", "--speed", "6060", "--torque", "350.1",
                                "--planets", "0"], "--planets"),
    ("signature-plot-missing-folder",
     ["signature", "{cat}", "--speed", "6060", "--torque", "350.1", "--planets", "4", "--plot",
      "{cat}/../nodir/s.png"], "--plot"),
    ("evaluate-far-nan", ["evaluate", "{cat}", "--far", "nan"], "--far"),
    ("evaluate-out-through-file", ["evaluate", "{cat}", "--out", "{cat}/manifest.json/ev"],
     "--out"),
]


def _drop(key):
    return lambda m: {k: v for k, v in m.items() if k != key}


def _set(key, value):
    return lambda m: {**m, key: value}


MANIFESTS = [  # (id, command, manifest.json: text or a function of the good manifest, fragment)
    ("manifest-list-query", "query", "[]", "not a JSON object"),
    ("manifest-null-info", "info", "null", "not a JSON object"),
    ("manifest-number-signature", "signature", "42", "not a JSON object"),
    ("manifest-not-json-query", "query", "{name: small", "not valid JSON"),
    ("manifest-empty-info", "info", "{}", "format version"),
    ("manifest-no-channels-info", "info", _drop("channels"), "'channels'"),
    ("manifest-no-channels-query", "query", _drop("channels"), "'channels'"),
    ("manifest-no-name-info", "info", _drop("name"), "'name'"),
    ("manifest-no-samples-signature", "signature", _drop("n_samples"), "'n_samples'"),
    ("manifest-channels-null-info", "info", _set("channels", None), "'channels'"),
    ("manifest-channels-text-query", "query", _set("channels", "A"), "'channels'"),
    ("manifest-channels-numbers-info", "info", _set("channels", [1, 2]), "'channels'"),
    ("manifest-fs-text-signature", "signature", _set("fs_hz", "fast"), "'fs_hz'"),
    ("manifest-batches-bool-info", "info", _set("n_batches", True), "'n_batches'"),
    ("manifest-no-format-evaluate", "evaluate", _drop("format_version"), "format version"),
]

COMMANDS = {
    "query": ["query", "{cat}"],
    "info": ["info", "{cat}"],
    "signature": ["signature", "{cat}", "--speed", "6060", "--torque", "350.1", "--planets", "4"],
    "evaluate": ["evaluate", "{cat}"],
}


def _write(path: Path, content) -> None:
    if callable(content):
        content(path)
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)


@pytest.mark.parametrize("name, content, fragment", SPEC_FILES, ids=[s[0] for s in SPEC_FILES])
def test_bad_spec_files(catalog, tmp_path, name, content, fragment):
    before = tree_digest(catalog)
    spec = tmp_path / "spec.toml"
    _write(spec, content)
    result = invoke(["sweep", spec, "--catalog", catalog, "--quiet", "--workers", "1"])
    check_one_line(result, fragment)
    assert tree_digest(catalog) == before
    assert [p.name for p in tmp_path.iterdir()] == ["spec.toml"]


@pytest.mark.parametrize("name, content, fragment", CONFIG_FILES, ids=[c[0] for c in CONFIG_FILES])
def test_bad_config_files(tmp_path, name, content, fragment):
    path = tmp_path / "bad.toml"
    _write(path, content)
    check_one_line(invoke(["modes", "--config", path]), fragment)
    assert [p.name for p in tmp_path.iterdir()] == ["bad.toml"]


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("name, args, fragment", CLI_ARGS, ids=[a[0] for a in CLI_ARGS])
def test_bad_cli_arguments(tmp_path, monkeypatch, name, args, fragment):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "somefile.txt").write_text("not a folder")
    (tmp_path / "notes.json").write_text("hello")
    os.symlink(tmp_path / "loop", tmp_path / "loop")
    os.mkfifo(tmp_path / "pipe.nc")
    before = sorted(p.name for p in tmp_path.iterdir())
    subst = {"{spec}": str(SMALL), "{closed}": str(_closed_port())}
    for key, value in subst.items():
        args = [a.replace(key, value) for a in args]
    check_one_line(invoke(args), fragment)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


@pytest.mark.parametrize("name, args, fragment", CATALOG_CASES, ids=[a[0] for a in CATALOG_CASES])
def test_bad_catalog_arguments(catalog, name, args, fragment):
    before = tree_digest(catalog)
    around = sorted(p.name for p in catalog.parent.iterdir())
    check_one_line(invoke([a.replace("{cat}", str(catalog)) for a in args]), fragment)
    assert tree_digest(catalog) == before
    assert sorted(p.name for p in catalog.parent.iterdir()) == around


@pytest.mark.parametrize("name, command, manifest, fragment", MANIFESTS,
                         ids=[m[0] for m in MANIFESTS])
def test_corrupt_manifests(catalog, tmp_path, name, command, manifest, fragment):
    copy = tmp_path / "copy"
    shutil.copytree(catalog, copy)
    if callable(manifest):
        manifest = json.dumps(manifest(json.loads((copy / "manifest.json").read_text())))
    (copy / "manifest.json").write_text(manifest)
    before = tree_digest(copy)
    check_one_line(invoke([a.replace("{cat}", str(copy)) for a in COMMANDS[command]]), fragment)
    assert tree_digest(copy) == before


def test_a_long_or_chain_within_the_cap_still_filters(catalog):
    where = " or ".join(["wear_severity > 0.5"] * 1000)
    result = invoke(["query", catalog, "--where", where, "--format", "json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.output[: result.output.rindex("]") + 1])
    assert len(rows) == 8 and all(r["wear_severity"] == 1.0 for r in rows)


def test_at_least_100_malformed_inputs():
    earlier = len(SPECS) + len(CONFIGS) + len(ARGS) + len(CATALOG_ARGS) + 1
    here = len(SPEC_FILES) + len(CONFIG_FILES) + len(CLI_ARGS) + len(CATALOG_CASES) + len(MANIFESTS)
    assert earlier + here >= 100
    names = [c[0] for t in (SPECS, CONFIGS, ARGS, CATALOG_ARGS, SPEC_FILES, CONFIG_FILES,
                            CLI_ARGS, CATALOG_CASES, MANIFESTS) for c in t]
    assert len(set(names)) == len(names)  # no case twice
