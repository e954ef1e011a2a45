"""Writing and reading single-case signal files (``.zarr`` folders or ``.nc`` files), atomically."""

from __future__ import annotations

import shutil
import uuid
from pathlib import Path

import xarray as xr

from ..errors import InputError

SUFFIXES = (".zarr", ".nc")


def _check_suffix(path: Path, field: str) -> None:
    if path.suffix not in SUFFIXES:
        raise InputError(field, "must end in .zarr or .nc", str(path))


def write_signals(ds: xr.Dataset, path, overwrite: bool = False) -> Path:
    """Write ``ds`` to ``path``; written under a temporary name and renamed, so an interrupted write
    never leaves a half file under the final name; refuses an existing path unless ``overwrite``.

    Parameters
    ----------
    ds : xarray.Dataset
        The signals (e.g. :func:`~cbmsynth.signals.simulate.simulate`'s).
    path : str or Path
        Target, ending in ``.zarr`` (a folder) or ``.nc`` (netCDF).
    overwrite : bool, default False
        Replace an existing ``path``.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        (field ``--out``) If the suffix is neither, ``path`` exists without ``overwrite``, or its
        folder does not exist.
    """
    path = Path(path)
    _check_suffix(path, "out")
    if path.exists() and not overwrite:
        raise InputError("out", "exists (use --overwrite to replace it)", str(path))
    if not path.parent.is_dir():
        raise InputError("out", "folder does not exist", str(path.parent))
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.tmp{path.suffix}")
    try:
        if path.suffix == ".zarr":
            ds.to_zarr(tmp, mode="w-", consolidated=False)
        else:
            ds.to_netcdf(tmp)
        if path.exists():
            shutil.rmtree(path) if path.is_dir() else path.unlink()
        tmp.rename(path)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp) if tmp.is_dir() else tmp.unlink()
    return path


def read_signals(path) -> xr.Dataset:
    """Open a file written by :func:`write_signals` (loaded into memory).

    Parameters
    ----------
    path : str or Path
        A ``.zarr`` folder or ``.nc`` file.

    Returns
    -------
    xarray.Dataset
        The signals, loaded.

    Raises
    ------
    InputError
        If the suffix is neither, the file does not exist or cannot be read, or it has no
        ``acceleration`` variable.
    """
    path = Path(path)
    _check_suffix(path, "signal file")
    if not path.exists():
        raise InputError("signal file", "not found", str(path))
    try:
        if path.suffix == ".zarr":
            ds = xr.open_zarr(path, consolidated=False).load()
        else:
            with xr.open_dataset(path) as f:
                ds = f.load()
    except Exception as err:  # noqa: BLE001 - any unreadable file is the user's input problem
        raise InputError(
            "signal file", f"cannot read ({err.__class__.__name__})", str(path)
        ) from None
    if "acceleration" not in ds:
        raise InputError(
            "signal file",
            "has no 'acceleration' variable (not written by cbmsynth simulate?)",
            str(path),
        )
    return ds
