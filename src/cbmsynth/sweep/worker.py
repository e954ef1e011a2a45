"""What one Dask task does: simulate a batch of cases, compute their indicators, write their Zarr
region, Parquet fragment and reference signatures, and commit the batch with a marker written last.

Everything here is a pure function of the task's arguments (plan, batch index, rows), so a retried or
resumed task rewrites the same bytes to the same place.
"""

from __future__ import annotations

import hashlib
import io
import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from .. import __version__
from ..catalog.store import (
    REFERENCE_CHUNK,
    SIGNALS,
    TACHOMETER,
    CatalogStore,
    fragment_path,
    marker_path,
    reference_path,
)
from ..config.schema import TransmissionConfig
from ..errors import CbmsynthError
from ..indicators.indicator_set import (
    angle_indicators,
    angle_record,
    indicator_names,
    record_regime,
    revolution_grid,
)
from ..indicators.order_tracking import pulse_times
from ..model.build import build_model
from ..numerics import keep_large_arrays_on_the_heap, single_threaded
from ..signals.case import Case, SignalSettings
from ..signals.monitoring import (
    ENVELOPE_POINTS_PER_REV,
    baseline_fe2_reference,
    baseline_seed,
    gear_setup,
    gear_side_record,
    healthy_fe2_reference,
    steady_fe2_reference,
    twin_fe2_reference,
)
from ..signals.simulate import Simulator
from .spec import PROFILE_AXES, case_from_values

CASE_PARAMETERS = (
    "input_speed_rpm",
    "input_torque_nm",
    "n_planets",
    "wear_severity",
    *PROFILE_AXES,
)


@dataclass(frozen=True)
class SweepPlan:
    """Everything a task needs, small and picklable (no paths that only the client can see).

    Attributes
    ----------
    url : str
        The catalog's absolute path or fsspec URL.
    config_json : str
        The transmission configuration as JSON (``TransmissionConfig.model_dump_json``).
    signal : dict
        The spec's signal settings (``SignalSettings`` fields).
    channels : tuple of str
        The recorded accelerometer channels.
    n_cases : int
        Cases of the sweep.
    batch_size : int
        Cases per batch.
    n_lines : int
        Excitation lines of a reference signature (the width of references.zarr).
    n_harmonics : int
        FE2 bands (mesh harmonics) in the table, NaN where above Nyquist.
    profile : dict
        The spec's fixed operating profile (``ProfileSpec.model_dump``); the amplitudes are per row.
    seed : int
        The spec's master seed (the baseline records' seeds derive from it).
    """

    url: str
    config_json: str
    signal: dict
    channels: tuple[str, ...]
    n_cases: int
    batch_size: int
    n_lines: int
    n_harmonics: int = 5  #: FE2 bands (mesh harmonics) in the table, NaN where above Nyquist
    #: the spec's fixed operating profile (``ProfileSpec.model_dump``); the amplitudes are per row
    profile: dict = field(default_factory=dict)
    #: the spec's master seed (the baseline records' seeds derive from it)
    seed: int = 0

    @property
    def indicator_columns(self) -> list[str]:
        """``<indicator>__<channel>`` columns, the same in every fragment whatever its cases.

        Returns
        -------
        list of str
            One column per indicator and channel.
        """
        return [
            f"{name}__{ch}" for name in indicator_names(self.n_harmonics) for ch in self.channels
        ]

    def bounds(self, batch: int) -> tuple[int, int]:
        """The rows of a batch.

        Parameters
        ----------
        batch : int
            Batch number.

        Returns
        -------
        tuple of int
            ``(start, stop)``: the batch's rows are ``range(start, stop)`` of the case table.
        """
        start = batch * self.batch_size
        return start, min(start + self.batch_size, self.n_cases)


@lru_cache(maxsize=8)
def _simulator(config_json: str, n_planets: int, channels: tuple[str, ...]) -> Simulator:
    """One model build and damping factorisation per worker process and planet count."""
    config = TransmissionConfig.model_validate_json(config_json)
    model = build_model(config, n_planets=n_planets if config.planetary else None)
    return Simulator(model, channels)


def case_of(row: dict, signal: dict, profile: dict | None = None) -> Case:
    """The case of one row of the case table (equal to :func:`~cbmsynth.sweep.spec.case_from_row`
    of the same row and spec); ``profile`` is the spec's fixed ``[profile]`` as a dict. Invalid
    values (a speed profile that reaches 0 rpm) raise a one-line InputError naming the field.

    Parameters
    ----------
    row : dict
        One row of the case table.
    signal : dict
        The spec's signal settings (``SignalSettings`` fields).
    profile : dict, optional
        The spec's fixed ``[profile]``.

    Returns
    -------
    Case
        The case to simulate.

    Raises
    ------
    InputError
        An invalid value, naming its field.
    """
    return case_from_values(row, SignalSettings(**signal), profile or {})


def reference(sim: Simulator, case: Case):
    """The healthy, noise-free reference at the case's operating condition (its mean speed, constant):
    the lines' orders of the input shaft, frequencies (Hz) and complex amplitudes (n_lines, n_ch) in
    m/s^2 (the reference signature: the config's mesh loads, the spiral-bevel harmonics; the
    planetary lines are not in it).

    Parameters
    ----------
    sim : Simulator
        The simulator of the case's planet count.
    case : Case
        Any case of the condition (its wear and local faults are dropped: ``case.healthy()``).

    Returns
    -------
    orders : ndarray, shape (n_lines,)
        Line orders of the input shaft.
    freqs_hz : ndarray, shape (n_lines,)
        Line frequencies, Hz.
    lines : ndarray, shape (n_lines, n_ch)
        Complex line amplitudes, m/s^2.
    """
    healthy = case.healthy()
    basis, lines = sim.amplitudes(healthy)
    return basis.orders, basis.freqs_hz, lines


def simulate_rows(plan: SweepPlan, rows: list[dict]):
    """Signals (n, n_ch, n_t) float32, tachometer waves (n, n_tach, n_t) float32 V, indicator
    columns, per-row status and error, and the reference signatures of the rows' conditions (by
    condition_id). A failed row's signals and waves are NaN.

    Parameters
    ----------
    plan : SweepPlan
        The sweep's plan.
    rows : list of dict
        Rows of the case table.

    Returns
    -------
    data : ndarray, shape (n, n_ch, n_t)
        float32 accelerations, m/s^2.
    tacho : ndarray, shape (n, n_tach, n_t)
        float32 tachometer waves, V.
    columns : dict of str to ndarray
        Indicator columns, each shape (n,).
    status : ndarray of object, shape (n,)
        ``"ok"`` or ``"failed"``.
    error : ndarray of object, shape (n,)
        The failure's message (``""`` if ok).
    references : dict
        ``condition_id`` -> its reference signature (:func:`reference`).
    """
    keep_large_arrays_on_the_heap()  # this process is a worker: tune its allocator, once
    settings = SignalSettings(**plan.signal)
    n_t = settings.n_samples
    data = np.full((len(rows), len(plan.channels), n_t), np.nan, np.float32)
    tacho = np.full((len(rows), len(settings.tachometers), n_t), np.nan, np.float32)
    status = np.array(["ok"] * len(rows), dtype=object)
    error = np.array([""] * len(rows), dtype=object)
    columns: dict[str, np.ndarray] = {}
    references: dict[str, tuple] = {}
    fe2_refs: dict[tuple, object] = {}
    for i, row in enumerate(rows):
        try:
            case = case_of(row, plan.signal, plan.profile)
            sim = _simulator(plan.config_json, case.n_planets, plan.channels)
            data[i], _ = sim.accelerations(case)
            tacho[i], _edges = sim.tachometers(case)
            cid = row["condition_id"]
            fs = case.signal.fs_hz
            # order tracking from the recorded tachometer waveform, as a HUMS does (none: ideal
            # pulses at the nominal speed)
            tach = settings.tachometers[0] if settings.tachometers else None
            setup = gear_setup(sim.model, case.input_speed_rpm, fs, tachometer=tach)
            pulses = (
                pulse_times(tacho[i, 0].astype(float), fs, pulses_per_rev=tach.pulses_per_rev)
                if tach is not None
                else None
            )
            x = data[i].astype(float)
            y = angle_record(x, fs, setup, pulses)
            if cid not in references:
                references[cid] = reference(sim, case)
            times = None
            constant = case.profile.constant_speed and case.profile.constant_torque
            if constant and (case.unit is not None or sim.planetary):
                # the healthy twin, synthesised once per condition: a unit's, or any with the
                # planetary stage's thousands of carrier-order lines (where the closed forms are
                # the slower route)
                key = (cid, case.unit, *y.shape[-2:])
                if key not in fe2_refs:
                    fe2_refs[key] = twin_fe2_reference(sim, case, setup, pulses, *y.shape[-2:])
                fe2_ref = fe2_refs[key]
            elif constant:
                key = (cid, *y.shape[-2:])
                if key not in fe2_refs:
                    fe2_refs[key] = steady_fe2_reference(references[cid], case, setup,
                                                         *y.shape[-2:])
                fe2_ref = fe2_refs[key]
            else:  # its own healthy twin (the same speed history), from the lines' envelopes
                # one angle-to-time inversion for the twin's envelopes and the regime
                times = revolution_grid(x.shape[-1], fs, setup, pulses, y.shape[-2],
                                        ENVELOPE_POINTS_PER_REV)
                fe2_ref = healthy_fe2_reference(sim, case, setup, pulses, *y.shape[-2:], times)
            regime = record_regime(x.shape[-1], fs, setup, pulses, y.shape[-2], times,
                                   ENVELOPE_POINTS_PER_REV)
            # FE2 against a recorded healthy baseline of the same gearbox and condition (one
            # per condition and unit); the model's noise-free reference is the oracle column
            key = ("baseline", cid, row.get("unit_id", -1), *y.shape[-2:])
            if key not in fe2_refs:
                fe2_refs[key] = baseline_fe2_reference(
                    sim, case, setup, *y.shape[-2:],
                    baseline_seed(cid, int(row.get("unit_id", -1)), plan.seed))
            # the TSA synchronous with the gear's shaft (B): where a gear tooth fault shows
            values = angle_indicators(x, y, setup, fe2_refs[key], regime, oracle=fe2_ref,
                                      gear=gear_side_record(sim.model, case, x, tach, pulses))
            for name, v in values.items():
                for c, channel in enumerate(plan.channels):
                    key = f"{name}__{channel}"
                    if key not in columns:
                        columns[key] = np.full(len(rows), np.nan)
                    columns[key][i] = v[c]
        except (CbmsynthError, ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
            # a case that cannot be computed is recorded with its reason; the batch goes on
            status[i], error[i] = "failed", f"{err.__class__.__name__}: {err}"
            data[i] = np.nan
            tacho[i] = np.nan
    return data, tacho, columns, status, error, references


def _fragment(plan: SweepPlan, batch: int, rows: list[dict], columns, status, error) -> bytes:
    """The batch's Parquet fragment; the same schema in every batch (columns of failed cases and
    of harmonics above Nyquist are NaN). The rows carry the case table's parameters and labels
    (:func:`~cbmsynth.sweep.engine.case_labels`); every page carries its CRC."""
    start, _ = plan.bounds(batch)
    n = len(rows)
    data = {
        "case_id": pa.array([r["case_id"] for r in rows], pa.string()),
        "row": pa.array(np.arange(start, start + n, dtype=np.int64)),
    }
    for key in rows[0]:
        if key != "case_id":
            data[key] = pa.array([r[key] for r in rows])
    data["batch"] = pa.array(np.full(n, batch, dtype=np.int64))
    data["status"] = pa.array(status.astype(str).tolist(), pa.string())
    data["error"] = pa.array(error.astype(str).tolist(), pa.string())
    nan = np.full(n, np.nan)
    for key in plan.indicator_columns:
        data[key] = pa.array(columns.get(key, nan))
    sink = io.BytesIO()
    pq.write_table(pa.table(data), sink, compression="zstd", write_page_checksum=True)
    return sink.getvalue()


def _owned_references(plan: SweepPlan, owned: dict, computed: dict) -> dict:
    """The references of every condition of the chunks this batch writes, by condition id: the
    batch's own (``computed``, from simulate_rows) or, for a condition with no case in the batch,
    from its first case's row. A condition whose reference cannot be computed (its cases fail
    too) is left out: its rows of the chunk keep the fill value NaN."""
    out = {}
    with single_threaded():
        for chunk_rows in owned.values():
            for row in chunk_rows:
                cid = row["condition_id"]
                if cid in computed:
                    out[cid] = computed[cid]
                    continue
                try:
                    case = case_of(row, plan.signal, plan.profile)
                    out[cid] = reference(_simulator(plan.config_json, case.n_planets,
                                                    plan.channels), case)
                except (CbmsynthError, ValueError, ArithmeticError, np.linalg.LinAlgError):
                    pass
    return out


def _write_references(store: CatalogStore, plan: SweepPlan, owned: dict, refs: dict) -> None:
    """Each owned chunk of references.zarr written whole, in one assignment per array."""
    arrays = {name: store.open_array(reference_path(name), mode="r+")
              for name in ("line_amplitude", "line_phase", "line_frequency_hz")}
    n_ch = len(plan.channels)
    for j, chunk_rows in sorted(owned.items()):
        k = len(chunk_rows)
        amp = np.full((k, n_ch, plan.n_lines), np.nan)
        phase = np.full((k, n_ch, plan.n_lines), np.nan)
        freq = np.full((k, plan.n_lines), np.nan)
        for i, row in enumerate(chunk_rows):
            if row["condition_id"] not in refs:
                continue
            _, f, lines = refs[row["condition_id"]]
            n = min(len(f), plan.n_lines)
            amp[i, :, :n] = np.abs(lines[:n]).T
            phase[i, :, :n] = np.angle(lines[:n]).T
            freq[i, :n] = f[:n]
        lo = j * REFERENCE_CHUNK
        arrays["line_amplitude"][lo : lo + k] = amp
        arrays["line_phase"][lo : lo + k] = phase
        arrays["line_frequency_hz"][lo : lo + k] = freq


def run_batch(plan: SweepPlan, batch: int, rows: list[dict], owned: dict) -> dict:
    """Compute and write one batch; returns a small summary (counts, seconds).

    ``owned`` maps a chunk index of references.zarr to the rows (each condition's first case, in
    condition order) of the chunk this batch writes (each chunk has exactly one owner batch; see
    :func:`cbmsynth.sweep.engine._reference_owners`).

    Parameters
    ----------
    plan : SweepPlan
        The sweep's plan.
    batch : int
        Batch number.
    rows : list of dict
        The batch's rows of the case table (``plan.bounds(batch)``).
    owned : dict
        Chunk index of references.zarr -> the rows whose references this batch writes.

    Returns
    -------
    dict
        ``batch``, ``n_ok``, ``n_failed``, ``seconds`` and ``failures`` (``(case_id, error)``).

    Raises
    ------
    ValueError
        If ``rows`` does not match the batch's bounds.
    OSError
        If the catalog cannot be written (the batch is not committed).
    """
    t0 = time.perf_counter()
    store = CatalogStore(plan.url)
    with single_threaded():
        data, tacho, columns, status, error, computed = simulate_rows(plan, rows)
    start, stop = plan.bounds(batch)
    if stop - start != len(rows):
        raise ValueError(f"batch {batch} expects {stop - start} rows, got {len(rows)}")
    signals = store.open_array(SIGNALS, mode="r+")
    signals[start:stop] = data
    if tacho.shape[1]:  # a spec without tachometers has no tachometer chunks
        store.open_array(TACHOMETER, mode="r+")[start:stop] = tacho
    references = _owned_references(plan, owned, computed) if owned else {}
    if owned:
        _write_references(store, plan, owned, references)
    fragment = _fragment(plan, batch, rows, columns, status, error)
    store.write_bytes_atomic(fragment_path(batch), fragment)
    marker = {
        "batch": batch,
        "start": start,
        "stop": stop,
        "cbmsynth_version": __version__,
        "n_ok": int((status == "ok").sum()),
        "n_failed": int((status == "failed").sum()),
        "signals_sha256": hashlib.sha256(data.tobytes()).hexdigest(),
        "tachometer_sha256": hashlib.sha256(tacho.tobytes()).hexdigest(),
        "fragment_sha256": hashlib.sha256(fragment).hexdigest(),
        "case_ids": [r["case_id"] for r in rows],
        "references": sorted(r["condition_id"] for rows_ in owned.values() for r in rows_),
    }
    store.write_json(marker_path(batch), marker)
    return {
        "batch": batch,
        "n_ok": marker["n_ok"],
        "n_failed": marker["n_failed"],
        "seconds": time.perf_counter() - t0,
        "failures": [
            (r["case_id"], e) for r, e, s in zip(rows, error, status, strict=True) if s == "failed"
        ],
    }
