"""End-to-end sweeps on a real distributed.LocalCluster: layout, equality with single-case
computation, bit-identical catalogs from 1 and 2 workers, resume, spec mismatch."""

import contextlib
import io
import re
import shutil
import socket
import warnings
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import zarr

import cbmsynth
from cbmsynth.catalog.reader import Catalog
from cbmsynth.catalog.store import FORMAT_VERSION
from cbmsynth.errors import InputError
from cbmsynth.numerics import single_threaded
from cbmsynth.signals.simulate import Simulator
from cbmsynth.sweep.engine import run_sweep
from cbmsynth.sweep.spec import CASE_COLUMNS, case_from_row, load_spec
from cbmsynth.sweep.worker import SweepPlan, simulate_rows
from helpers import tree_digest

SPEC = Path(__file__).parents[1] / "data" / "specs" / "small.toml"
BATCH = 4


@pytest.fixture(scope="module")
def two_workers(tmp_path_factory):
    path = tmp_path_factory.mktemp("cat2") / "small"
    report = run_sweep(str(SPEC), catalog=str(path), workers=2, batch_size=BATCH, progress=False)
    return path, report


@contextlib.contextmanager
def port_taken(port: int):
    """Hold a TCP port on 127.0.0.1 (as another Dask cluster or a second sweep would); a port
    something else holds already is taken all the same."""
    with socket.socket() as sock:
        try:
            sock.bind(("127.0.0.1", port))
            sock.listen()
        except OSError:
            pass
        yield


@pytest.fixture(scope="module")
def one_worker_run(tmp_path_factory):
    """The one-worker sweep, run with progress and with Dask's default dashboard port (8787)
    taken; returns the catalog, the stderr text and the warnings raised."""
    path = tmp_path_factory.mktemp("cat1") / "small"
    err = io.StringIO()
    with port_taken(8787), warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with contextlib.redirect_stderr(err):
            run_sweep(str(SPEC), catalog=str(path), workers=1, batch_size=BATCH, progress=True)
    return path, err.getvalue(), [str(w.message) for w in caught]


@pytest.fixture(scope="module")
def one_worker(one_worker_run):
    return one_worker_run[0]


def test_the_dashboard_takes_a_free_port_and_prints_its_link(one_worker_run):
    """No "Port 8787 is already in use" warning when another cluster holds it: the embedded
    cluster's dashboard takes a free port on 127.0.0.1 and the sweep prints one line with it."""
    _, err, caught = one_worker_run
    assert not [w for w in caught if "already in use" in w], caught
    assert "already in use" not in err
    lines = [line for line in err.splitlines() if "dashboard" in line]
    assert len(lines) == 1, err
    port = re.search(r"http://127\.0\.0\.1:(\d+)/status", lines[0])
    assert port and int(port.group(1)) != 8787, lines[0]


def test_layout_counts_and_labels(two_workers):
    path, report = two_workers
    assert report.n_ok == 16 and report.n_failed == 0 and report.n_batches == 4
    cat = Catalog.open(str(path))
    cases = cat.cases()
    assert len(cases) == 16 and cases["case_id"].is_unique
    assert list(cases["row"]) == list(range(16))
    assert set(cases["severity_class"]) == {"none", "intermediate"}
    assert (cases["healthy"] == (cases["wear_severity"] == 0)).all()
    assert set(cases["fault_type"]) == {"none", "wear"}
    for ch in cat.channels:
        for name in ("kurtosis", "rms", "fe2_max", "fm4"):
            assert f"{name}__{ch}" in cases
    arr = zarr.open_array(str(path / "signals.zarr" / "acceleration"), mode="r")
    assert arr.shape == (16, 7, 2560) and arr.dtype == np.float32
    assert arr.chunks == (BATCH, 7, 2560)
    assert sorted(p.name for p in (path / "cases").iterdir()) == [
        f"part-{b:06d}.parquet" for b in range(4)
    ]
    assert len(list((path / "commits").iterdir())) == 4
    assert cat.manifest["status"] == "complete"
    assert np.isfinite(arr[:]).all()  # no unwritten chunk read back as fill value
    assert cat.manifest["format_version"] == FORMAT_VERSION and cat.manifest["tachometers"] == ["tacho_A"]
    # every channel's kind, location, position and axis, as coordinates of the signals
    sig = cat.signals()
    assert list(sig["channel_kind"].values) == ["shaft"] * 3 + ["casing"] * 4
    assert list(sig["channel_location"].values) == ["A:0", "B:1", "C:6", "input_housing",
                                                    "left_trunnion", "right_trunnion", "ring_gear"]
    assert sig["channel_x_m"].shape == (7,) and sig["channel_x_m"].attrs["units"] == "m"
    axis = np.stack([sig[f"channel_axis_{x}"].values for x in "xyz"], axis=1)
    np.testing.assert_allclose(np.linalg.norm(axis, axis=1), 1.0)
    # the profile axes are columns of the case table (this spec leaves them at 0)
    assert (cases["speed_fluctuation_pct"] == 0).all() and (
        cases["torque_fluctuation_pct"] == 0
    ).all()
    tach = zarr.open_array(str(path / "signals.zarr" / "tachometer"), mode="r")
    assert tach.shape == (16, 1, 2560) and tach.dtype == np.float32
    assert tach.chunks == (BATCH, 1, 2560)
    assert tach.metadata.dimension_names == ("case", "tacho", "time")
    assert tach.attrs["units"] == "V" and tach.attrs["long_name"] == "tachometer pulse train"
    assert np.isfinite(tach[:]).all()
    group = zarr.open_group(str(path / "signals.zarr"), mode="r")
    assert list(group["tacho"][:]) == ["tacho_A"] and list(group["tacho_shaft"][:]) == ["A"]
    assert list(group["pulses_per_rev"][:]) == [1] and list(group["tacho_angle_deg"][:]) == [0.0]
    # small: zstd stores the pulse trains at a few bytes per pulse
    chunks = list((path / "signals.zarr" / "tachometer" / "c").rglob("*"))
    assert sum(p.stat().st_size for p in chunks if p.is_file()) < 0.05 * tach.nbytes


def rising_edges(wave: np.ndarray, level: float) -> int:
    """Rising crossings of level / 2 (a pulse whose edge is at t = 0 starts at half level)."""
    x = np.concatenate([[0.0], wave])
    return int(((x[:-1] < level / 2) & (x[1:] >= level / 2)).sum())


def test_tachometer_pulses_follow_the_speed(two_workers, oh58c):
    path, _ = two_workers
    cat = Catalog.open(str(path))
    cases = cat.cases()
    spec = load_spec(SPEC)
    tach = cat.tachometer(cases=cases)
    assert tach.dims == ("case", "tacho", "time") and tach.attrs["units"] == "V"
    assert list(tach["tacho"].values) == ["tacho_A"] and tach["tacho_shaft"].values[0] == "A"
    assert list(tach["case"].values) == list(cases["case_id"])
    waves = tach.values
    duration = spec.signal.duration_s
    for i, row in cases.iterrows():
        revs = duration * row["input_speed_rpm"] / 60  # once per rev of the input shaft
        n = rising_edges(waves[i, 0], 5.0)
        assert abs(n - revs) <= 1, (i, n, revs)
        assert set(np.unique(waves[i, 0])) >= {0.0, 5.0}
    assert {rising_edges(w[0], 5.0) for w in waves} == {10, 11}  # 5454 and 6060 rpm, 0.1 s
    import cbmsynth

    with single_threaded():
        for i in (0, 15):
            case = case_from_row(cases.iloc[i], spec)
            sim = Simulator(cbmsynth.build_model(oh58c, n_planets=case.n_planets))
            alone, edges = sim.tachometers(case)
            np.testing.assert_array_equal(waves[i], alone)
            assert rising_edges(waves[i, 0], 5.0) == len(edges[0])
    # where-filtered like signals
    sel = cat.tachometer("n_planets == 3")
    assert sel.sizes["case"] == 8


def test_values_equal_computing_each_case_alone(two_workers, oh58c):
    """Bit for bit, with BLAS single-threaded as the engine runs it."""
    with single_threaded():
        _check_cases_alone(two_workers, oh58c)


def _check_cases_alone(two_workers, oh58c):
    path, _ = two_workers
    cat = Catalog.open(str(path))
    cases = cat.cases()
    spec = load_spec(SPEC)
    signals = cat.signals(cases=cases).values
    waves = cat.tachometer(cases=cases).values
    import cbmsynth

    m = cat.manifest
    # a one-case plan: the worker's indicator pipeline (order tracking from the tachometer, the
    # closed-form healthy reference) run on the case alone, outside any batch
    plan = SweepPlan(
        "unused://",
        oh58c.model_dump_json(),
        spec.signal.model_dump(mode="json"),
        tuple(cat.channels),
        1,
        1,
        m["n_lines"],
        len(oh58c.forcing[0].normal_a),
        profile=spec.profile.model_dump(mode="json"),
        seed=spec.seed,  # the baseline records' seeds derive from it
    )
    for i in (0, 7, 15):
        row = cases.iloc[i]
        case = case_from_row(row, spec)
        sim = Simulator(cbmsynth.build_model(oh58c, n_planets=case.n_planets))
        alone, _ = sim.accelerations(case)
        np.testing.assert_array_equal(signals[i], alone)
        np.testing.assert_array_equal(waves[i], sim.tachometers(case)[0])
        data, tacho, columns, status, error, _ = simulate_rows(
            plan, [{k: row[k] for k in CASE_COLUMNS}]
        )
        assert list(status) == ["ok"], error
        np.testing.assert_array_equal(data[0], alone)
        np.testing.assert_array_equal(tacho[0], waves[i])
        for ch in cat.channels:
            for name in ("kurtosis", "fm0", "fm4", "rms", "crest_factor", "fe2_max", "fe2_h2"):
                assert row[f"{name}__{ch}"] == pytest.approx(
                    columns[f"{name}__{ch}"][0], rel=1e-12, nan_ok=True
                )


def test_one_and_two_workers_give_bit_identical_catalogs(two_workers, one_worker):
    assert tree_digest(two_workers[0]) == tree_digest(one_worker)


def test_resume_completes_only_missing_batches(two_workers, tmp_path):
    path = tmp_path / "small"
    shutil.copytree(two_workers[0], path)
    before = tree_digest(path)
    for b in (1, 3):
        (path / "commits" / f"batch-{b:06d}.json").unlink()
        (path / "cases" / f"part-{b:06d}.parquet").unlink()
    assert len(Catalog.open(str(path)).cases()) == 8  # uncommitted batches are invisible
    report = run_sweep(str(SPEC), catalog=str(path), workers=1, batch_size=BATCH, progress=False)
    assert report.batches_run == 2 and report.n_ok == 8
    assert tree_digest(path) == before
    assert Catalog.open(str(path)).cases()["case_id"].is_unique
    again = run_sweep(str(SPEC), catalog=str(path), workers=1, batch_size=BATCH, progress=False)
    assert again.batches_run == 0


def test_a_different_spec_is_refused_unless_overwrite(two_workers, tmp_path):
    path = tmp_path / "small"
    shutil.copytree(two_workers[0], path)
    before = tree_digest(path)
    other = tmp_path / "other.toml"
    other.write_text(SPEC.read_text().replace("seed = 11", "seed = 12"))
    with pytest.raises(InputError, match="different sweep"):
        run_sweep(str(other), catalog=str(path), workers=1, batch_size=BATCH, progress=False)
    with pytest.raises(InputError, match="different sweep"):
        run_sweep(str(SPEC), catalog=str(path), workers=1, batch_size=8, progress=False)
    assert tree_digest(path) == before


def test_ml_batches_and_splits(two_workers):
    cat = Catalog.open(str(two_workers[0]))
    split = cat.split(seed=3)
    assert set(split["split"]) <= {"train", "validation", "test"}
    # replicates of one operating point never straddle splits
    assert (split.groupby("point_id")["split"].nunique() == 1).all()
    again = cat.split(seed=3)
    assert (again.set_index("case_id")["split"] == split.set_index("case_id")["split"]).all()
    seen = []
    for name in ("train", "validation", "test"):
        n = 0
        for x, y in cat.batches(batch_size=3, split=name, label="severity_class", seed=3):
            assert x.shape[1:] == (7, 2560) and x.dtype == np.float32 and x.shape[0] == y.size
            assert x.shape[0] <= 3 and set(y) <= {0, 2}
            n += y.size
        seen.append(n)
    assert sum(seen) == 16
    ((x, y),) = list(
        cat.batches(
            batch_size=16, label="wear_severity", channels=["A_input_lateral"], shuffle=False
        )
    )
    signals = cat.signals().values
    np.testing.assert_array_equal(x[:, 0], signals[:, 0])
    np.testing.assert_array_equal(y, cat.cases()["wear_severity"].to_numpy())


def test_queries_and_signature(two_workers):
    cat = Catalog.open(str(two_workers[0]))
    sel = cat.cases("wear_severity > 0.5 and n_planets in [4]")
    assert len(sel) == 4 and (sel["wear_severity"] == 1.0).all() and (sel["n_planets"] == 4).all()
    with pytest.raises(InputError):
        cat.cases("__import__('os').system('true')")
    sig = cat.signature(6000, 350.1, 4)
    assert sig.attrs["input_speed_rpm"] == 6060 and sig.attrs["n_records"] == 2
    lines = sig.line_frequency_hz.values
    np.testing.assert_allclose(lines[:5], 19 * 6060 / 60 * np.arange(1, 6))
    with pytest.raises(InputError, match="outside the catalog's range"):
        cat.signature(7000, 350.1, 4)
    with pytest.raises(InputError, match="planets"):
        cat.signature(6060, 350.1, 5)


def test_sweep_into_an_fsspec_url(tmp_path):
    """memory:// is shared only within one process, so the workers run in-process here."""
    import fsspec
    from dask.distributed import LocalCluster

    url = "memory://engine-test/small"
    with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        report = run_sweep(
            str(SPEC),
            catalog=url,
            scheduler=cluster.scheduler_address,
            batch_size=BATCH,
            progress=False,
        )
    assert report.n_ok == 16
    cat = Catalog.open(url)
    assert len(cat.cases()) == 16
    local = tmp_path / "small"
    run_sweep(str(SPEC), catalog=str(local), workers=1, batch_size=BATCH, progress=False)
    np.testing.assert_array_equal(cat.signals().values, Catalog.open(str(local)).signals().values)
    fsspec.filesystem("memory").rm("/engine-test", recursive=True)


FLUCT_SPEC = """
name = "fluct"
model = "oh58c"
seed = 3

[signal]
fs_hz = 25600
duration_s = 0.1
noise_g = 0.02

[profile]
speed_fluctuation = "sine"
speed_fluctuation_hz = 5.0

[grid]
wear_severity = [0.0, 1.0]
input_torque_nm = [350.1]
input_speed_rpm = [6060]
n_planets = [4]
speed_fluctuation_pct = [0, 0.5]
replicates = 1
"""


def test_a_speed_fluctuation_axis_sweep(tmp_path, oh58c):
    """speed_fluctuation_pct = [0, 0.5]: distinct cases whose rows carry the amplitude, computed
    as each case alone, bit-identical from 1 and 2 workers."""
    spec_path = tmp_path / "fluct.toml"
    spec_path.write_text(FLUCT_SPEC)
    one, two = tmp_path / "one", tmp_path / "two"
    report = run_sweep(str(spec_path), catalog=str(one), workers=1, batch_size=2, progress=False)
    assert report.n_ok == 4 and report.n_failed == 0, report.failures
    run_sweep(str(spec_path), catalog=str(two), workers=2, batch_size=2, progress=False)
    assert tree_digest(one) == tree_digest(two)

    cat = Catalog.open(str(one))
    cases = cat.cases()
    assert len(cases) == 4 and cases["case_id"].is_unique
    assert sorted(cases["speed_fluctuation_pct"]) == [0.0, 0.0, 0.5, 0.5]
    assert cases.groupby("speed_fluctuation_pct")["condition_id"].nunique().to_dict() == {
        0.0: 1,
        0.5: 1,
    }
    assert cases["condition_id"].nunique() == 2
    conditions = cat.conditions()
    assert sorted(conditions["speed_fluctuation_pct"]) == [0.0, 0.5]
    assert len(cat.cases("speed_fluctuation_pct > 0")) == 2
    assert cat.info()["ranges"]["speed_fluctuation_pct"] == [0.0, 0.5]

    spec = load_spec(spec_path)
    signals, waves = cat.signals(cases=cases).values, cat.tachometer(cases=cases).values
    import cbmsynth

    with single_threaded():  # as the workers run (the model's eigensolutions too)
        sim = Simulator(cbmsynth.build_model(oh58c, n_planets=4))
        for i, row in cases.iterrows():
            case = case_from_row(row, spec)
            assert case.profile.speed_fluctuation_pct == row["speed_fluctuation_pct"]
            assert case.profile.speed_fluctuation_hz == 5.0
            np.testing.assert_array_equal(signals[i], sim.accelerations(case)[0])
            alone, edges = sim.tachometers(case)
            np.testing.assert_array_equal(waves[i], alone)
            assert rising_edges(waves[i, 0], 5.0) == len(edges[0])
    # the fluctuation moves the pulses: same speed, different edge times
    steady = waves[cases["speed_fluctuation_pct"].to_numpy() == 0][0, 0]
    varying = waves[cases["speed_fluctuation_pct"].to_numpy() == 0.5][0, 0]
    assert not np.array_equal(steady, varying)
    # the signature picks the steady point by default, the fluctuating one on request
    assert cat.signature(6060, 350.1, 4).attrs["speed_fluctuation_pct"] == 0.0
    sig = cat.signature(6060, 350.1, 4, speed_fluctuation_pct=0.5)
    assert sig.attrs["speed_fluctuation_pct"] == 0.5 and sig.attrs["n_records"] == 1


def test_tachometer_settings_of_the_spec(tmp_path):
    """No tachometer: an empty tacho axis, no chunks, a catalog that verifies. An unknown shaft
    fails the whole sweep before the catalog is touched (it would fail every case)."""
    from cbmsynth.catalog.verify import verify

    base = FLUCT_SPEC.replace("speed_fluctuation_pct = [0, 0.5]", "")
    none = tmp_path / "none.toml"
    none.write_text(base.replace("noise_g = 0.02", "noise_g = 0.02\ntachometers = []"))
    path = tmp_path / "none"
    report = run_sweep(str(none), catalog=str(path), workers=1, batch_size=1, progress=False)
    assert report.n_ok == 2 and not report.batch_errors
    cat = Catalog.open(str(path))
    assert cat.tachometers == [] and cat.tachometer().shape == (2, 0, 2560)
    assert not (path / "signals.zarr" / "tachometer" / "c").exists()
    assert verify(str(path)).ok

    bad = tmp_path / "bad.toml"
    bad.write_text(
        base.replace("noise_g = 0.02", 'noise_g = 0.02\ntachometers = [{name = "t", shaft = "Z"}]')
    )
    with pytest.raises(InputError, match=r"^signal\.tachometers\.0\.shaft: not a shaft"):
        run_sweep(str(bad), catalog=str(tmp_path / "bad"), workers=1, progress=False)
    assert not (tmp_path / "bad").exists()


def test_units_in_a_catalog(tmp_path):
    """A sweep over gearbox units: unit_id labels every case, the units' records differ, a split
    grouped by unit keeps every unit in one split, and the workers' records equal single-case
    simulation of the same rows."""
    spec_path = SPEC.parent / "units.toml"
    path = tmp_path / "units"
    report = run_sweep(str(spec_path), catalog=str(path), workers=1, batch_size=BATCH,
                       progress=False)
    assert report.n_failed == 0
    cat = Catalog.open(str(path))
    cases = cat.cases()
    assert sorted(cases["unit_id"].unique()) == [0, 1, 2]
    split = cat.split(seed=1, group="unit_id")
    assert (split.groupby("unit_id")["split"].nunique() == 1).all()
    x = cat.signals().values
    healthy = cases.index[(cases["wear_severity"] == 0) & (cases["replicate"] == 0)]
    rms = np.sqrt((x[healthy, 0].astype(float) ** 2).mean(axis=-1))
    assert np.ptp(rms) > 0.05 * rms.mean()  # three different gearboxes
    assert np.isfinite(cases["fe2_max__A_input_lateral"]).all()
    spec = load_spec(spec_path)
    row = cases.iloc[int(healthy[1])]
    case = case_from_row(row, spec)
    assert case.unit == row["unit_id"]
    model = cbmsynth.build_model(cbmsynth.load_config(spec.model), n_planets=4)
    with single_threaded():
        direct, _ = Simulator(model, spec.signal.channels).accelerations(case)
    np.testing.assert_array_equal(direct, x[int(healthy[1])])


def test_local_faults_in_a_catalog(tmp_path):
    """A sweep over local fault sets: the label columns carry each case's type, component, size
    and normalised severity, the manifest the class bounds, a faulty record differs from its
    healthy neighbour, and the worker's record equals single-case simulation."""
    spec_path = SPEC.parent / "local_faults.toml"
    path = tmp_path / "local"
    report = run_sweep(str(spec_path), catalog=str(path), workers=1, batch_size=BATCH,
                       progress=False)
    assert report.n_failed == 0
    cat = Catalog.open(str(path))
    assert cat.manifest["severity_classes"]["upper_bounds"]["crack"] == [0.0, 0.25, 0.5]
    assert cat.manifest["label_encodings"] == cat.label_encodings()
    assert cat.manifest["label_encodings"]["fault_type"]["classes"][:3] == ["none", "wear", "crack"]
    cases = cat.cases().set_index("faults", drop=False)
    crack = cases[(cases["faults"] == "crack:pinion:tooth=3:depth=2mm")
                  & (cases["wear_severity"] == 0)].iloc[0]
    assert (crack["fault_type"], crack["fault_component"], crack["fault_tooth"]) == (
        "crack", "pinion", 3)
    assert crack["fault_size"] == 2.0 and crack["fault_size_unit"] == "mm"
    assert 0.5 < crack["severity"] < 0.6 and crack["severity_class"] == "severe"
    both = cases[cases["faults"].str.contains("chip") & (cases["wear_severity"] == 1)].iloc[0]
    assert both["fault_type"] == "bearing_inner+chip+wear" and not both["healthy"]
    healthy = cases[(cases["faults"] == "none") & (cases["wear_severity"] == 0)]
    assert healthy["healthy"].all() and (healthy["fault_type"] == "none").all()
    # the crack lifts FM4 over its healthy neighbour (same condition, its own noise seed)
    assert crack["fm4__A_input_lateral"] > 2 * healthy["fm4__A_input_lateral"].iloc[0]
    x = cat.signals().values
    spec = load_spec(spec_path)
    case = case_from_row(crack, spec)
    assert case.faults and case.faults[0].type == "crack"
    model = cbmsynth.build_model(cbmsynth.load_config(spec.model), n_planets=4)
    with single_threaded():
        direct, _ = Simulator(model, spec.signal.channels).accelerations(case)
    np.testing.assert_array_equal(direct, x[int(crack["row"])])


def test_a_fault_the_model_cannot_carry_fails_before_the_catalog(tmp_path):
    spec = tmp_path / "bad.toml"
    spec.write_text((SPEC.parent / "local_faults.toml").read_text().replace(
        "tooth=3:depth=2mm", "tooth=30:depth=2mm"))
    with pytest.raises(InputError, match="teeth 0..18"):
        run_sweep(str(spec), catalog=str(tmp_path / "cat"), workers=1, progress=False)
    assert not (tmp_path / "cat").exists()


def test_the_catalog_describes_itself(two_workers):
    """Format 5: plain xarray, pandas and pyarrow readers see the labels, units, conventions and
    checksums without cbmsynth; the dataset card is the manifest's."""
    import warnings

    import pandas as pd
    import xarray as xr

    from cbmsynth.catalog.card import dataset_card

    path, _ = two_workers
    cat = Catalog.open(str(path))
    cases = cat.cases()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no consolidated-metadata (or any other) warning
        ds = xr.open_zarr(path / "signals.zarr")
        refs = xr.open_zarr(path / "references.zarr")
    assert ds.attrs["Conventions"] == "CF-1.11" and "AIAA 2009-4887" in ds.attrs["references"]
    assert ds.acceleration.attrs["units"] == "m s-2"
    # CF: the auxiliary coordinates are named on the variable (xarray reads them from there)
    stored = zarr.open_array(str(path / "signals.zarr" / "acceleration"), mode="r").attrs
    assert {"severity_class", "input_speed_rpm", "channel_kind"} <= set(stored["coordinates"].split())
    # every parameter and label is a case coordinate, equal to the case table's column
    for name in ("input_speed_rpm", "n_planets", "wear_severity", "severity_class", "healthy",
                 "fault_type", "unit_id", "condition_id"):
        assert name in ds.coords and ds[name].dims == ("case",), name
        assert list(ds[name].values) == list(cases[name]), name
    assert list(ds["case"].values) == list(cases["case_id"])
    assert list(ds["channel_direction"].values)[:3] == ["uy"] * 3
    # groupby by a label: xarray needs the group in memory (chunks=None, or Catalog.signals)
    by_class = xr.open_zarr(path / "signals.zarr", chunks=None).acceleration.groupby(
        "severity_class").mean()
    assert list(by_class["severity_class"].values) == ["intermediate", "none"]
    counts = cat.signals().groupby("severity_class").count().isel(channel=0, time=0)
    assert dict(zip(counts["severity_class"].values, counts.values.tolist(), strict=True)) == {
        "intermediate": 8, "none": 8}
    # the references carry their conditions
    cond = cat.conditions()
    assert list(refs["condition"].values) == list(cond["condition_id"])
    np.testing.assert_array_equal(refs["input_speed_rpm"].values, cond["input_speed_rpm"])
    assert refs.line_amplitude.dims == ("condition", "channel", "line")
    chunk_files = [p for p in (path / "references.zarr" / "line_amplitude" / "c").rglob("*")
                   if p.is_file()]
    assert len(chunk_files) == 1  # 4 conditions: one chunk (REFERENCE_CHUNK per chunk)
    assert refs.line_amplitude.attrs["units"] == "m s-2"
    # every array's chunks end in a crc32c checksum
    for group in ("signals.zarr", "references.zarr"):
        for name, arr in zarr.open_group(str(path / group), mode="r").arrays():
            assert arr.metadata.codecs[-1].to_dict()["name"] == "crc32c", (group, name)
    # plain pandas and pyarrow readers
    frame = pd.read_parquet(path / "cases")
    assert len(frame) == 16 and set(frame.columns) == set(cases.columns)
    assert cat.dataset().count_rows() == 16
    assert pq.ParquetFile(path / "cases" / "part-000000.parquet").metadata.num_rows == BATCH
    pq.read_table(path / "cases" / "part-000000.parquet", page_checksum_verification=True)
    # the dataset card
    card = (path / "README.md").read_text()
    assert card == dataset_card(cat.manifest)
    assert "16 cases in 4 batches" in card and "`ring_gear`" in card
    assert "| wear | 0 | 0.5 | 1 |" in card
    # its summaries
    summary = repr(cat)
    assert "'small'" in summary and f"format {FORMAT_VERSION}" in summary
    assert "4/4 batches of 16 cases" in summary
    assert cat.to_dict()["n_ok"] == 16 and len(cat.to_frame("n_planets == 3")) == 8
    g = cat.signals(units="g")
    assert g.attrs["units"] == "9.80665 m s-2"
    np.testing.assert_allclose(g.isel(case=0).values * 9.80665, cat.signals().isel(case=0).values,
                               rtol=1e-6)


def test_a_batch_too_large_for_a_worker_is_refused_naming_the_size_that_fits(tmp_path):
    """60 s records at 102.4 kHz on 7 channels and a tachometer: 16 cases would hold 2.9 GiB."""
    spec = load_spec(SPEC).model_dump(mode="json")
    spec["signal"].update(duration_s=60.0, fs_hz=102400.0)
    from cbmsynth.sweep.spec import parse_spec

    target = tmp_path / "big"
    with pytest.raises(InputError) as caught:
        run_sweep(parse_spec(spec), catalog=str(target), workers=1, batch_size=16, progress=False)
    text = str(caught.value)
    assert text.startswith("batch_size: a batch of 16 cases of 8 channels x 6144000 samples")
    assert "use --batch-size 2 or fewer" in text and "\n" not in text
    assert not target.exists()  # refused before anything was written


def test_reference_chunks_have_one_owner_each_and_cover_every_condition():
    """references.zarr holds REFERENCE_CHUNK conditions per chunk (its files grow with batches,
    not conditions); each chunk is written whole by the batch of its first condition's first case."""
    import pandas as pd

    from cbmsynth.catalog.store import REFERENCE_CHUNK
    from cbmsynth.sweep.engine import _reference_owners

    rng = np.random.default_rng(0)
    n, batch = 1000, 16
    # conditions in order of first appearance, each repeated a few times (replicates, units)
    cond = np.sort(rng.integers(0, 300, n))
    first = pd.Series(cond).drop_duplicates().index.to_numpy()  # each condition's first row
    owners = _reference_owners(first, batch)
    chunks = sorted(j for per_batch in owners.values() for j in per_batch)
    assert chunks == list(range(-(-len(first) // REFERENCE_CHUNK)))  # one owner each
    for b, per_batch in owners.items():  # the batch of the chunk's first condition's first case
        for j in per_batch:
            assert first[j * REFERENCE_CHUNK] // batch == b


def test_coordinates_written_a_chunk_at_a_time_hold_the_whole_table(two_workers, tmp_path,
                                                                    monkeypatch):
    """The client writes the case and condition coordinates and the conditions table a chunk
    (COORD_CHUNK) at a time, so its memory does not grow with the sweep: in chunks of 3, the
    16 cases and 4 conditions of the small sweep read back exactly as in one chunk, and the
    signals and fragments are byte-identical. The cluster keeps DASK_LOG_LENGTH debugging
    messages, not Dask's 1,000 (each holds a whole task)."""
    import dask
    import xarray as xr

    from cbmsynth.catalog.store import CONDITIONS
    from cbmsynth.catalog.verify import verify
    from cbmsynth.sweep import engine

    monkeypatch.setattr(engine, "COORD_CHUNK", 3)
    # Dask's debugging logs keep whole tasks: the sweep's client, scheduler and workers keep 50
    logs = {}
    start = engine._client

    def client(workers, scheduler):
        c, cluster = start(workers, scheduler)
        key = "distributed.admin.low-level-log-length"
        logs["client"] = dask.config.get(key)
        logs["workers"] = set(c.run(lambda: dask.config.get(key)).values())
        return c, cluster

    monkeypatch.setattr(engine, "_client", client)
    path = tmp_path / "small"
    run_sweep(str(SPEC), catalog=str(path), workers=1, batch_size=BATCH, progress=False)
    assert logs == {"client": engine.DASK_LOG_LENGTH, "workers": {engine.DASK_LOG_LENGTH}}
    whole = two_workers[0]
    for group, dim, n in (("signals.zarr", "case", 16), ("references.zarr", "condition", 4)):
        a = xr.open_zarr(str(whole / group), consolidated=True)
        b = xr.open_zarr(str(path / group), consolidated=True)
        names = [c for c in a.coords if a[c].dims == (dim,)]
        assert "case" in names or "condition" in names
        assert len(names) > 5
        for name in names:
            assert zarr.open_array(str(path / group / name), mode="r").chunks == (3,)
            np.testing.assert_array_equal(b[name].values, a[name].values)
        assert a.sizes[dim] == b.sizes[dim] == n
    assert pq.ParquetFile(path / CONDITIONS).metadata.num_row_groups == 2
    assert pq.read_table(path / CONDITIONS).equals(pq.read_table(whole / CONDITIONS))
    for sub in ("cases", "commits", "signals.zarr/acceleration/c", "signals.zarr/tachometer/c"):
        assert tree_digest(path / sub) == tree_digest(whole / sub)
    report = verify(str(path))  # every chunk of every coordinate is read and checked
    assert report.ok, report.problems
