"""Reading a catalog: cases (pandas), signals (lazy xarray over Zarr), reference signatures, splits
and ML batches. Only committed batches are visible: a batch without its commit marker does not exist."""

from __future__ import annotations

import io
import warnings

import dask.array as da
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.dataset as pads
import pyarrow.parquet as pq
import xarray as xr

from ..config.validation import Count, check
from ..errors import InputError
from ..indicators.fe2 import amplitude_spectrum
from ..signals.case import CF_UNITS
from ..signals.faults import FAULT_TYPES
from .labels import SEVERITY_CLASSES
from .ml import (
    SPLITS,
    CaseDataset,
    IterableCaseDataset,
    buffer_plan,
    check_fractions,
    group_strata,
    iter_batches,
    plain_assignment,
    scarce_classes,
    stratified_assignment,
)
from .store import (
    CARD,
    CASE_COORDS,
    CASES_DIR,
    CHANNEL_COORDS,
    COMMITS_DIR,
    CONDITIONS,
    MANIFEST,
    MARKER_RE,
    REFERENCES_GROUP,
    SIGNALS,
    SIGNALS_GROUP,
    TACHOMETER,
    CatalogStore,
    format_version_problem,
    fragment_path,
    reference_path,
)
from .where import parse

LABELS = ("healthy", "severity_class", "wear_severity", "severity", "fault_type")
#: the integer codes of ``fault_type`` in :meth:`Catalog.batches` (a combination takes its local
#: fault's code: ``"crack+wear"`` is a crack)
FAULT_TYPE_CODES = ("none", "wear", *FAULT_TYPES)


def fault_type_code(fault_type: str) -> int:
    """The integer label of a ``fault_type`` value (:data:`FAULT_TYPE_CODES`).

    Parameters
    ----------
    fault_type : str
        A ``fault_type`` of the case table, types joined by ``"+"`` for a combination.

    Returns
    -------
    int
        The largest code of its parts (``"crack+wear"`` is a crack).

    Raises
    ------
    InputError
        If a part is not in :data:`FAULT_TYPE_CODES`.
    """
    parts = str(fault_type).split("+")
    unknown = [t for t in parts if t not in FAULT_TYPE_CODES]
    if unknown:
        raise InputError("fault_type", f"one of {', '.join(FAULT_TYPE_CODES)}", unknown[0])
    return max(FAULT_TYPE_CODES.index(t) for t in parts)


#: the ordered classes of the categorical labels: code k is ``CLASSES[label][k]``
CLASSES = {
    "healthy": (False, True),
    "severity_class": SEVERITY_CLASSES,
    "fault_type": FAULT_TYPE_CODES,
}


def _check_label(label) -> None:
    if not isinstance(label, str) or label not in LABELS:
        raise InputError("label", f"one of {', '.join(LABELS)}", label)


def encode_label(frame: pd.DataFrame, label: str) -> np.ndarray:
    """The encoded label of each case, shape (n,): int64 codes (see :data:`CLASSES`) or float64.

    Parameters
    ----------
    frame : pandas.DataFrame
        Case-table rows (n of them) holding the label's column.
    label : str
        One of :data:`LABELS`.

    Returns
    -------
    ndarray, shape (n,)
        int64 class codes for ``healthy``, ``severity_class`` and ``fault_type``; float64 values
        for the continuous ``wear_severity`` and ``severity``.

    Raises
    ------
    InputError
        An unknown label, or a value outside the label's classes.
    """
    _check_label(label)
    values = frame[label]
    if label == "severity_class":
        unknown = sorted(set(values) - set(SEVERITY_CLASSES))
        if unknown:
            raise InputError("severity_class", "not a severity class", unknown[0])
        return values.map(SEVERITY_CLASSES.index).to_numpy(np.int64)
    if label == "fault_type":
        return values.map(fault_type_code).to_numpy(np.int64)
    if label == "healthy":
        return values.to_numpy(bool).astype(np.int64)
    return values.to_numpy(np.float64)


def label_encodings() -> dict:
    """How :meth:`Catalog.batches` and the datasets encode each label, JSON-serialisable (every
    manifest records it): ``{label: {"kind": "class", "classes": [...], "codes": [...]}`` or
    ``{"kind": "continuous", "dtype": "float64"}``...``}``.

    Returns
    -------
    dict
        Label name -> its encoding: ``kind``, ``column``, ``dtype`` and, for the class labels,
        ``classes`` and ``codes`` (``fault_type`` also a ``rule`` for combinations).
    """
    out = {}
    for label in LABELS:
        if label in CLASSES:
            classes = list(CLASSES[label])
            out[label] = {
                "kind": "class",
                "column": label,
                "classes": classes,
                "codes": list(range(len(classes))),
                "dtype": "int64",
            }
        else:
            out[label] = {"kind": "continuous", "column": label, "dtype": "float64"}
    out["fault_type"]["rule"] = (
        "types joined by '+' take the largest code of their parts (crack+wear is a crack)"
    )
    return out


#: the units :meth:`Catalog.signals` converts to, and their value in m s-2 (the stored unit strings
#: map to the same values)
READ_UNITS = {"m s-2": 1.0, "m/s^2": 1.0, "g": 9.80665, CF_UNITS["g"]: 9.80665}


class Catalog:
    """An opened catalog (``Catalog.open(path_or_url)``).

    Parameters
    ----------
    store : CatalogStore
        The catalog's storage (:class:`~cbmsynth.catalog.store.CatalogStore`).
    manifest : dict
        Its parsed ``manifest.json``.

    Attributes
    ----------
    store : CatalogStore
        Where the catalog lives (local folder or fsspec URL).
    manifest : dict
        The manifest: name, status, format version, planned cases and batches, channels,
        tachometers, sampling rate ``fs_hz`` and ``n_samples``, config name.
    """

    def __init__(self, store: CatalogStore, manifest: dict):
        self.store = store
        self.manifest = manifest

    @classmethod
    def open(cls, url: str) -> Catalog:
        """Open the catalog at a local path or fsspec URL.

        Parameters
        ----------
        url : str
            The catalog's folder (path or URL).

        Returns
        -------
        Catalog
            The opened catalog (complete or not).

        Raises
        ------
        InputError
            If there is no ``manifest.json``, it is not a JSON object, or its format version is
            not one this cbmsynth reads.
        """
        store = CatalogStore(str(url))
        if not store.exists(MANIFEST):
            raise InputError("catalog", "not a cbmsynth catalog (no manifest.json)", str(url))
        try:
            manifest = store.read_json(MANIFEST)
        except ValueError:
            raise InputError("catalog", "manifest.json is not valid JSON", str(url)) from None
        if not isinstance(manifest, dict):
            raise InputError("catalog", "manifest.json is not a JSON object", str(url))
        problem = format_version_problem(manifest.get("format_version"))
        if problem:
            raise InputError("catalog", problem, str(url))
        return cls(store, manifest)

    # ------------------------------------------------------------------ cases
    @property
    def channels(self) -> list[str]:
        """Names of the accelerometer channels (the ``channel`` coordinate of :meth:`signals`)."""
        return list(self.manifest["channels"])

    @property
    def tachometers(self) -> list[str]:
        """Names of the tachometer channels (the ``tacho`` coordinate of :meth:`tachometer`)."""
        return list(self.manifest["tachometers"])

    def committed_batches(self) -> list[int]:
        """Indices of the batches that carry a commit marker, ascending.

        Returns
        -------
        list of int
            Committed batch numbers (an interrupted batch has no marker and is not listed).
        """
        matches = map(MARKER_RE.match, self.store.list(COMMITS_DIR))
        return sorted(int(m.group(1)) for m in matches if m)

    def _fragments(self) -> list[str]:
        return [
            self.store.path(fragment_path(b))
            for b in self.committed_batches()
        ]

    def _dataset(self):
        paths = self._fragments()
        if not paths:
            return None
        return pads.dataset(paths, format="parquet", filesystem=self.store.fs)

    def dataset(self) -> pads.Dataset:
        """The case table as a pyarrow dataset of the committed fragments only (a fragment
        without its commit marker is an interrupted batch and is left out), for DuckDB, polars or
        pyarrow users: ``duckdb.sql("select * from ds")`` with ``ds = cat.dataset()``. Failed
        cases are rows with ``status = 'failed'``. A catalog with no committed batch gives an
        empty dataset with no columns.

        Returns
        -------
        pyarrow.dataset.Dataset
            The committed Parquet fragments of the case table.
        """
        ds = self._dataset()
        return pads.dataset([], schema=pa.schema([])) if ds is None else ds

    def columns(self) -> list[str]:
        """Column names of the case table.

        Returns
        -------
        list of str
            The committed fragments' schema names (empty with no committed batch).
        """
        ds = self._dataset()
        return [] if ds is None else ds.schema.names

    def cases(
        self, where: str | None = None, columns=None, include_failed: bool = False
    ) -> pd.DataFrame:
        """Committed cases as a DataFrame, filtered by a where-expression (see :mod:`.where`).

        Parameters
        ----------
        where : str, optional
            Where-expression selecting the cases, e.g. ``"n_planets == 4 and healthy"``.
        columns : sequence of str, optional
            Only these columns, in this order (default all).
        include_failed : bool
            Also the rows of failed cases (``status == 'failed'``).

        Returns
        -------
        pandas.DataFrame
            One row per case, in ``row`` order (the case's index in ``signals.zarr``).

        Raises
        ------
        InputError
            An unknown column, or a where-expression that does not parse or names an unknown
            column.
        """
        ds = self._dataset()
        if ds is None:
            return pd.DataFrame(columns=list(columns) if columns else [])
        names = ds.schema.names
        if columns is not None:
            unknown = [c for c in columns if c not in names]
            if unknown:
                raise InputError("columns", "unknown column", unknown[0])
        filt = parse(where, names).to_pyarrow(ds.schema) if where else None
        table = ds.to_table(filter=filt)
        frame = table.to_pandas()
        if not include_failed and "status" in frame:
            frame = frame[frame["status"] == "ok"]
        frame = frame.sort_values("row", kind="stable").reset_index(drop=True)
        return frame[list(columns)] if columns is not None else frame

    # ---------------------------------------------------------------- signals
    def _lazy_rows(self, name: str, frame: pd.DataFrame):
        array = self.store.open_array(name)
        lazy = da.from_zarr(array)
        rows = frame["row"].to_numpy(np.int64)
        return array, (lazy[rows] if rows.size else lazy[:0])

    def _time(self):
        fs = float(self.manifest["fs_hz"])
        n_t = int(self.manifest["n_samples"])
        return fs, ("time", np.arange(n_t) / fs, {"units": "s"})

    def signals(
        self, where: str | None = None, cases: pd.DataFrame | None = None, units: str | None = None
    ) -> xr.DataArray:
        """Lazy ``acceleration(case, channel, time)`` of the selected committed cases.

        The coordinates are those of ``signals.zarr``: along ``case`` the case's parameters and
        labels (:data:`~cbmsynth.catalog.store.CASE_COORDS`, in memory, so
        ``.groupby("severity_class")`` works), along ``channel`` the sensors' kind, location,
        direction, position and axis.

        Parameters
        ----------
        where : str, optional
            Where-expression selecting the cases (see :mod:`.where`).
        cases : pandas.DataFrame, optional
            The cases (rows of :meth:`cases`) instead of ``where``.
        units : {"m s-2", "g"}, optional
            Convert to these units (lazily); default the catalog's own (``attrs["units"]``).

        Returns
        -------
        xarray.DataArray
            Dask-backed, shape ``(n_cases, n_channels, n_samples)``, float32, in ``attrs["units"]``;
            ``time`` in s, ``attrs["fs_hz"]`` the sampling rate (Hz).

        Raises
        ------
        InputError
            An unknown ``units`` or a bad where-expression.
        """
        frame = self.cases(where) if cases is None else cases
        array, data = self._lazy_rows(SIGNALS, frame)
        stored = array.attrs.get("units", "m s-2")
        out_units = stored
        if units is not None:
            if units not in READ_UNITS:
                raise InputError("units", f"one of {', '.join(READ_UNITS)}", units)
            data = data * np.float32(READ_UNITS[stored] / READ_UNITS[units])
            out_units = CF_UNITS["g"] if READ_UNITS[units] != 1.0 else CF_UNITS["m/s^2"]
        fs, time = self._time()
        return xr.DataArray(
            data,
            dims=("case", "channel", "time"),
            coords={
                "case": frame["case_id"].to_numpy(dtype=object),
                "channel": np.array(self.channels, dtype=object),
                "time": time,
                **self._channel_coords(),
                **self._case_coords(frame),
            },
            name="acceleration",
            attrs={"units": out_units, "long_name": "acceleration", "fs_hz": fs},
        )

    @staticmethod
    def _case_coords(frame: pd.DataFrame) -> dict:
        """The per-case coordinates (parameters and labels) of the selected cases."""
        out = {}
        for name in CASE_COORDS:
            if name in frame:
                values = frame[name].to_numpy()
                out[name] = ("case", values.astype(object) if values.dtype.kind in "OUT"
                             else values)
        return out

    def _channel_coords(self) -> dict:
        """The per-channel coordinates: kind ("shaft" or "casing"), location (model node or
        casing point), position (m) and axis, global."""
        group = SIGNALS_GROUP
        out = {}
        for name in CHANNEL_COORDS:
            values = np.asarray(self.store.open_array(f"{group}/{name}")[:])
            if values.dtype.kind in "fc":
                out[name] = ("channel", values, {"units": "m" if name.endswith("_m") else "1"})
            else:
                out[name] = ("channel", values.astype(object))
        return out

    def tachometer(
        self, where: str | None = None, cases: pd.DataFrame | None = None
    ) -> xr.DataArray:
        """Lazy ``tachometer(case, tacho, time)`` pulse trains (V) of the selected committed cases,
        with the per-tachometer coordinates ``tacho_shaft``, ``pulses_per_rev`` and
        ``tacho_angle_deg`` (as :meth:`Simulator.simulate <cbmsynth.signals.simulate.Simulator.simulate>`
        gives them).

        Parameters
        ----------
        where : str, optional
            Where-expression selecting the cases (see :mod:`.where`).
        cases : pandas.DataFrame, optional
            The cases (rows of :meth:`cases`) instead of ``where``.

        Returns
        -------
        xarray.DataArray
            Dask-backed, shape ``(n_cases, n_tachometers, n_samples)``, V; ``time`` in s.
        """
        frame = self.cases(where) if cases is None else cases
        array, data = self._lazy_rows(TACHOMETER, frame)
        fs, time = self._time()
        group = SIGNALS_GROUP
        per_tacho = {
            name: ("tacho", np.asarray(self.store.open_array(f"{group}/{name}")[:]))
            for name in ("tacho_shaft", "pulses_per_rev", "tacho_angle_deg")
        }
        per_tacho["tacho_shaft"] = ("tacho", per_tacho["tacho_shaft"][1].astype(object))
        return xr.DataArray(
            data,
            dims=("case", "tacho", "time"),
            coords={
                "case": frame["case_id"].to_numpy(dtype=object),
                "tacho": np.array(self.tachometers, dtype=object),
                "time": time,
                **per_tacho,
                **self._case_coords(frame),
            },
            name="tachometer",
            attrs={
                "units": array.attrs.get("units", "V"),
                "long_name": array.attrs.get("long_name", "tachometer pulse train"),
                "fs_hz": fs,
            },
        )

    # -------------------------------------------------------------- signature
    def conditions(self) -> pd.DataFrame:
        """The table of the catalog's noise-free reference conditions (``conditions.parquet``).

        Returns
        -------
        pandas.DataFrame
            One row per condition: its ``condition_id`` and ``index`` into the arrays of
            ``references.zarr``, and the condition's parameters.
        """
        with self.store.fs.open(self.store.path(CONDITIONS), "rb") as f:
            return pq.read_table(io.BytesIO(f.read())).to_pandas()

    def _nearest(
        self, frame: pd.DataFrame, speed_rpm, torque_nm, n_planets, wear=None, fluctuation=None
    ):
        for name, value, col in (
            ("speed_rpm", speed_rpm, "input_speed_rpm"),
            ("torque_nm", torque_nm, "input_torque_nm"),
        ):
            lo, hi = frame[col].min(), frame[col].max()
            if not lo - 1e-9 <= value <= hi + 1e-9:
                raise InputError(name, f"outside the catalog's range [{lo:g}, {hi:g}]", value)
        sub = frame[frame["n_planets"] == n_planets]
        if sub.empty:
            raise InputError(
                "n_planets",
                f"not in the catalog (has {sorted(frame['n_planets'].unique())})",
                n_planets,
            )
        span_s = max(frame["input_speed_rpm"].max() - frame["input_speed_rpm"].min(), 1e-9)
        span_t = max(frame["input_torque_nm"].max() - frame["input_torque_nm"].min(), 1e-9)
        d = ((sub["input_speed_rpm"] - speed_rpm) / span_s) ** 2 + (
            (sub["input_torque_nm"] - torque_nm) / span_t
        ) ** 2
        if wear is not None:
            d = d + (sub["wear_severity"] - wear) ** 2
        for col, value in (fluctuation or {}).items():
            if col in sub:  # the nearest fluctuation amplitude, in units of the catalog's span
                span = max(frame[col].max() - frame[col].min(), 1e-9)
                d = d + ((sub[col] - value) / span) ** 2
        return sub.loc[d.idxmin()]

    def signature(
        self,
        speed_rpm: float,
        torque_nm: float,
        n_planets: int,
        wear_severity: float = 0.0,
        speed_fluctuation_pct: float = 0.0,
        torque_fluctuation_pct: float = 0.0,
    ) -> xr.Dataset:
        """Reference amplitude spectrum at the nearest operating point of the catalog.

        The nearest point in speed, torque, wear and (in a catalog that sweeps them) the two
        fluctuation amplitudes, by default the steadiest one (nearest 0 %).

        ``mean_amplitude(channel, frequency)`` and ``std_amplitude``: over the replicates of the
        nearest point (speed, torque, planets, wear) — the statistical signature; with
        ``wear_severity = 0`` also the noise-free healthy line spectrum of that condition
        (``line_amplitude(channel, line)``, ``line_frequency_hz(line)``).

        Parameters
        ----------
        speed_rpm : float
            Input speed, rpm, within the catalog's range.
        torque_nm : float
            Input torque, N m, within the catalog's range.
        n_planets : int
            Planet count, one the catalog holds.
        wear_severity : float
            Wear severity (normalised, 0 healthy).
        speed_fluctuation_pct, torque_fluctuation_pct : float
            Fluctuation amplitudes, %, matched in a catalog that sweeps them.

        Returns
        -------
        xarray.Dataset
            ``mean_amplitude`` and ``std_amplitude`` ``(channel, frequency)`` in the catalog's
            units, frequency in Hz; the matched point and the number of records in ``attrs``.

        Raises
        ------
        InputError
            If the catalog has no committed cases, the speed or torque is outside its range, or
            it holds no case with ``n_planets`` planets.
        """
        cases = self.cases()
        if cases.empty:
            raise InputError("catalog", "has no committed cases", self.store.url)
        near = self._nearest(
            cases,
            speed_rpm,
            torque_nm,
            n_planets,
            wear_severity,
            {
                "speed_fluctuation_pct": speed_fluctuation_pct,
                "torque_fluctuation_pct": torque_fluctuation_pct,
            },
        )
        sel = cases[cases["point_id"] == near["point_id"]]
        x = self.signals(cases=sel).values.astype(float)
        fs = float(self.manifest["fs_hz"])
        freqs, amp = amplitude_spectrum(x, fs)
        ds = xr.Dataset(
            {
                "mean_amplitude": (("channel", "frequency"), amp.mean(0)),
                "std_amplitude": (("channel", "frequency"), amp.std(0)),
            },
            coords={
                "channel": np.array(self.channels, dtype=object),
                "frequency": ("frequency", freqs, {"units": "Hz"}),
            },
            attrs={
                "input_speed_rpm": float(near["input_speed_rpm"]),
                "input_torque_nm": float(near["input_torque_nm"]),
                "n_planets": int(near["n_planets"]),
                "wear_severity": float(near["wear_severity"]),
                "speed_fluctuation_pct": float(near.get("speed_fluctuation_pct", 0.0)),
                "torque_fluctuation_pct": float(near.get("torque_fluctuation_pct", 0.0)),
                "n_records": int(len(sel)),
                "units": self.signals(cases=sel[:0]).attrs["units"],
                "requested": [speed_rpm, torque_nm, n_planets, wear_severity],
            },
        )
        if wear_severity == 0:
            cond = self.conditions()
            index = int(cond.loc[cond["condition_id"] == near["condition_id"], "index"].iloc[0])
            amp_l = self.store.open_array(reference_path("line_amplitude"))[index]
            f_l = self.store.open_array(reference_path("line_frequency_hz"))[index]
            keep = np.isfinite(f_l)
            ds["line_amplitude"] = (("channel", "line"), amp_l[:, keep])
            ds["line_frequency_hz"] = (("line",), f_l[keep])
        return ds

    # ---------------------------------------------------------------- ML
    def split(
        self,
        fractions=(0.7, 0.15, 0.15),
        seed: int = 0,
        group: str = "point_id",
        where: str | None = None,
        stratify: str | None = "severity_class",
    ) -> pd.DataFrame:
        """Cases with a ``split`` column (train / validation / test), whole groups stratified by a
        label.

        Each group (default ``point_id``: the replicates of one operating point and fault state;
        any column, e.g. ``unit_id`` or ``condition_id``) goes wholly to one split. With
        ``stratify`` (a column, default ``severity_class``) the groups are dealt out stratum by
        stratum: a group's stratum is its most frequent value of the column (ties: the smallest
        value); within a stratum the groups are ordered by a hash of (seed, group id) and each
        split gets its share by largest-remainder rounding, and at least one group when the
        stratum has at least as many groups as there are splits with a positive fraction (see
        :func:`.ml.split_counts`). A class that fewer groups hold than there are such splits
        cannot be in all of them: a ``UserWarning`` names it and its number of groups.
        ``stratify=None``: each group's split from its hash alone (stable under catalog growth;
        a stratified split can move a few groups when the catalog grows).

        The assignment depends on the seed, the group ids and their strata, never on row order.

        Parameters
        ----------
        fractions : sequence of 3 floats
            Train, validation and test shares of the groups, non-negative, summing to 1.
        seed : object
            Anything with a stable ``str``.
        group, stratify : str
            Columns of the case table.
        where : str, optional
            Where-expression selecting the cases (see :mod:`.where`).

        Returns
        -------
        pd.DataFrame
            The selected cases (row order) with a ``split`` column.

        Raises
        ------
        InputError
            Bad fractions, an unknown group or stratify column.
        """
        f = check_fractions(fractions)
        frame = self.cases(where)
        names = set(frame.columns) | set(self.columns())
        if not isinstance(group, str) or group not in names:
            raise InputError("group", "unknown column", group)
        if stratify is not None and (not isinstance(stratify, str) or stratify not in names):
            raise InputError("stratify", "unknown column (or None)", stratify)
        if frame.empty:
            frame["split"] = pd.Series(dtype=object)
            return frame
        keys = frame[group].astype(str)
        if stratify is None:
            unique = np.array(sorted(keys.unique()), dtype=object)
            split_of = dict(zip(unique, plain_assignment(unique, f, seed), strict=True))
        else:
            strata = group_strata(keys, frame[stratify])
            assigned = stratified_assignment(strata.index, strata.to_numpy(), f, seed)
            split_of = dict(zip(strata.index, assigned, strict=True))
            n_splits = int((f > 0).sum())
            for label, n in scarce_classes(keys, frame[stratify], n_splits).items():
                warnings.warn(
                    f"split: {stratify} {label!r} is held by {n} group(s) of {group}, too few for "
                    f"{n_splits} splits: not every split holds it",
                    UserWarning,
                    stacklevel=2,
                )
        frame["split"] = keys.map(split_of).to_numpy(dtype=object)
        return frame

    def classes(self, label: str) -> list:
        """The ordered classes of a categorical label: the class of code ``k`` is ``classes[k]``.

        ``healthy``: ``[False, True]`` (codes 0, 1); ``severity_class``: :data:`SEVERITY_CLASSES`;
        ``fault_type``: :data:`FAULT_TYPE_CODES` (a combination takes its local fault's code).

        Parameters
        ----------
        label : str
            A categorical label: ``healthy``, ``severity_class`` or ``fault_type``.

        Returns
        -------
        list
            The classes in code order.

        Raises
        ------
        InputError
            An unknown label, or a continuous one (``wear_severity``, ``severity``).
        """
        _check_label(label)
        if label not in CLASSES:
            raise InputError(
                "label", f"is continuous: classes exist for {', '.join(CLASSES)}", label
            )
        return list(CLASSES[label])

    def label_encodings(self) -> dict:
        """How :meth:`batches` and the datasets encode each label (:func:`label_encodings`).

        Returns
        -------
        dict
            Label name -> its encoding (kind, column, dtype, classes and codes).
        """
        return label_encodings()

    def _ml_selection(self, split, label, where, channels, seed, split_kwargs):
        """The selected cases, their encoded labels (n,) and the channel indices."""
        _check_label(label)
        if split is not None and split not in SPLITS:
            raise InputError("split", f"one of {', '.join(SPLITS)} (or None)", split)
        ch = self.channels if channels is None else list(channels)
        unknown = [c for c in ch if c not in self.channels]
        if unknown or not ch:
            raise InputError(
                "channels",
                "unknown channel" if unknown else "none given",
                unknown[0] if unknown else ch,
            )
        if split:
            frame = self.split(seed=seed, where=where, **split_kwargs)
            frame = frame[frame["split"] == split].reset_index(drop=True)
        else:
            frame = self.cases(where)
        return frame, encode_label(frame, label), [self.channels.index(c) for c in ch]

    def _chunk_len(self) -> int:
        array = self.store.open_array(SIGNALS)
        shards = getattr(array, "shards", None)
        return int((shards or array.chunks)[0])

    def batches(
        self,
        batch_size: int = 32,
        split: str | None = None,
        label: str = "healthy",
        where: str | None = None,
        channels=None,
        seed: int = 0,
        shuffle: bool = True,
        drop_last: bool = False,
        buffer_size: int | None = None,
        epoch: int = 0,
        **split_kwargs,
    ):
        """Yield ``(X, y)`` numpy batches: X (b, n_channels, n_time) float32, y (b,).

        Shuffled and chunk-aware (:func:`.ml.buffer_plan`): the chunks of the signals array (one
        per sweep batch) holding selected cases are visited in a seeded random order, read
        ``buffer_size`` cases at a time (default 8 chunks' worth; each chunk decoded once per
        pass), and the cases of a buffer are shuffled. Every selected case appears once per
        pass; the same (seed, epoch) gives the same order. ``seed`` also seeds :meth:`split`:
        vary ``epoch`` for a new order over the same split. ``shuffle=False``: row order.

        ``label``: ``healthy`` (0/1), ``severity_class`` (index into SEVERITY_CLASSES),
        ``wear_severity`` or ``severity`` (the normalised severity, float), or ``fault_type``
        (index into :data:`FAULT_TYPE_CODES`: 0 none, 1 wear, 2 crack, ...); see
        :meth:`classes` and :meth:`label_encodings`.

        Parameters
        ----------
        batch_size : int
            Cases per batch (the last one shorter unless ``drop_last``).
        split : {"train", "validation", "test"}, optional
            Only the cases of this split of :meth:`split` (``split_kwargs`` go to it).
        label : str
            The label ``y`` holds (above).
        where : str, optional
            Where-expression selecting the cases (see :mod:`.where`).
        channels : sequence of str, optional
            Channel names, default all.
        seed : int
            Seed of the order and of :meth:`split`.
        shuffle : bool
            Shuffled chunk-aware order; False: row order.
        drop_last : bool
            Leave out a last, shorter batch.
        buffer_size : int, optional
            Cases read and shuffled together.
        epoch : int
            The pass whose order is used.
        **split_kwargs
            Further arguments of :meth:`split` (``fractions``, ``group``, ``stratify``).

        Yields
        ------
        X : ndarray, shape (b, n_channels, n_samples)
            float32 accelerations, in the catalog's units.
        y : ndarray, shape (b,)
            The encoded labels (int64 codes or float64).

        Raises
        ------
        InputError
            An unknown label, split or channel, a batch or buffer size below 1.
        """
        batch_size = check("batch_size", batch_size, Count)
        if buffer_size is not None:
            buffer_size = check("buffer_size", buffer_size, Count)
        frame, y, ch_index = self._ml_selection(split, label, where, channels, seed, split_kwargs)
        rows = frame["row"].to_numpy(np.int64)
        buffers = buffer_plan(rows, self._chunk_len(), buffer_size, seed, shuffle, epoch)
        array = self.store.open_array(SIGNALS)
        return iter_batches(array, rows, y, ch_index, buffers, batch_size, bool(drop_last))

    def map_dataset(
        self,
        split: str | None = None,
        label: str = "healthy",
        where: str | None = None,
        channels=None,
        seed: int = 0,
        **split_kwargs,
    ) -> CaseDataset:
        """A map-style dataset of the selected cases (PyTorch's ``Dataset`` protocol, torch not
        needed): ``len(ds)``, ``ds[i] -> (x float32 (n_channels, n_time), y)``, in row order, the
        labels encoded as in :meth:`batches`. Arguments as :meth:`batches`.

        Parameters
        ----------
        split : {"train", "validation", "test"}, optional
            Only the cases of this split of :meth:`split`.
        label : str
            The label ``y`` holds (as :meth:`batches`).
        where : str, optional
            Where-expression selecting the cases.
        channels : sequence of str, optional
            Channel names, default all.
        seed : int
            Seed of :meth:`split`.
        **split_kwargs
            Further arguments of :meth:`split`.

        Returns
        -------
        CaseDataset
            ``len(ds)`` cases; ``ds[i]`` reads one case from ``signals.zarr``.

        Raises
        ------
        InputError
            An unknown label, split or channel.
        """
        frame, y, ch_index = self._ml_selection(split, label, where, channels, seed, split_kwargs)
        return CaseDataset(
            self.store, frame["row"], y, ch_index, frame["case_id"], self._chunk_len()
        )

    def iterable_dataset(
        self,
        split: str | None = None,
        label: str = "healthy",
        where: str | None = None,
        channels=None,
        seed: int = 0,
        shuffle: bool = True,
        buffer_size: int | None = None,
        worker_id: int | None = None,
        num_workers: int | None = None,
        **split_kwargs,
    ) -> IterableCaseDataset:
        """An iterable dataset of the selected cases (PyTorch's ``IterableDataset`` protocol,
        torch not needed): iterating yields each case's ``(x, y)`` once in the shuffled,
        chunk-aware order of :meth:`batches`; in a DataLoader worker only that worker's shard of
        chunks (``torch.utils.data.get_worker_info()``, when torch is installed; or the explicit
        ``worker_id`` of ``num_workers``). ``set_epoch(k)`` reorders the next passes.

        Arguments as :meth:`batches`; ``worker_id`` and ``num_workers`` fix the shard by hand.

        Parameters
        ----------
        split : {"train", "validation", "test"}, optional
            Only the cases of this split of :meth:`split`.
        label : str
            The label ``y`` holds (as :meth:`batches`).
        where : str, optional
            Where-expression selecting the cases.
        channels : sequence of str, optional
            Channel names, default all.
        seed : int
            Seed of the order and of :meth:`split`.
        shuffle : bool
            Shuffled chunk-aware order; False: row order.
        buffer_size : int, optional
            Cases read and shuffled together (default 8 chunks' worth).
        worker_id, num_workers : int, optional
            This worker's shard, given together.
        **split_kwargs
            Further arguments of :meth:`split`.

        Returns
        -------
        IterableCaseDataset
            The dataset; iterate it once per epoch.

        Raises
        ------
        InputError
            An unknown label, split or channel, a buffer size below 1, or a bad worker shard.
        """
        if buffer_size is not None:
            buffer_size = check("buffer_size", buffer_size, Count)
        frame, y, ch_index = self._ml_selection(split, label, where, channels, seed, split_kwargs)
        return IterableCaseDataset(
            self.store,
            frame["row"],
            y,
            ch_index,
            frame["case_id"],
            self._chunk_len(),
            shuffle=shuffle,
            seed=seed,
            buffer_size=buffer_size,
            worker_id=worker_id,
            num_workers=num_workers,
        )

    # ---------------------------------------------------------------- info
    def __repr__(self) -> str:
        m = self.manifest
        seconds = m["n_samples"] / m["fs_hz"]
        return (
            f"<cbmsynth.Catalog {m['name']!r} at {self.store.url}: format {m['format_version']}, "
            f"{m['status']}, {len(self.committed_batches())}/{m['n_batches']} batches of "
            f"{m['n_cases']} cases; {len(self.channels)} channels x {seconds:g} s at "
            f"{m['fs_hz']:g} Hz; config {m['config_name']!r}>"
        )

    def to_frame(self, where: str | None = None) -> pd.DataFrame:
        """The committed, successful cases as a DataFrame (:meth:`cases`).

        Parameters
        ----------
        where : str, optional
            Where-expression selecting the cases.

        Returns
        -------
        pandas.DataFrame
            One row per case, in ``row`` order.
        """
        return self.cases(where)

    def to_dict(self) -> dict:
        """A JSON-ready summary (:meth:`info`: what ``cbmsynth info --json`` prints).

        Returns
        -------
        dict
            As :meth:`info`.
        """
        return self.info()

    def info(self) -> dict:
        """A JSON-ready summary of the catalog (what ``cbmsynth info --json`` prints).

        Returns
        -------
        dict
            URL, name, status, planned / committed / ok / failed case counts, committed batches,
            counts per label value, parameter ranges (rpm, N m, %, wear), channels, tachometers,
            array shapes, size on storage (bytes) and config name.
        """
        frame = self.cases(include_failed=True)
        ok = frame[frame["status"] == "ok"] if not frame.empty else frame
        fs = self.store.fs
        size = sum(
            fs.du(self.store.path(p), total=True)
            for p in (SIGNALS_GROUP, REFERENCES_GROUP, CASES_DIR, COMMITS_DIR, MANIFEST, CARD)
            if self.store.exists(p)
        )
        ranges = {
            c: [float(ok[c].min()), float(ok[c].max())] if not ok.empty else None
            for c in (
                "input_speed_rpm",
                "input_torque_nm",
                "speed_fluctuation_pct",
                "torque_fluctuation_pct",
                "wear_severity",
            )
        }
        return {
            "catalog": self.store.url,
            "name": self.manifest["name"],
            "status": self.manifest["status"],
            "n_cases_planned": self.manifest["n_cases"],
            "n_committed": int(len(frame)),
            "n_ok": int(len(ok)),
            "n_failed": int((frame["status"] == "failed").sum()) if not frame.empty else 0,
            "batches": f"{len(self.committed_batches())}/{self.manifest['n_batches']}",
            "counts": {
                "healthy": {str(k): int(v) for k, v in ok["healthy"].value_counts().items()}
                if not ok.empty
                else {},
                "severity_class": {
                    str(k): int(v) for k, v in ok["severity_class"].value_counts().items()
                }
                if not ok.empty
                else {},
                "n_planets": {str(k): int(v) for k, v in ok["n_planets"].value_counts().items()}
                if not ok.empty
                else {},
                "fault_type": {
                    str(k): int(v) for k, v in ok["fault_type"].value_counts().sort_index().items()
                }
                if not ok.empty and "fault_type" in ok
                else {},
            },
            "ranges": ranges,
            "channels": self.channels,
            "tachometers": self.tachometers,
            "arrays": {
                name: list(self.store.open_array(rel).shape)
                for name, rel in (("acceleration", SIGNALS), ("tachometer", TACHOMETER))
            },
            "size_bytes": int(size),
            "config": self.manifest["config_name"],
        }
