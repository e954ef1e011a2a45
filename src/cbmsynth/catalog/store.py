"""Where a catalog lives: a local folder or an fsspec URL (``memory://``, ``s3://``, ...).

Layout (``FORMAT_VERSION`` 5)::

    <root>/manifest.json        format version, cbmsynth version, config hash, sweep spec, channel
                                and tachometer names, status
    <root>/README.md            the dataset card: what the catalog holds, its labels, how it was
                                made, what to cite (generated; see :mod:`.card`)
    <root>/conditions.parquet   one row per operating condition (reference signatures' index)
    <root>/cases/part-NNNNNN.parquet   one fragment per batch (written as .tmp, then renamed)
    <root>/signals.zarr         group (CF-style global attributes, consolidated metadata):
        acceleration(case, channel, time)  float32, signal units, one chunk per batch (lz4)
        tachometer(case, tacho, time)      float32, V, the pulse trains, one chunk per batch (zstd)
        case, channel, time, tacho         coordinates: case ids, channel names, time (s),
                                           tachometer names
        CASE_COORDS                        per-case coordinates (along case): the case's parameters
                                           and labels, the case table's columns
        tacho_shaft, pulses_per_rev, tacho_angle_deg   per-tachometer coordinates (along tacho)
        CHANNEL_COORDS                     per-channel coordinates (along channel): kind, node or
                                           casing point, direction, global position (m),
                                           accelerometer axis
    <root>/references.zarr      noise-free healthy line spectra per operating condition:
        line_amplitude, line_phase (condition, channel, line), line_frequency_hz (condition, line),
                                           REFERENCE_CHUNK conditions per chunk
        condition, channel, line           coordinates: condition ids, channel names, line index
        CONDITION_COORDS                   per-condition coordinates: the operating condition
    <root>/commits/batch-NNNNNN.json   one marker per finished batch, written last (the sha256 of
                                its acceleration and tachometer regions and of its fragment)
    <root>/lock.json            held while a sweep writes (see :mod:`.lock`)

Every Zarr chunk ends in a crc32c checksum (the ``crc32c`` codec of the Zarr v3 spec: any Zarr
reader checks it on decode) and every Parquet page carries its CRC (readers check it when asked:
``page_checksum_verification``; :func:`~cbmsynth.catalog.verify.verify` does).

Failed cases are rows of their batch's fragment with ``status = failed`` and the reason in ``error``;
their acceleration and tachometer rows hold the fill value NaN.

Format 2 (cbmsynth with operating profiles): the case table gained ``speed_fluctuation_pct`` and
``torque_fluctuation_pct``, every id changed (they hash the operating profile), and signals.zarr
gained the tachometer. Format 3 (local faults and the measured FE2 baseline): the case table gained
``faults`` and the label columns ``fault_component``, ``fault_tooth``, ``fault_size``,
``fault_size_unit`` (``severity`` is now the normalised severity of each type), the indicators
``fe2_oracle_max`` and ``na4``, and ``fe2_*`` compare against a recorded healthy baseline instead of
the model's noise-free spectrum; the manifest records the severity classes and label encodings;
every id changed (they hash the format version). Format 4 (the planetary stage as a source): the
planetary meshes and the casing and ring-gear channels are in every signal, the 4-planet stage sits at
its assembled positions, signals.zarr gained the per-channel coordinates, and every id changed.
Format 5 (self-describing): the case parameters and labels are coordinates of signals.zarr, the
conditions coordinates of references.zarr, both groups have consolidated metadata, CF-style global
attributes and CF unit strings (``m s-2``), chunks and pages carry checksums, the dataset card
``README.md`` is new, and every id changed. Older catalogs are refused: regenerate them.
"""

from __future__ import annotations

import json
import os
import re
import uuid
from dataclasses import dataclass

import fsspec
import zarr
from zarr.storage import FsspecStore, LocalStore

#: 6: the TSA indicators average with a taper and stop at the record's Nyquist order (same
#: signals, other indicator values: a catalog of 5 cannot be resumed by this version); 7: the
#: other meshes' near-synchronous lines are fitted and removed before the average (other values
#: of the TSA indicators again); 8: a varying record's lines on a shared lattice of speed nodes,
#: summed in single precision, and its FE2 oracle from every line's envelope (other signal bits
#: at ~5e-7 of the lines, other fe2_oracle values with the planetary stage or a unit)
FORMAT_VERSION = 8
# The layout: every path a catalog holds is named here (catalog-relative, "/"-separated).
MANIFEST = "manifest.json"
SIGNALS_GROUP = "signals.zarr"
REFERENCES_GROUP = "references.zarr"
CONDITIONS = "conditions.parquet"
CASES_DIR = "cases"
COMMITS_DIR = "commits"
FAILURES_DIR = "failures"
SIGNALS = f"{SIGNALS_GROUP}/acceleration"
TACHOMETER = f"{SIGNALS_GROUP}/tachometer"
#: the arrays of references.zarr
REFERENCE_ARRAYS = ("line_amplitude", "line_phase", "line_frequency_hz")
#: conditions per chunk of references.zarr: each chunk is written whole by one batch (the batch of
#: its first condition's first case), so the files grow with batches, not conditions
REFERENCE_CHUNK = 64
#: a commit marker's and a fragment's file name (in COMMITS_DIR, CASES_DIR)
MARKER_RE = re.compile(r"^batch-(\d{6})\.json$")
FRAGMENT_RE = re.compile(r"^part-(\d{6})\.parquet$")
#: per-tachometer coordinate arrays of signals.zarr (along ``tacho``), as Simulator.simulate names them
TACHO_COORDS = ("tacho", "tacho_shaft", "pulses_per_rev", "tacho_angle_deg")
#: per-channel coordinate arrays of signals.zarr (along ``channel``): "shaft" or "casing", the model
#: node or casing point, the global position (m) and the unit axis the accelerometer reads
CHANNEL_COORDS = ("channel_kind", "channel_location", "channel_direction", "channel_x_m",
                  "channel_y_m", "channel_z_m", "channel_axis_x", "channel_axis_y", "channel_axis_z")
#: per-case coordinate arrays of signals.zarr (along ``case``): the case table's parameter columns
#: (:data:`cbmsynth.sweep.spec.CASE_COLUMNS` but the id) and its labels
#: (:data:`cbmsynth.catalog.labels.LABEL_COLUMNS`), so ``groupby("severity_class")`` needs no join
CASE_COORDS = ("unit_id", "input_speed_rpm", "input_torque_nm", "speed_fluctuation_pct",
               "torque_fluctuation_pct", "n_planets", "wear_severity", "faults", "replicate", "seed",
               "point_id", "condition_id", "healthy", "fault_type", "fault_component", "fault_tooth",
               "fault_size", "fault_size_unit", "severity", "severity_class")
#: the coordinate arrays of signals.zarr, written once by the client
SIGNAL_COORDS = ("case", "channel", "time", *TACHO_COORDS, *CHANNEL_COORDS, *CASE_COORDS)
#: per-condition coordinate arrays of references.zarr (along ``condition``)
CONDITION_COORDS = ("input_speed_rpm", "input_torque_nm", "speed_fluctuation_pct",
                    "torque_fluctuation_pct", "n_planets")
#: the coordinate arrays of references.zarr, written once by the client
REFERENCE_COORDS = ("condition", "channel", "line", *CONDITION_COORDS)
#: the dataset card
CARD = "README.md"


#: every top-level entry a sweep writes (a folder holding anything else is not a catalog; see
#: :func:`foreign_entries`)
TOP_LEVEL_ENTRIES = (
    MANIFEST,
    CARD,
    CONDITIONS,
    CASES_DIR,
    COMMITS_DIR,
    FAILURES_DIR,
    SIGNALS_GROUP,
    REFERENCES_GROUP,
    "lock.json",
    "lock.json.takeover",
)
#: the temporary files an interrupted atomic write leaves: ``write_bytes_atomic``'s
#: ``<name>.<12 hex>.tmp`` (fragments, markers, the manifest, conditions.parquet), the lock's
#: ``lock.json.<32 hex>.tmp`` and zarr's LocalStore ``<stem>.<32 hex>.partial`` (chunks and
#: zarr.json are written to a temporary name and renamed); any other ``*.tmp`` inside the
#: catalog counts as one too
PARTIAL_RE = re.compile(r"\.[0-9a-f]{32}\.partial$")
#: the leftovers that can sit at the top level of a catalog
TOP_LEVEL_LEFTOVER_RE = re.compile(
    r"^(?:manifest\.json|README\.md|conditions\.parquet|lock\.json)\.[0-9a-f]{12,32}\.tmp$"
)


def is_leftover(rel: str) -> bool:
    """Whether a catalog-relative path is the temporary file of an interrupted atomic write.

    Parameters
    ----------
    rel : str
        A path relative to the catalog root.

    Returns
    -------
    bool
        True for any ``*.tmp`` and for zarr's ``<stem>.<32 hex>.partial`` (:data:`PARTIAL_RE`).
    """
    return rel.endswith(".tmp") or PARTIAL_RE.search(rel) is not None


def format_version_problem(version) -> str | None:
    """Why a manifest's ``format_version`` cannot be read by this cbmsynth, or None if it can.

    Parameters
    ----------
    version : object
        The manifest's ``format_version`` (None when absent).

    Returns
    -------
    str or None
        A one-line reason with the regeneration command, or None for :data:`FORMAT_VERSION`.
    """
    if version == FORMAT_VERSION and not isinstance(version, bool):
        return None
    what = "no format version" if version is None else f"format version {version!r}"
    return (
        f"{what}: this cbmsynth writes and reads {FORMAT_VERSION}; regenerate the catalog "
        "(cbmsynth sweep <spec> --catalog <path> --overwrite)"
    )


def is_local(url: str) -> bool:
    """Whether a catalog URL is on the local file system (a plain path or ``file://``).

    Parameters
    ----------
    url : str
        Path or fsspec URL.

    Returns
    -------
    bool
        True without a protocol or with ``file://``.
    """
    return "://" not in url or url.startswith("file://")


def local_path(url: str) -> str:
    """The file-system path of a local catalog URL (``file://`` removed).

    Parameters
    ----------
    url : str
        A local path or ``file://`` URL.

    Returns
    -------
    str
        The path, as given otherwise.
    """
    return url[len("file://") :] if url.startswith("file://") else url


@dataclass(frozen=True)
class CatalogStore:
    """File-system access under one catalog root.

    Paths given to the methods (``rel``, ``parts``, ``folder``, ``name``) are relative to the
    catalog root.

    Attributes
    ----------
    url : str
        The catalog's root: a local path or an fsspec URL (``s3://...``, ``memory://...``).
    """

    url: str

    @property
    def fs(self) -> fsspec.AbstractFileSystem:
        """The fsspec file system of the catalog (local ones create parent folders on write)."""
        if is_local(self.url):
            return fsspec.filesystem("file", auto_mkdir=True)
        fs, _ = fsspec.core.url_to_fs(self.url)
        return fs

    @property
    def root(self) -> str:
        """The catalog root as a path of :attr:`fs` (absolute for a local catalog)."""
        if is_local(self.url):
            return os.path.abspath(local_path(self.url))
        _, path = fsspec.core.url_to_fs(self.url)
        return path.rstrip("/")

    def path(self, *parts: str) -> str:
        """The full path of a catalog-relative path.

        Parameters
        ----------
        *parts : str
            Path components under the root, joined with ``/``.

        Returns
        -------
        str
            A path of :attr:`fs`.
        """
        return "/".join([self.root, *parts])

    def exists(self, *parts: str) -> bool:
        """Whether a catalog-relative path exists.

        Parameters
        ----------
        *parts : str
            Path components under the root.

        Returns
        -------
        bool
            True for an existing file or folder.
        """
        return self.fs.exists(self.path(*parts))

    def zarr_store(self, name: str):
        """A Zarr store of a folder of the catalog (``LocalStore`` locally, else ``FsspecStore``).

        Parameters
        ----------
        name : str
            Catalog-relative folder, e.g. ``"signals.zarr"``.

        Returns
        -------
        zarr.abc.store.Store
            The store.
        """
        if is_local(self.url):
            return LocalStore(self.path(name))
        return FsspecStore.from_url(self.url.rstrip("/") + "/" + name)

    def open_array(self, name: str, mode: str = "r") -> zarr.Array:
        """Open a Zarr array of the catalog.

        Parameters
        ----------
        name : str
            Catalog-relative path of the array, e.g. ``"signals.zarr/acceleration"``.
        mode : str
            Zarr's open mode (``"r"`` read-only, ``"r+"`` read-write, ...).

        Returns
        -------
        zarr.Array
            The array.
        """
        return zarr.open_array(self.zarr_store(name), mode=mode)

    def write_bytes_atomic(self, rel: str, data: bytes) -> None:
        """Write under a temporary name in the same folder, then rename: readers see all or nothing.

        Parameters
        ----------
        rel : str
            Catalog-relative path of the file (parent folders are created).
        data : bytes
            The file's content.
        """
        fs, final = self.fs, self.path(rel)
        tmp = f"{final}.{uuid.uuid4().hex[:12]}.tmp"
        parent = final.rsplit("/", 1)[0]
        fs.makedirs(parent, exist_ok=True)
        with fs.open(tmp, "wb") as f:
            f.write(data)
        fs.mv(tmp, final)

    def read_json(self, rel: str):
        """Read a JSON file of the catalog.

        Parameters
        ----------
        rel : str
            Catalog-relative path.

        Returns
        -------
        object
            The parsed JSON.

        Raises
        ------
        FileNotFoundError
            If there is no such file.
        ValueError
            If it is not valid JSON (``json.JSONDecodeError``).
        """
        with self.fs.open(self.path(rel), "rb") as f:
            return json.loads(f.read())

    def write_json(self, rel: str, obj) -> None:
        """Write ``obj`` as indented, key-sorted JSON, atomically (:meth:`write_bytes_atomic`).

        Parameters
        ----------
        rel : str
            Catalog-relative path.
        obj : object
            JSON-serialisable value.
        """
        self.write_bytes_atomic(rel, json.dumps(obj, indent=2, sort_keys=True).encode())

    def list(self, folder: str) -> list[str]:
        """Names (not paths) in a folder of the catalog; empty if it does not exist.

        Parameters
        ----------
        folder : str
            Catalog-relative folder (``""``: the root).

        Returns
        -------
        list of str
            Sorted entry names.
        """
        if not self.exists(folder):
            return []
        return sorted(p.rsplit("/", 1)[-1] for p in self.fs.ls(self.path(folder), detail=False))

    def remove(self, rel: str) -> None:
        """Remove a file or folder; one that is gone already (removed by someone else) is fine.

        Parameters
        ----------
        rel : str
            Catalog-relative path (a folder is removed recursively).
        """
        if self.exists(rel):
            try:
                self.fs.rm(self.path(rel), recursive=True)
            except FileNotFoundError:
                pass

    def leftovers(self) -> list[str]:
        """Catalog-relative paths of every temporary file of an interrupted write (see
        :func:`is_leftover`).

        Returns
        -------
        list of str
            Sorted catalog-relative paths (empty if the root does not exist).
        """
        root = self.root.rstrip("/")
        if not self.fs.exists(root):
            return []
        found = self.fs.find(root, withdirs=False, detail=False)
        rels = (p[len(root) + 1 :] for p in found if p.startswith(root + "/"))
        return sorted(r for r in rels if is_leftover(r))

    def foreign_entries(self) -> list[str]:
        """Top-level entries that no sweep writes: a folder with any is not a cbmsynth catalog.

        Returns
        -------
        list of str
            Names at the root that are neither :data:`TOP_LEVEL_ENTRIES` nor a top-level
            leftover of an interrupted write.
        """
        return [
            n
            for n in self.list("")
            if n not in TOP_LEVEL_ENTRIES and not TOP_LEVEL_LEFTOVER_RE.match(n)
        ]


def batch_name(prefix: str, batch: int, suffix: str) -> str:
    """The file name of a batch's file, ``"<prefix>-<batch, 6 digits><suffix>"``.

    Parameters
    ----------
    prefix : str
        E.g. ``"part"`` or ``"batch"``.
    batch : int
        Batch number.
    suffix : str
        Extension with its dot, e.g. ``".parquet"``.

    Returns
    -------
    str
        E.g. ``"part-000012.parquet"``.
    """
    return f"{prefix}-{batch:06d}{suffix}"


def fragment_path(batch: int) -> str:
    """The batch's Parquet fragment, catalog-relative.

    Parameters
    ----------
    batch : int
        Batch number.

    Returns
    -------
    str
        Path relative to the catalog root.
    """
    return f"{CASES_DIR}/{batch_name('part', batch, '.parquet')}"


def marker_path(batch: int) -> str:
    """The batch's commit marker, catalog-relative.

    Parameters
    ----------
    batch : int
        Batch number.

    Returns
    -------
    str
        Path relative to the catalog root.
    """
    return f"{COMMITS_DIR}/{batch_name('batch', batch, '.json')}"


def reference_path(name: str) -> str:
    """An array of references.zarr, catalog-relative.

    Parameters
    ----------
    name : str
        Array name, e.g. ``"line_amplitude"``.

    Returns
    -------
    str
        Path relative to the catalog root.
    """
    return f"{REFERENCES_GROUP}/{name}"
