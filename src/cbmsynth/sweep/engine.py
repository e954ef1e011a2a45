"""The sweep engine: expand a spec, preallocate the catalog, fan batches out over Dask workers.

Cases are sorted so that cases of one model key (planet count, speed) are contiguous, cut into
fixed-size batches aligned to the Zarr chunks (one chunk per batch, so no two tasks ever write one
chunk), and submitted with a bounded number of tasks in flight: memory does not grow with the sweep
size. Workers write their own Zarr region, Parquet fragment and commit marker; the client only keeps
counts. Re-running a sweep on its catalog completes only the batches without a commit marker.
"""

from __future__ import annotations

import collections
import errno
import hashlib
import importlib.util
import io
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import dask
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import zarr
from zarr.codecs import BloscCodec, Crc32cCodec, ZstdCodec

from .. import __version__
from ..catalog.card import dataset_card, global_attributes
from ..catalog.labels import LABEL_COLUMNS, labels, severity_manifest
from ..catalog.lock import LOCK, TAKEOVER, CatalogLock
from ..catalog.reader import label_encodings
from ..catalog.store import (
    CARD,
    CASE_COORDS,
    CHANNEL_COORDS,
    COMMITS_DIR,
    CONDITION_COORDS,
    CONDITIONS,
    FORMAT_VERSION,
    MANIFEST,
    MARKER_RE,
    REFERENCE_CHUNK,
    REFERENCES_GROUP,
    SIGNALS_GROUP,
    CatalogStore,
    format_version_problem,
    is_leftover,
    is_local,
)
from ..config.loader import load_config
from ..config.schema import TransmissionConfig
from ..config.validation import Count, check
from ..errors import CbmsynthError, InputError
from ..model.build import build_model
from ..numerics import single_threaded
from ..signals.case import CF_UNITS, Case
from ..signals.faults import NO_FAULT, SIZE_UNITS, canonical_faults, parse_faults
from ..signals.sensors import select_channels
from ..signals.severity import fault_labels
from ..signals.simulate import Simulator
from .spec import (
    CONDITION_COLUMNS,
    CaseTable,
    SweepSpec,
    fault_checks,
    load_spec,
    spec_file,
    spec_hash,
)
from .worker import SweepPlan, run_batch

DEFAULT_BATCH_SIZE = 16
#: the records of one batch a worker holds at once (signals and tachometers, float32); a case's
#: temporaries come on top (a few times its own record)
MAX_BATCH_BYTES = 512 * 2**20
#: failed cases listed in a report (all of them are in the catalog: status, error)
MAX_REPORTED_FAILURES = 1000
#: the manifest status while a catalog is being created (written before anything else)
CREATING = "creating"
#: cases (conditions) per chunk of the case (condition) coordinate arrays and per row group of
#: the conditions table: the client writes them a chunk at a time, so its memory does not grow
#: with the sweep (a table of at most this many keeps the single chunk zarr would choose)
COORD_CHUNK = 8192
#: messages and stimuli Dask keeps for debugging, per connection and per worker (default 1,000)
DASK_LOG_LENGTH = 50


@dataclass
class SweepReport:
    """What a run of :func:`run_sweep` did.

    Attributes
    ----------
    catalog : str
        The catalog's URL or path.
    n_cases : int
        Cases of the sweep.
    n_batches : int
        Batches of the sweep.
    batches_run : int
        Batches this run had to run (not committed before it).
    n_ok, n_failed : int
        Cases of this run that succeeded and that failed (recorded with ``status = 'failed'``).
    seconds : float
        Wall time of the batches, s.
    failures : list of tuple
        ``(case_id, error message)`` of failed cases, at most :data:`MAX_REPORTED_FAILURES`.
    batch_errors : list of tuple
        ``(batch, message)`` of batches that raised, or whose commit marker disappeared.
    notes : list of str
        Remarks (e.g. cases over the config's ``max_wear_severity``).
    """

    catalog: str
    n_cases: int
    n_batches: int
    batches_run: int
    n_ok: int = 0
    n_failed: int = 0
    seconds: float = 0.0
    failures: list = field(default_factory=list)
    batch_errors: list = field(default_factory=list)
    notes: list = field(default_factory=list)

    @property
    def cases_per_s(self) -> float:
        """Throughput of this run, cases/s (NaN if no time elapsed)."""
        return (self.n_ok + self.n_failed) / self.seconds if self.seconds > 0 else float("nan")


def config_hash(config) -> str:
    """A short, stable hash of a transmission configuration (a catalog records it).

    Parameters
    ----------
    config : TransmissionConfig
        The configuration.

    Returns
    -------
    str
        The first 16 hex digits of the sha256 of its JSON dump.
    """
    return hashlib.sha256(config.model_dump_json().encode()).hexdigest()[:16]


def _resolve_model_path(spec: SweepSpec, spec_path: str | Path | None) -> str:
    """A spec's model is a built-in name or a path relative to the spec file."""
    from ..config.loader import builtin_names

    if spec.model in builtin_names() or spec_path is None:
        return spec.model
    candidate = Path(spec_path).parent / spec.model
    return str(candidate) if candidate.exists() else spec.model


def _preflight(config, table: CaseTable, spec: SweepSpec) -> tuple[tuple[str, ...], int, int]:
    """Resolve channels and line count, and fail early (before touching a catalog) on what would
    fail every case: an unknown channel, fs too low, a planet count that does not fit. Returns the
    channels, the number of excitation lines, and how many cases exceed the wear limit (those fail
    individually and are recorded as failed). The tachometers are probed too (an unknown shaft, or
    more pulses than fs resolves at the highest speed, would fail every case)."""
    channels, n_lines = None, 0
    limit = min((f.max_wear_severity for f in config.forcing), default=np.inf)
    # the sets the design can give: a random design's choices at both ends of their ranges
    fault_sets = {text: canonical_faults(parse_faults(text)) for text in fault_checks(spec.design)}
    speeds = table.points.values("input_speed_rpm")
    for planets in table.points.values("n_planets"):
        model = build_model(config, n_planets=int(planets) if config.planetary else None)
        sim = Simulator(model, spec.signal.channels)
        channels = tuple(c.name for c in sim.channels)
        for speed in (speeds[0], speeds[-1]):
            probe = Case(input_speed_rpm=float(speed), n_planets=int(planets), signal=spec.signal)
            # the lines without their responses (one eigendecomposition each: the workers' job)
            orders = np.concatenate([e.input_orders for e in sim.excitations(probe)])
            w = 2 * np.pi * float(speed) / 60.0
            if not (orders * w < np.pi * spec.signal.fs_hz).any():
                f_low = orders.min() * w / (2 * np.pi)
                raise InputError(
                    "signal.fs_hz",
                    f"too low for any excitation line (lowest {f_low:.1f} Hz needs fs > "
                    f"{2 * f_low:.1f})",
                    spec.signal.fs_hz,
                )
            n_lines = max(n_lines, orders.size)
            sim.tachometers(probe)  # constant speed: the profile's own limits fail per case
        for text, faults in fault_sets.items():  # what the model cannot carry (a tooth it lacks)
            try:
                sim.check_faults(faults)
            except InputError as err:
                raise InputError(f"spec.faults: {text}: {err.field}", err.message,
                                 err.value) from None
    n_over = table.points.count_above("wear_severity", limit) * table.replicates
    return channels, n_lines, n_over


def sweep_plan(spec: SweepSpec, config, url: str, channels: tuple[str, ...], n_cases: int,
               batch_size: int, n_lines: int) -> SweepPlan:
    """The :class:`SweepPlan` every task of a sweep gets.

    Parameters
    ----------
    spec : SweepSpec
        The sweep's spec.
    config : TransmissionConfig
        Its transmission configuration.
    url : str
        The catalog's absolute path or fsspec URL, as the workers see it.
    channels : tuple of str
        The recorded channels (from the pre-flight).
    n_cases : int
        Cases of the sweep.
    batch_size : int
        Cases per batch.
    n_lines : int
        Excitation lines of a reference signature (from the pre-flight).

    Returns
    -------
    SweepPlan
        The plan.
    """
    return SweepPlan(
        url,
        config.model_dump_json(),
        spec.signal.model_dump(mode="json"),
        channels,
        n_cases,
        batch_size,
        n_lines,
        len(config.forcing[0].normal_a) if config.forcing else 5,
        profile=spec.profile.model_dump(mode="json"),
        seed=spec.seed,
    )


def _conditions(table: CaseTable, start: int, stop: int) -> pd.DataFrame:
    """Conditions ``start:stop`` of the conditions table (in the order of their first case)."""
    stop = min(stop, len(table.condition_rows))
    cond = table.frame(table.condition_rows[start:stop], cases=False)[
        ["condition_id", *CONDITION_COLUMNS]]
    cond = cond.reset_index(drop=True)
    cond.insert(1, "index", np.arange(start, stop, dtype=np.int64))
    return cond


def _labelled(table: CaseTable, config, rows, models: dict) -> pd.DataFrame:
    """Rows ``rows`` of the case table with their labels (the columns a worker takes)."""
    cases = table.frame(rows)
    return pd.concat([cases, case_labels(config, cases, models)], axis=1)


def case_labels(config, cases: pd.DataFrame, models: dict | None = None) -> pd.DataFrame:
    """The label columns (:data:`~cbmsynth.catalog.labels.LABEL_COLUMNS`) of every case of a case
    table, computed once by the client: they are coordinates of signals.zarr and columns of every
    fragment. A local fault's physical size and normalised severity are the model's (one model per
    planet count); a fault set the model cannot carry (its case fails) gets no severity (NaN).

    Parameters
    ----------
    config : TransmissionConfig
        The sweep's transmission configuration.
    cases : pandas.DataFrame
        Rows of the case table (``wear_severity``, ``n_planets`` and, optionally, ``faults``).
    models : dict, optional
        A cache of the models built, by planet count (kept by a caller that labels many slices).

    Returns
    -------
    pandas.DataFrame
        The label columns, indexed like ``cases``.
    """
    models = {} if models is None else models
    per_text: dict[tuple[str, int], tuple] = {}
    faults = []
    texts = cases["faults"] if "faults" in cases else pd.Series(NO_FAULT, index=cases.index)
    for text, planets in zip(texts, cases["n_planets"], strict=True):
        key = (text, int(planets))
        if key not in per_text:
            if text == NO_FAULT:
                per_text[key] = ()
            else:
                parsed = parse_faults(text)
                if key[1] not in models:
                    models[key[1]] = build_model(
                        config, n_planets=key[1] if config.planetary else None
                    )
                try:
                    per_text[key] = fault_labels(models[key[1]], parsed)
                except CbmsynthError:
                    per_text[key] = tuple(
                        (f.type, f.component, f.tooth, f.size, SIZE_UNITS[f.type], np.nan)
                        for f in parsed
                    )
        faults.append(per_text[key])
    out = labels(cases["wear_severity"].to_numpy(float), faults)
    return pd.DataFrame({k: out[k] for k in LABEL_COLUMNS}, index=cases.index)


def _manifest(spec, config, plan, cases, status) -> dict:
    return {
        "format_version": FORMAT_VERSION,
        "cbmsynth_version": __version__,
        "name": spec.name,
        "config_name": config.name,
        "config_hash": config_hash(config),
        "spec_hash": spec_hash(spec),
        "spec": spec.model_dump(mode="json"),
        "n_cases": int(len(cases)),
        "batch_size": plan.batch_size,
        "n_batches": -(-len(cases) // plan.batch_size),
        "channels": list(plan.channels),
        "tachometers": [t.name for t in spec.signal.tachometers],
        "fs_hz": spec.signal.fs_hz,
        "n_samples": spec.signal.n_samples,
        "n_lines": plan.n_lines,
        "severity_classes": severity_manifest(),
        "label_encodings": label_encodings(),
        "status": status,
    }


def _channel_coords(config, plan, n_planets: int) -> dict:
    """Each channel's kind, location (node or casing point), global position and axis (on the
    model of the first case's planet count)."""
    planets = int(n_planets) if config.planetary else None
    channels = select_channels(build_model(config, n_planets=planets), list(plan.channels))
    out = {
        "channel_kind": (np.asarray([c.kind for c in channels], dtype=str), "channel"),
        "channel_location": (np.asarray([c.node for c in channels], dtype=str), "channel"),
        "channel_direction": (np.asarray([c.direction for c in channels], dtype=str), "channel"),
    }
    for i, x in enumerate("xyz"):
        out[f"channel_{x}_m"] = (np.asarray([c.position[i] for c in channels], float), "channel")
    for i, x in enumerate("xyz"):
        out[f"channel_axis_{x}"] = (np.asarray([c.axis[i] for c in channels], float), "channel")
    return out


#: the bytes-to-bytes codecs of every array: the compressor, then a crc32c checksum that any Zarr v3
#: reader checks on decode (a flipped byte fails the read instead of returning wrong values)
_COORD_CODECS = (ZstdCodec(level=3), Crc32cCodec())
#: units of the coordinate arrays that have them (CF / UDUNITS-2 strings)
_COORD_UNITS = {
    "time": "s", "tacho_angle_deg": "degree", "channel_x_m": "m", "channel_y_m": "m",
    "channel_z_m": "m", "channel_axis_x": "1", "channel_axis_y": "1", "channel_axis_z": "1",
    "input_speed_rpm": "min-1", "input_torque_nm": "N m", "speed_fluctuation_pct": "percent",
    "torque_fluctuation_pct": "percent", "wear_severity": "1", "severity": "1",
}


def _coord_values(values) -> np.ndarray:
    values = np.asarray(values)
    return values.astype(str) if values.dtype.kind in "OU" else values


def _coord_array(group: zarr.Group, name: str, values: np.ndarray, n: int, dim: str,
                 chunk: int | None = None) -> zarr.Array:
    """A one-dimensional coordinate array of ``n`` values like ``values`` (strings as
    variable-length UTF-8), with its units where it has one; zarr's own chunks unless
    ``chunk``."""
    attrs = {"units": _COORD_UNITS[name]} if name in _COORD_UNITS else {}
    dtype = str if values.dtype.kind == "U" else values.dtype  # variable-length UTF-8
    return group.create_array(
        name, shape=(n,), dtype=dtype, dimension_names=(dim,), attributes=attrs,
        compressors=_COORD_CODECS, **({"chunks": (min(n, chunk),)} if chunk else {}),
    )


def _write_coords(group: zarr.Group, coords: dict) -> None:
    """One-dimensional coordinate arrays ``name -> (values, dimension)``."""
    for name, (values, dim) in coords.items():
        values = _coord_values(values)
        array = _coord_array(group, name, values, len(values), dim)
        if values.size:
            array[:] = values


def _write_coord_chunks(group: zarr.Group, dim: str, n: int, chunks) -> None:
    """Coordinate arrays of ``n`` values along ``dim``, in chunks of :data:`COORD_CHUNK`, from
    ``chunks``: ``(start, {name: values})`` for consecutive chunks, each written as it comes."""
    arrays = {}
    for start, coords in chunks:
        for name, values in coords.items():
            values = _coord_values(values)
            if name not in arrays:
                arrays[name] = _coord_array(group, name, values, n, dim, COORD_CHUNK)
            arrays[name][start:start + len(values)] = values


def _consolidate(store: CatalogStore, name: str) -> None:
    """Consolidated metadata (one read opens the group; xarray warns without it). zarr-python
    warns that the Zarr v3 spec does not define it yet: it does not need to be said on every
    sweep."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Consolidated metadata", category=UserWarning)
        zarr.consolidate_metadata(store.zarr_store(name))


def _initialise(store: CatalogStore, spec, config, plan, table: CaseTable, manifest,
                labelled) -> None:
    """Create the catalog's arrays, coordinates, conditions table and dataset card (everything
    but the batches: those the workers write). ``labelled(rows)`` gives rows of the table with
    their labels; the case and condition coordinates are written a chunk at a time."""
    n_t = spec.signal.n_samples
    n_cases, n_conditions = len(table), len(table.condition_rows)
    signals = zarr.open_group(store.zarr_store(SIGNALS_GROUP), mode="w",
                              attributes=global_attributes(manifest, "signals"))
    signals.create_array(
        "acceleration",
        # noise-dominated float32: byte shuffle + lz4 stores 25 % smaller than zstd and writes
        # twice as fast (measured on 16 x 3 x 25600 chunks: 10.5 vs 19 ms, ratio 0.76 vs 0.90)
        compressors=[BloscCodec(cname="lz4", clevel=5, shuffle="shuffle"), Crc32cCodec()],
        shape=(n_cases, len(plan.channels), n_t),
        chunks=(plan.batch_size, len(plan.channels), n_t),
        dtype="float32",
        fill_value=np.nan,
        dimension_names=("case", "channel", "time"),
        attributes={
            "units": CF_UNITS[spec.signal.units],
            "long_name": "acceleration",
            "fs_hz": spec.signal.fs_hz,
            # the non-index coordinates, CF-style: xr.open_zarr makes them coordinates
            "coordinates": " ".join((*CHANNEL_COORDS, *CASE_COORDS)),
        },
    )
    tachs = spec.signal.tachometers
    signals.create_array(
        "tachometer",
        # pulse trains: 0 V and level_v but for the few samples of each linear edge, so the bytes
        # are the edge values; plain zstd stores them at ~2.4 KB per case-second at 25.6 kHz
        # (ratio 0.024), smaller and faster than blosc (measured on 16 x 1 x 25600 chunks: zstd-3
        # 2.4 KB/case, 2.7 ms; blosc-zstd-shuffle 2.7 KB, 14 ms; blosc-lz4-shuffle 4.7 KB)
        compressors=[ZstdCodec(level=3), Crc32cCodec()],
        shape=(n_cases, len(tachs), n_t),
        chunks=(plan.batch_size, max(len(tachs), 1), n_t),
        dtype="float32",
        fill_value=np.nan,
        dimension_names=("case", "tacho", "time"),
        attributes={
            "units": "V",
            "long_name": "tachometer pulse train",
            "fs_hz": spec.signal.fs_hz,
            "coordinates": " ".join(("tacho_shaft", "pulses_per_rev", "tacho_angle_deg",
                                     *CASE_COORDS)),
        },
    )
    # coordinates, written once here (workers write only their acceleration and tachometer chunks)
    coords = {
        "channel": (plan.channels, "channel"),
        "time": (np.arange(n_t) / spec.signal.fs_hz, "time"),
        "tacho": ([t.name for t in tachs], "tacho"),
        "tacho_shaft": ([t.shaft for t in tachs], "tacho"),
        "pulses_per_rev": (np.asarray([t.pulses_per_rev for t in tachs], np.int64), "tacho"),
        "tacho_angle_deg": (np.asarray([t.angle_deg for t in tachs], np.float64), "tacho"),
    }
    coords.update(_channel_coords(config, plan, table.frame([0])["n_planets"].iloc[0]))
    _write_coords(signals, coords)

    def case_chunks():
        for start in range(0, n_cases, COORD_CHUNK):
            cases = labelled(np.arange(start, min(start + COORD_CHUNK, n_cases)))
            yield start, {"case": cases["case_id"], **{name: cases[name] for name in CASE_COORDS}}

    _write_coord_chunks(signals, "case", n_cases, case_chunks())
    _consolidate(store, SIGNALS_GROUP)

    group = zarr.open_group(store.zarr_store(REFERENCES_GROUP), mode="w",
                            attributes=global_attributes(manifest, "references"))
    shape = (n_conditions, len(plan.channels), plan.n_lines)
    coordinates = " ".join(CONDITION_COORDS)
    for name, units, long_name in (
        ("line_amplitude", "m s-2", "amplitude of the noise-free healthy line"),
        ("line_phase", "rad", "phase of the noise-free healthy line"),
    ):
        group.create_array(
            name,
            shape=shape,
            chunks=(REFERENCE_CHUNK, len(plan.channels), plan.n_lines),
            dtype="float64",
            fill_value=np.nan,
            dimension_names=("condition", "channel", "line"),
            attributes={"units": units, "long_name": long_name, "coordinates": coordinates},
            compressors=_COORD_CODECS,
        )
    group.create_array(
        "line_frequency_hz",
        shape=shape[::2],
        chunks=(REFERENCE_CHUNK, plan.n_lines),
        dtype="float64",
        fill_value=np.nan,
        dimension_names=("condition", "line"),
        attributes={"units": "Hz", "long_name": "line frequency", "coordinates": coordinates},
        compressors=_COORD_CODECS,
    )
    _write_coords(group, {
        "channel": (plan.channels, "channel"),
        "line": (np.arange(plan.n_lines, dtype=np.int64), "line"),
    })
    sink, writer = io.BytesIO(), None

    def condition_chunks():  # each chunk of the conditions table: a row group, then coordinates
        nonlocal writer
        for start in range(0, n_conditions, COORD_CHUNK):
            conditions = _conditions(table, start, start + COORD_CHUNK)
            rows = pa.Table.from_pandas(conditions, preserve_index=False)
            if writer is None:
                writer = pq.ParquetWriter(sink, rows.schema, write_page_checksum=True)
            writer.write_table(rows)
            yield start, {"condition": conditions["condition_id"],
                          **{name: conditions[name] for name in CONDITION_COORDS}}

    _write_coord_chunks(group, "condition", n_conditions, condition_chunks())
    writer.close()
    _consolidate(store, REFERENCES_GROUP)
    store.write_bytes_atomic(CONDITIONS, sink.getvalue())
    store.write_bytes_atomic(CARD, dataset_card(manifest).encode())


#: the manifest keys that say which sweep a catalog holds
_IDENTITY = ("format_version", "spec_hash", "config_hash", "batch_size")


def _ours_by_markers(store: CatalogStore, case_ids, batch_size: int) -> bool:
    """Whether the catalog's batches are this sweep's: at least one commit marker, and every one
    lists exactly the case ids (which hash every parameter, the config and the format version) of
    its batch, ``case_ids(start, stop)``."""
    markers = [n for n in store.list(COMMITS_DIR) if MARKER_RE.match(n)]
    if not markers:
        return False
    for name in markers:
        try:
            marker = store.read_json(f"{COMMITS_DIR}/{name}")
            b = int(marker["batch"])
            if list(marker["case_ids"]) != case_ids(b * batch_size, (b + 1) * batch_size):
                return False
        except (ValueError, UnicodeDecodeError, KeyError, TypeError):
            return False
    return True


def _check_existing(store: CatalogStore, manifest: dict, overwrite: bool,
                    case_ids=None) -> bool:
    """True to resume an existing catalog of the same sweep; False to create (or re-create) it.
    Refuses a folder that is not a cbmsynth catalog, even with ``overwrite`` (it is never
    deleted), and a catalog of a different sweep unless ``overwrite``. A manifest that cannot be
    read is regenerated (it derives from the spec and the config, which this sweep has) when the
    catalog's commit markers prove the batches are this sweep's (``case_ids(start, stop)``: the
    ids of the sweep's rows ``start:stop``)."""
    foreign = store.foreign_entries()
    if foreign:
        raise InputError(
            "catalog",
            f"exists and is not a cbmsynth catalog (it holds {foreign[0]!r}, which no sweep "
            "writes); cbmsynth never deletes it: choose another --catalog",
            store.url,
        )
    if not store.exists(MANIFEST):
        ours = [n for n in store.list("") if n not in (LOCK, TAKEOVER) and not is_leftover(n)]
        if ours and not overwrite:
            # catalog entries without a manifest: a creation interrupted before this cbmsynth
            # wrote the manifest first (older versions wrote it last)
            raise InputError(
                "catalog",
                f"holds catalog files ({', '.join(ours)}) but no {MANIFEST}: an interrupted "
                "creation; use --overwrite to replace it",
                store.url,
            )
        return False
    if overwrite:
        return False
    try:
        old = store.read_json(MANIFEST)
        problem = None if isinstance(old, dict) else "is not a JSON object"
        missing = [] if problem else [k for k in _IDENTITY if k not in old]
        if missing:
            problem = f"lacks {', '.join(missing)}"
    except (ValueError, UnicodeDecodeError) as err:
        problem = f"is not valid JSON ({err})"
    if problem is not None:
        if case_ids is not None and _ours_by_markers(store, case_ids, manifest["batch_size"]):
            store.write_json(MANIFEST, manifest)  # regenerated: the resume completes the rest
            return True
        raise InputError(
            "catalog",
            f"{MANIFEST} {problem}, and no commit marker shows the batches are this sweep's; "
            "use --overwrite to regenerate the catalog",
            store.url,
        )
    problem = format_version_problem(old.get("format_version"))
    if problem:
        raise InputError("catalog", problem, store.url)
    for key in ("spec_hash", "config_hash", "batch_size"):
        if old.get(key) != manifest[key]:
            raise InputError(
                "catalog",
                f"holds a different sweep ({key} differs); use "
                "--overwrite to replace it or choose another --catalog",
                store.url,
            )
    # a creation interrupted after the manifest (status 'creating') is completed from scratch:
    # it holds no batch yet
    return old.get("status") != CREATING


def _clear(store: CatalogStore) -> None:
    """Remove a catalog's contents (for a new or overwritten catalog), keeping the manifest (the
    new one, status 'creating', written first: a kill in here leaves a catalog the rerun
    recognises) and the lock."""
    for name in store.list(""):
        if name not in (MANIFEST, LOCK, TAKEOVER):
            store.remove(name)


def _remove_leftovers(store: CatalogStore) -> list[str]:
    """Remove the temporary files of interrupted writes (zarr's ``*.partial`` chunks, ``*.tmp``
    fragments, markers and manifests) before a resume: the batches they belong to are not
    committed and are rewritten, so the resumed catalog is byte-identical to an uninterrupted
    one. Only under the lock (no other writer)."""
    removed = store.leftovers()
    for rel in removed:
        store.remove(rel)
    return removed


def _committed(store: CatalogStore) -> set[int]:
    """The batches with a commit marker."""
    return {int(m.group(1)) for m in map(MARKER_RE.match, store.list(COMMITS_DIR)) if m}


def _reference_owners(first: np.ndarray, batch_size: int) -> dict[int, list[int]]:
    """Which batch writes which chunks of references.zarr: ``{batch: [chunk, ...]}``, given each
    condition's first row ``first`` (whose healthy twin gives its reference), in condition order.
    Conditions are indexed in the order of their first case, so chunk ``j`` (conditions
    ``j * REFERENCE_CHUNK`` onwards) goes to the batch of its first condition's first case, which
    writes the chunk whole: no two tasks write one chunk."""
    owners: dict[int, list[int]] = {}
    for j, lo in enumerate(range(0, len(first), REFERENCE_CHUNK)):
        owners.setdefault(int(first[lo]) // batch_size, []).append(j)
    return owners


def _check_batch_memory(plan: SweepPlan, spec: SweepSpec) -> None:
    """Refuse a batch whose records alone exceed :data:`MAX_BATCH_BYTES` (a worker holds them all
    at once, with a few times as much in temporaries per case), naming the batch size that fits."""
    rows = len(plan.channels) + len(spec.signal.tachometers)
    per_case = rows * spec.signal.n_samples * 4  # float32
    if plan.batch_size * per_case > MAX_BATCH_BYTES:
        fits = MAX_BATCH_BYTES // per_case
        advice = (f"use --batch-size {fits} or fewer" if fits >= 1 else
                  "shorten signal.duration_s or lower signal.fs_hz: one case alone is too large")
        raise InputError(
            "batch_size",
            f"a batch of {plan.batch_size} cases of {rows} channels x {spec.signal.n_samples} "
            f"samples holds {plan.batch_size * per_case / 2**20:.0f} MiB of records, more than "
            f"the {MAX_BATCH_BYTES / 2**20:.0f} MiB a worker may hold at once; {advice}",
            plan.batch_size,
        )


def _disk_full(err: BaseException) -> bool:
    """A write failed for want of space (or quota): no later batch can succeed either."""
    return isinstance(err, OSError) and err.errno in (errno.ENOSPC, errno.EDQUOT)


def _client(workers: int | None, scheduler: str | None):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        if scheduler.startswith(("tcp://", "tls://", "ws://", "wss://", "inproc://")):
            return Client(scheduler), None
        if not Path(scheduler).exists():
            raise InputError(
                "scheduler", "is neither a tcp:// address nor a scheduler file", scheduler
            )
        return Client(scheduler_file=scheduler), None
    import os

    n = workers or max(1, os.cpu_count() or 1)
    # Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536; the workers undo what it
    # costs them themselves (numerics.keep_large_arrays_on_the_heap), on this cluster or any other
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        # a free port on this host only: a fixed one (Dask's 8787) is taken by any other
        # cluster or sweep running, and Dask then warns on every sweep; the link is printed
        dashboard_address="127.0.0.1:0",
        silence_logs=40,
    )
    return Client(cluster), cluster


def dashboard_line(link: str) -> str:
    """The one line that points at the local cluster's dashboard (Dask serves a page asking for
    bokeh in its place when bokeh is not installed: say so rather than link to a blank dashboard).

    Parameters
    ----------
    link : str
        The dashboard's URL (``client.dashboard_link``).

    Returns
    -------
    str
        ``"dask dashboard: <link>"``, with a hint to install bokeh if it is missing.
    """
    if importlib.util.find_spec("bokeh") is None:
        return f"dask dashboard: {link} (needs bokeh: pip install bokeh)"
    return f"dask dashboard: {link}"


class Progress:
    """Progress on stderr: cases done, cases/s and ETA; a redrawn bar on a terminal, a plain line
    at every tenth of the work otherwise (logs, CI).

    Parameters
    ----------
    total : int
        Cases to do.
    enabled : bool
        False (or ``total`` 0): print nothing.

    Attributes
    ----------
    total, done : int
        Cases to do and done so far.
    enabled : bool
        Whether anything is printed.
    tty : bool
        Whether stderr is a terminal (a redrawn bar) or not (plain lines).
    """

    def __init__(self, total: int, enabled: bool = True):
        self.total, self.done, self.enabled = total, 0, enabled and total > 0
        self.t0 = time.perf_counter()
        self.tty = sys.stderr.isatty()
        self._next_line = 0.1

    def update(self, n: int) -> None:
        """Count ``n`` more cases done and redraw (or print a line at the next tenth).

        Parameters
        ----------
        n : int
            Cases just finished.
        """
        self.done += n
        if not self.enabled:
            return
        dt = time.perf_counter() - self.t0
        rate = self.done / dt if dt > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        text = f"{self.done}/{self.total} cases  {rate:6.1f} cases/s  ETA {eta:5.0f} s"
        if self.tty:
            filled = int(30 * self.done / self.total)
            sys.stderr.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {text} ")
        elif self.done / self.total >= self._next_line - 1e-12:
            sys.stderr.write(f"{100 * self.done / self.total:3.0f}%  {text}\n")
            self._next_line = np.floor(10 * self.done / self.total + 1) / 10
        sys.stderr.flush()

    def close(self) -> None:
        """End the bar's line on a terminal."""
        if self.enabled and self.tty:
            sys.stderr.write("\n")


def load_sweep(spec: SweepSpec | str | Path) -> tuple[SweepSpec, TransmissionConfig]:
    """A sweep's spec and transmission config, from a spec, a built-in sweep name or a spec file
    (whose ``model`` may be a path relative to the file).

    Parameters
    ----------
    spec : SweepSpec, str or path-like
        A spec, a built-in sweep name (``"default"``) or a TOML spec file.

    Returns
    -------
    spec : SweepSpec
        The validated spec.
    config : TransmissionConfig
        Its transmission configuration (built-in name or file).

    Raises
    ------
    InputError
        An unknown sweep name or missing file, an invalid spec or configuration.
    """
    spec_path = spec_file(spec) if isinstance(spec, str | Path) else None
    spec = load_spec(spec_path) if spec_path is not None else spec
    return spec, load_config(_resolve_model_path(spec, spec_path))


def describe_sweep(
    spec: SweepSpec | str | Path, catalog: str | None = None, batch_size: int = DEFAULT_BATCH_SIZE
) -> str:
    """One line on what :func:`run_sweep` would do, with the spec and its config loaded and
    checked but no catalog touched and no cluster started (``cbmsynth sweep --dry-run``). It
    names the spec file read: a built-in name's is the installed package's.

    Parameters
    ----------
    spec : SweepSpec, str or path-like
        A spec, a built-in sweep name or a TOML spec file.
    catalog : str, optional
        The catalog it would write (default ``catalog/<spec name>``).
    batch_size : int
        Cases per batch.

    Returns
    -------
    str
        ``"sweep '<name>' (<file>): <n> cases in <m> batches of <b>, config '<c>', into <url>"``.

    Raises
    ------
    InputError
        As :func:`load_sweep`.
    """
    source = f" ({spec_file(spec)})" if isinstance(spec, str | Path) else ""
    spec, config = load_sweep(spec)
    url = catalog or str(Path("catalog") / spec.name)
    n_batches = -(-spec.n_cases // batch_size)
    return (
        f"sweep {spec.name!r}{source}: {spec.n_cases} cases in {n_batches} batches of "
        f"{batch_size}, config {config.name!r}, into {url}"
    )


def run_sweep(
    spec: SweepSpec | str | Path,
    catalog: str | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    overwrite: bool = False,
    batch_size: int = DEFAULT_BATCH_SIZE,
    progress: bool = True,
    max_in_flight: int | None = None,
) -> SweepReport:
    """Run (or resume) a sweep into a catalog; the Python twin of ``cbmsynth sweep``. ``spec`` is
    a :class:`SweepSpec`, a built-in sweep name (``"default"``) or a TOML file.

    A catalog that holds the same sweep is resumed (only its uncommitted batches run); failed
    cases are recorded in the catalog, not raised.

    Parameters
    ----------
    spec : SweepSpec, str or path-like
        The sweep.
    catalog : str, optional
        The catalog's folder or fsspec URL (default ``catalog/<spec name>``).
    workers : int, optional
        Workers of the local Dask cluster (default one per core).
    scheduler : str, optional
        A running Dask scheduler instead: a ``tcp://`` (``tls://``, ``ws://``, ...) address or a
        scheduler file.
    overwrite : bool
        Replace a catalog that holds another sweep (or an unreadable manifest).
    batch_size : int
        Cases per batch (one chunk of ``signals.zarr`` and one Parquet fragment each).
    progress : bool
        Show progress (and the dashboard link) on stderr.
    max_in_flight : int, optional
        Batches submitted at a time (default twice the number of workers).

    Returns
    -------
    SweepReport
        Counts, failures, batch errors and wall time of this run.

    Raises
    ------
    InputError
        An invalid spec or configuration; what would fail every case (an unknown channel,
        ``fs_hz`` too low, a fault set the model cannot carry); a batch too large for memory; a
        catalog path that is a file, a foreign folder, or a catalog of another sweep (without
        ``overwrite``); another sweep holding the catalog's lock; a bad ``scheduler``; the disk
        filling up (the sweep stops and can be resumed).
    """
    spec, config = load_sweep(spec)
    batch_size = check("batch_size", batch_size, Count)
    # the cases, a slice at a time: nothing here grows with the sweep but its conditions
    table = CaseTable(spec, config_hash(config), FORMAT_VERSION)
    models: dict[int, object] = {}  # the labels' models, by planet count

    def labelled(rows) -> pd.DataFrame:
        # the labels: coordinates of signals.zarr and, passed through, columns of the fragments
        with single_threaded():
            return _labelled(table, config, rows, models)

    with single_threaded():  # small dense eigenproblems: BLAS threads only contend
        channels, n_lines, n_over_limit = _preflight(config, table, spec)
    url = catalog or str(Path("catalog") / spec.name)
    store = CatalogStore(url)
    if is_local(url) and Path(store.root).exists() and not Path(store.root).is_dir():
        raise InputError("catalog", "is a file, not a folder", url)
    plan = sweep_plan(spec, config, url if not is_local(url) else store.root, channels,
                      len(table), batch_size, n_lines)
    _check_batch_memory(plan, spec)
    manifest = _manifest(spec, config, plan, table, "running")
    lock = CatalogLock(store)
    lock.acquire()
    beating = lock.beating()  # a task longer than the lock's staleness keeps it
    beating.__enter__()
    try:
        resume = _check_existing(store, manifest, overwrite, table.case_ids)
        if resume:
            _remove_leftovers(store)
        else:
            # manifest first: whatever a kill leaves from here on is recognisably this sweep's
            store.write_json(MANIFEST, {**manifest, "status": CREATING})
            _clear(store)
            _initialise(store, spec, config, plan, table, manifest, labelled)
            store.write_json(MANIFEST, manifest)

        n_batches = manifest["n_batches"]
        committed = _committed(store)
        written: set[int] = set()  # batches this run committed
        pending = [b for b in range(n_batches) if b not in committed]
        first = table.condition_rows
        owner = _reference_owners(first, batch_size)

        report = SweepReport(url, len(table), n_batches, len(pending))
        disk_full = None  # (batch, OSError) of the first batch that found the disk full
        bar = Progress(sum(plan.bounds(b)[1] - plan.bounds(b)[0] for b in pending), progress)
        t0 = time.perf_counter()
        if pending:
            # Dask keeps its last messages per connection and stimuli per worker for debugging
            # (1,000 of each by default), and each holds a whole task (the plan and a batch's
            # rows, ~30 KB): the client and every worker grew by ~50 MB over the first
            # thousands of batches; workers take the client's config when they start (imported
            # first: distributed's defaults load on import)
            from dask.distributed import as_completed

            with dask.config.set({"distributed.admin.low-level-log-length": DASK_LOG_LENGTH}):
                client, cluster = _client(workers, scheduler)
                if cluster is not None and progress:
                    sys.stderr.write(dashboard_line(client.dashboard_link) + "\n")
                try:
                    limit = max_in_flight or 2 * max(1, len(client.scheduler_info()["workers"]))
                    queue = collections.deque(pending)
                    futures = as_completed()
                    batch_of = {}
                    in_flight = {}

                    def submit(b):
                        start, stop = plan.bounds(b)
                        # a task that dies with its worker is rerun elsewhere by the scheduler; one that
                        # raises (an I/O error) is retried once, then reported
                        f = client.submit(
                            run_batch,
                            plan,
                            b,
                            labelled(np.arange(start, stop)).to_dict("records"),  # rows per task
                            {j: labelled(first[j * REFERENCE_CHUNK:(j + 1) * REFERENCE_CHUNK])
                             .to_dict("records") for j in owner.get(b, [])},
                            key=f"batch-{b}-{plan.url}",
                            pure=False,
                            retries=1,
                        )
                        batch_of[f.key] = b
                        in_flight[f.key] = f
                        futures.add(f)

                    for _ in range(min(limit, len(queue))):
                        submit(queue.popleft())
                    for future in futures:
                        b = batch_of.pop(future.key)
                        in_flight.pop(future.key, None)
                        try:
                            result = future.result()
                        except Exception as err:  # noqa: BLE001 - reported per batch, the sweep goes on
                            if _disk_full(err):
                                # every later batch would fail the same way: stop at the first one
                                disk_full = (b, err)
                                queue.clear()
                                client.cancel(list(in_flight.values()))
                                break
                            report.batch_errors.append((b, f"{err.__class__.__name__}: {err}"))
                            start, stop = plan.bounds(b)
                            bar.update(stop - start)
                        else:
                            written.add(b)
                            report.n_ok += result["n_ok"]
                            report.n_failed += result["n_failed"]
                            room = MAX_REPORTED_FAILURES - len(report.failures)
                            report.failures += result["failures"][: max(room, 0)]
                            bar.update(result["n_ok"] + result["n_failed"])
                        future.release()
                        lock.heartbeat()
                        if queue:
                            submit(queue.popleft())
                finally:
                    bar.close()
                    client.close()
                    if cluster is not None:
                        cluster.close()
        report.seconds = time.perf_counter() - t0
        # re-check the commits: a marker removed under the sweep (by another process, whatever
        # the lock) means that batch is not in the catalog, and the run must not report success
        now = _committed(store)
        for b in sorted((committed | written) - now):
            report.batch_errors.append(
                (b, "its commit marker was removed while the sweep ran; rerun to regenerate it")
            )
        all_done = len(now) == n_batches
        manifest["status"] = "complete" if all_done else "incomplete"
        try:
            store.write_json(MANIFEST, manifest)
        except OSError as err:
            if not (disk_full and _disk_full(err)):
                raise  # with the disk full the manifest keeps 'running': a rerun resumes all the same
    finally:
        beating.__exit__(None, None, None)
        lock.release()
    if disk_full:
        b, err = disk_full
        where = f" ({err.filename})" if getattr(err, "filename", None) else ""
        raise InputError(
            "catalog",
            f"the disk is full: batch {b} could not be written{where}, so the sweep stopped "
            f"with {len(now)} of {n_batches} batches committed; free space and rerun the same "
            "command to resume",
            url,
        )
    if n_over_limit:
        report.notes.append(
            f"{n_over_limit} cases exceed the config's max_wear_severity and were recorded as failed"
        )
    return report
