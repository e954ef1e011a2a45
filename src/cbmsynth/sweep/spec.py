"""The sweep spec (TOML) and its expansion into a table of cases with content-hash ids.

A sweep spec names a catalog, a transmission model, a master seed, the measurement settings and
either a full-factorial ``[grid]`` or a sampled ``[random]`` design::

    name = "default"
    model = "oh58c"
    seed = 2026
    [signal]
    fs_hz = 25600
    [grid]
    wear_severity = [0.0, 0.5, 1.0]
    input_torque_nm = [262.6, 350.1]
    input_speed_rpm = [5454, 6060]
    n_planets = [3, 4]
    speed_fluctuation_pct = [0.0, 0.5]    # optional operating-profile axes
    torque_fluctuation_pct = [0.0]
    units = 8                              # optional: gearboxes 0..7 (or a list of unit ids)
    faults = ["none", "crack:pinion:tooth=3:depth=1mm"]   # optional: local fault sets
    replicates = 2
    [profile]                              # optional: the profile's fixed settings, every case
    speed_fluctuation = "sine"
    speed_fluctuation_hz = 2.0

The operating profile of a case (:class:`~cbmsynth.signals.profile.OperatingProfile`) is split in
two: its two amplitudes, ``speed_fluctuation_pct`` and ``torque_fluctuation_pct``, are sweep axes of
the design (lists in ``[grid]``, ``[low, high]`` ranges in ``[random]``, default 0), and everything
else (the fluctuation kind and frequency, a ramp, the mast ripple, the blade count) is the fixed
``[profile]`` table (:class:`ProfileSpec`) shared by every case. Each value has exactly one place:
the two amplitudes are refused in ``[profile]``.

``units`` crosses the design with gearbox units (:mod:`cbmsynth.signals.unit`): in ``[grid]`` a
count ``N`` (units 0..N-1) or a list of unit ids, in ``[random]`` a count (each point draws one of
units 0..N-1). Without it every case is the nominal design (``unit_id`` -1 in the table).

``faults`` crosses the design with local fault sets (:mod:`cbmsynth.signals.faults`: tooth cracks,
spalls and chips, bearing spalls, in their text form, several joined by ``+``, ``"none"`` for no
local fault): in ``[grid]`` a list of sets, in ``[random]`` a list of choices, each point drawing one
(stratified, from a stream of its own), where a choice may give its size as a range drawn per point
(``"crack:pinion:tooth=3:depth=0.2..2mm"``). The ``faults`` column holds each case's canonical set.
Without the axis every case has none, and every id is the one it had before the axis existed.

:func:`expand` turns a spec into one row per case; :class:`CaseTable` gives any slice of those
rows without holding the others (what the sweep engine uses). Every id and seed in that table is a
hash of the case's own canonical parameters, never of its row position, so growing a grid,
reordering its values or resuming a sweep keeps the ids and seeds of the cases that were already
there.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import pandas as pd
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from ..config.loader import parse_model, read_toml, validation_message
from ..config.validation import Count, NonNegativeFloat
from ..errors import InputError
from ..signals.case import (
    MAX_SEED,
    MAX_SPEED_RPM,
    MAX_TORQUE_NM,
    MIN_SPEED_RPM,
    Case,
    SignalSettings,
)
from ..signals.faults import NO_FAULT, format_faults, parse_faults
from ..signals.profile import OperatingProfile
from . import builtin

__all__ = [
    "GridSpec",
    "RandomSpec",
    "ProfileSpec",
    "PROFILE_AXES",
    "operating_profile",
    "SweepSpec",
    "load_spec",
    "spec_file",
    "parse_spec",
    "spec_hash",
    "expand",
    "CaseTable",
    "fault_checks",
    "case_from_row",
    "case_from_values",
    "model_key_columns",
    "CASE_COLUMNS",
]

#: Columns the engine groups cases by: one model (and one receptance) per key.
model_key_columns: tuple[str, ...] = ("n_planets", "input_speed_rpm")

#: The columns of :func:`expand`'s table, in order.
CASE_COLUMNS: tuple[str, ...] = (
    "case_id",
    "unit_id",
    "input_speed_rpm",
    "input_torque_nm",
    "speed_fluctuation_pct",
    "torque_fluctuation_pct",
    "n_planets",
    "wear_severity",
    "faults",
    "replicate",
    "seed",
    "point_id",
    "condition_id",
)

#: The operating-profile fields that are sweep axes (the rest of the profile is ``[profile]``).
PROFILE_AXES: tuple[str, ...] = ("speed_fluctuation_pct", "torque_fluctuation_pct")
#: The case-table columns of the operating condition: healthy and worn cases share them.
CONDITION_COLUMNS: tuple[str, ...] = (
    "input_speed_rpm",
    "input_torque_nm",
    *PROFILE_AXES,
    "n_planets",
)

_CONTINUOUS_AXES = ("input_speed_rpm", "input_torque_nm", "wear_severity")
#: ``unit_id`` of the nominal design (perfect gears, nominal bearings, damping and sensors)
NOMINAL_UNIT = -1
# the unit draws of a random design come from a stream of their own too
_UNIT_STREAM = 0x0417
# the profile axes are drawn from their own random stream, so adding them left the draws of the
# other axes (and so every random design written before them) unchanged
_PROFILE_STREAM = 0xF1C7
_FAULT_STREAM = 0xFA17
_HEALTHY_STREAM = 0x4EA1
_RANGE = re.compile(
    r"=\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*\.\.\s*"
    r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
)
_SEED_BITS = 63  # seeds fit a signed 64-bit integer column (Parquet, pandas)
_ID_CHARS = 16

# Scalar types. strict=True: a TOML string or boolean is a wrong type, not something to coerce;
# an integer is still accepted for a float. The physical bounds are the Case's (signals/case.py
# says why): a speed of 1e-300 rpm or a torque of 1e308 N m passed here and then failed every case.
_Speed = Annotated[
    float, Field(ge=MIN_SPEED_RPM, le=MAX_SPEED_RPM, allow_inf_nan=False, strict=True)
]
_Torque = Annotated[float, Field(ge=0, le=MAX_TORQUE_NM, allow_inf_nan=False, strict=True)]
_NonNeg = NonNegativeFloat  # the shared vocabulary's (config/validation.py)
_Planets = Count
_Count = Count
_UnitId = Annotated[int, Field(ge=0, le=MAX_SEED, strict=True)]
_Pct = Annotated[float, Field(ge=0, lt=100, allow_inf_nan=False, strict=True)]
#: cases in one sweep. The client holds no row of the case table (:class:`CaseTable`), but it
#: writes every case's coordinates (two hashes and the labels of each) before the first batch:
#: a million cases start in 25 s (a grid) to 85 s (``sweeps/large.toml``'s random design with
#: faults) on 2 cores, so ten million would wait 4 to 15 min before any case ran
MAX_CASES = 1_000_000

_DEFAULTS = Case()  # the single value of an axis a spec leaves out
_PROFILE = OperatingProfile()


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


def _distinct(values: tuple) -> tuple:
    if not values:
        raise ValueError("give at least one value")
    seen = set()
    for v in values:
        key = float(v)
        if key in seen:
            raise ValueError(f"duplicate value {v!r}")
        seen.add(key)
    return values


def _list(values, message: str):
    if not isinstance(values, list | tuple):
        raise ValueError(message)
    return values


def _range(values: tuple[float, float]) -> tuple[float, float]:
    low, high = values
    if low > high:
        raise ValueError(f"low > high: give [low, high], got [{low}, {high}]")
    return values


def _fault_sets(values, ranges: bool) -> tuple[str, ...]:
    """Validated fault sets in canonical text (distinct); with ``ranges`` a set may hold one
    ``lo..hi`` size range (kept as written, checked at both ends)."""
    values = _list(values, 'expected a list of fault sets, e.g. ["none", "crack:pinion:depth=1mm"]')
    if not values:
        raise ValueError("give at least one fault set")
    out = []
    for i, text in enumerate(values):
        if not isinstance(text, str):
            raise ValueError(f"item {i}: expected fault text, got {text!r}")
        try:
            found = _RANGE.findall(text)
            if found and not ranges:
                raise ValueError(f"item {i}: a size range needs [random] (a grid lists sizes)")
            if len(found) > 1:
                raise ValueError(f"item {i}: at most one size range per choice, got {text!r}")
            if found:
                lo, hi = (float(x) for x in found[0])
                if not lo < hi:
                    raise ValueError(f"item {i}: a range needs low < high, got {text!r}")
                for end in (lo, hi):
                    parse_faults(_RANGE.sub(f"={end!r}", text), f"item {i}")
                out.append(" ".join(text.split()))
            else:
                out.append(format_faults(parse_faults(text, f"item {i}")))
        except InputError as err:
            raise ValueError(str(err)) from None
    if len(set(out)) != len(out):
        dup = next(x for x in out if out.count(x) > 1)
        raise ValueError(f"duplicate fault set {dup!r}")
    return tuple(out)


@functools.lru_cache(maxsize=64)
def _fault_range(choice: str):
    """A choice with a size range, parsed once: the fault set at the low end, the index of the
    fault and the field (``size`` or ``width``) that varies, and the range in that field's unit."""
    found = _RANGE.search(choice)
    lo, hi = float(found.group(1)), float(found.group(2))
    at_lo = parse_faults(_RANGE.sub(f"={lo!r}", choice))
    at_hi = parse_faults(_RANGE.sub(f"={hi!r}", choice))
    for i, (a, b) in enumerate(zip(at_lo, at_hi, strict=True)):
        for name in ("size", "width"):
            if getattr(a, name) != getattr(b, name):
                return at_lo, i, name, getattr(a, name), getattr(b, name)
    raise ValueError(f"the range of {choice!r} changes no size")


def _draw_fault(choice: str, u: float) -> str:
    """A choice's canonical fault set, its size range (if any) at ``u`` in [0, 1) (the set was
    validated at both ends of the range, and a size between them is valid too)."""
    if _RANGE.search(choice) is None:
        return choice
    faults, i, name, lo, hi = _fault_range(choice)
    value = min(lo + (hi - lo) * u, hi)
    drawn = list(faults)
    drawn[i] = drawn[i].model_copy(update={name: value})
    return format_faults(drawn)


_GRID_AXES = (
    "input_speed_rpm",
    "input_torque_nm",
    "n_planets",
    "wear_severity",
    *PROFILE_AXES,
)


class GridSpec(_Frozen):
    """A full-factorial design: every combination of the listed values, ``replicates`` times.

    Attributes
    ----------
    input_speed_rpm : tuple of float
        Input speeds, rpm, each in [1, 1e6] (the bounds of :class:`~cbmsynth.signals.case.Case`).
    input_torque_nm : tuple of float
        Input torques, N m, each in [0, 1e6] (:data:`~cbmsynth.signals.case.MAX_TORQUE_NM`).
    n_planets : tuple of int
        Planet counts, each >= 1.
    wear_severity : tuple of float
        Wear severities, each >= 0 (0 is healthy).
    speed_fluctuation_pct : tuple of float
        Speed fluctuation amplitudes, % of the mean speed, each in [0, 100) (the kind and frequency
        are the spec's ``[profile]``; see
        :class:`~cbmsynth.signals.profile.OperatingProfile`).
    torque_fluctuation_pct : tuple of float
        Blade-passage torque ripple amplitudes, % of the mean torque, each in [0, 100).
    units : int or tuple of int, optional
        Gearbox units crossed with every point: a count ``N`` (units 0..N-1, N >= 1) or a list of
        distinct unit ids (>= 0). None: the nominal design.
    faults : tuple of str, optional
        Local fault sets crossed with every point (text form, ``"none"`` for no local fault;
        distinct). None: no local fault, and ids as before the axis existed.
    replicates : int
        Independent noise seeds per point, >= 1.

    Notes
    -----
    An axis left out takes the single default value of :class:`~cbmsynth.signals.case.Case`
    (of :class:`~cbmsynth.signals.profile.OperatingProfile` for the two profile axes: 0).
    Lists must be non-empty and without duplicates (a duplicate would be the same case twice).
    """

    input_speed_rpm: tuple[_Speed, ...] = (_DEFAULTS.input_speed_rpm,)
    input_torque_nm: tuple[_Torque, ...] = (_DEFAULTS.input_torque_nm,)
    n_planets: tuple[_Planets, ...] = (_DEFAULTS.n_planets,)
    wear_severity: tuple[_NonNeg, ...] = (_DEFAULTS.wear_severity,)
    speed_fluctuation_pct: tuple[_Pct, ...] = (_PROFILE.speed_fluctuation_pct,)
    torque_fluctuation_pct: tuple[_Pct, ...] = (_PROFILE.torque_fluctuation_pct,)
    units: _Count | tuple[_UnitId, ...] | None = None
    faults: tuple[str, ...] | None = None
    replicates: _Count = 1

    @field_validator("faults", mode="before")
    @classmethod
    def _faults_form(cls, value):
        return None if value is None else _fault_sets(value, ranges=False)

    @field_validator("units", mode="before")
    @classmethod
    def _units_form(cls, value):
        if isinstance(value, list | tuple):
            for v in value:  # ids are stored as int64 (a union's own message names no value)
                if isinstance(v, int) and not isinstance(v, bool) and not 0 <= v <= MAX_SEED:
                    raise ValueError(f"a unit id must be in [0, 2**63), got {v}")
            return _distinct(tuple(value))
        if isinstance(value, int) and not isinstance(value, bool) and value < 1:
            raise ValueError("a unit count must be >= 1 (leave units out for the nominal design)")
        if isinstance(value, int) and value > MAX_CASES:  # the ids 0..N-1 are listed
            raise ValueError(f"a unit count must be <= {MAX_CASES} (the cases one catalog holds)")
        return value

    @property
    def unit_ids(self) -> tuple[int, ...] | None:
        """The unit ids of the design (None: the nominal design)."""
        if self.units is None:
            return None
        return tuple(range(self.units)) if isinstance(self.units, int) else self.units

    @field_validator(*_GRID_AXES, mode="before")
    @classmethod
    def _is_list(cls, values):
        return _list(values, "expected a list of values, e.g. [1.0, 2.0]")

    @field_validator(*_GRID_AXES)
    @classmethod
    def _check_values(cls, values):
        return _distinct(values)

    @property
    def n_points(self) -> int:
        """Number of distinct (unit, speed, torque, fluctuations, planets, wear) points."""
        n_units = 1 if self.unit_ids is None else len(self.unit_ids)
        n_faults = 1 if self.faults is None else len(self.faults)
        return n_units * n_faults * int(np.prod([len(getattr(self, a)) for a in _GRID_AXES]))


class RandomSpec(_Frozen):
    """A sampled design: ``n`` points, each ``replicates`` times.

    Attributes
    ----------
    n : int
        Number of sampled points, >= 1.
    method : {"latin_hypercube", "uniform"}
        Latin hypercube (each of ``n`` equal-width bins of every continuous axis holds exactly one
        point) or independent uniform draws.
    input_speed_rpm, input_torque_nm, wear_severity : tuple of (float, float)
        ``[low, high]`` range of each continuous axis (``low == high`` fixes the axis).
    speed_fluctuation_pct, torque_fluctuation_pct : tuple of (float, float)
        ``[low, high]`` ranges of the operating-profile amplitudes, % (in [0, 100); default
        ``[0, 0]``). Sampled like the other continuous axes (stratified for a Latin hypercube),
        from a random stream of their own: the speed, torque, wear and planet draws of a spec do
        not depend on these two ranges.
    n_planets : tuple of int
        Choices, drawn with equal probability.
    units : int, optional
        Each point is one of units 0..units-1 (drawn, stratified for a Latin hypercube, from a
        stream of its own). None: the nominal design.
    faults : tuple of str, optional
        Local fault sets to choose from (each point draws one, stratified, from a stream of its
        own); a choice may give one size as a ``lo..hi`` range, drawn per point. None: no local
        fault.
    healthy_fraction : float
        In [0, 1): this share of the points (``round(n healthy_fraction)`` of them, chosen on a
        stream of their own) is made healthy: no wear, no local fault (a point mass at 0 that a
        continuous wear range never draws). Default 0.
    replicates : int
        Independent noise seeds per point, >= 1.
    """

    n: _Count
    method: Literal["latin_hypercube", "uniform"] = "latin_hypercube"
    input_speed_rpm: tuple[_Speed, _Speed] = (_DEFAULTS.input_speed_rpm,) * 2
    input_torque_nm: tuple[_Torque, _Torque] = (_DEFAULTS.input_torque_nm,) * 2
    wear_severity: tuple[_NonNeg, _NonNeg] = (_DEFAULTS.wear_severity,) * 2
    speed_fluctuation_pct: tuple[_Pct, _Pct] = (_PROFILE.speed_fluctuation_pct,) * 2
    torque_fluctuation_pct: tuple[_Pct, _Pct] = (_PROFILE.torque_fluctuation_pct,) * 2
    n_planets: tuple[_Planets, ...] = (_DEFAULTS.n_planets,)
    units: _Count | None = None
    faults: tuple[str, ...] | None = None
    healthy_fraction: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False, strict=True)] = 0.0
    replicates: _Count = 1

    @field_validator("faults", mode="before")
    @classmethod
    def _faults_form(cls, value):
        return None if value is None else _fault_sets(value, ranges=True)

    @field_validator("units", mode="before")
    @classmethod
    def _unit_count(cls, value):
        if isinstance(value, int) and not isinstance(value, bool) and value < 1:
            raise ValueError("a unit count must be >= 1 (leave units out for the nominal design)")
        return value

    @field_validator(*_CONTINUOUS_AXES, *PROFILE_AXES, mode="before")
    @classmethod
    def _is_pair(cls, values):
        values = _list(values, "expected a [low, high] range")
        if len(values) != 2:
            raise ValueError(f"expected a [low, high] range, got {len(values)} values")
        return values

    @field_validator("n_planets", mode="before")
    @classmethod
    def _is_choices(cls, values):
        return _list(values, "expected a list of choices, e.g. [3, 4]")

    @field_validator(*_CONTINUOUS_AXES, *PROFILE_AXES)
    @classmethod
    def _check_range(cls, values):
        return _range(values)

    @field_validator("n_planets")
    @classmethod
    def _check_choices(cls, values):
        return _distinct(values)

    @model_validator(mode="after")
    def _not_all_fixed(self):
        fixed = all(
            getattr(self, a)[0] == getattr(self, a)[1] for a in (*_CONTINUOUS_AXES, *PROFILE_AXES)
        )
        one_fault = self.faults is None or (
            len(self.faults) == 1 and _RANGE.search(self.faults[0]) is None)
        if (fixed and len(self.n_planets) == 1 and (self.units or 1) == 1 and one_fault
                and self.n > 1):
            raise ValueError(
                "every axis is fixed, so the n points would all be the same case; "
                "widen a range or use [grid]"
            )
        return self


class ProfileSpec(_Frozen):
    """The fixed part of every case's operating profile: the spec's ``[profile]`` table.

    The fields of :class:`~cbmsynth.signals.profile.OperatingProfile` except its two amplitudes,
    ``speed_fluctuation_pct`` and ``torque_fluctuation_pct``, which are sweep axes (``[grid]`` or
    ``[random]``). Every case gets ``OperatingProfile(**profile, speed_fluctuation_pct=...,
    torque_fluctuation_pct=...)`` (:func:`operating_profile`). Defaults: those of
    ``OperatingProfile`` (constant speed and torque with the axes at 0).

    Attributes
    ----------
    speed_fluctuation : {"sine", "random"}
        Kind of speed fluctuation: one sine (``speed_fluctuation_pct`` its peak) or a band-limited
        random multisine (``speed_fluctuation_pct`` its rms, from the case seed).
    speed_fluctuation_hz : float
        Sine: its frequency; random: its bandwidth, Hz, in (0, 1000].
    ramp_to_rpm : float, optional
        Input speed at the end of every record (a linear run-up or run-down from the case's speed).
    torque_mast_pct : float
        Once-per-mast-revolution torque ripple, peak, % of the mean torque, in [0, 100).
    n_blades : int
        Main-rotor blades: the order of the ``torque_fluctuation_pct`` ripple, in [1, 12].
    """

    speed_fluctuation: Literal["sine", "random"] = _PROFILE.speed_fluctuation
    speed_fluctuation_hz: Annotated[
        float, Field(gt=0, le=1000, allow_inf_nan=False, strict=True)
    ] = _PROFILE.speed_fluctuation_hz
    ramp_to_rpm: _Speed | None = _PROFILE.ramp_to_rpm
    torque_mast_pct: _Pct = _PROFILE.torque_mast_pct
    n_blades: Annotated[int, Field(ge=1, le=12, strict=True)] = _PROFILE.n_blades

    @model_validator(mode="before")
    @classmethod
    def _no_axes(cls, data):
        if isinstance(data, Mapping):
            for axis in PROFILE_AXES:
                if axis in data:
                    raise ValueError(
                        f"{axis} is a sweep axis: give it in [grid] (a list) or [random] (a "
                        "[low, high] range), not in [profile]"
                    )
        return data


def operating_profile(profile: ProfileSpec | Mapping, speed_pct, torque_pct) -> OperatingProfile:
    """The :class:`~cbmsynth.signals.profile.OperatingProfile` of one case: the spec's fixed
    ``[profile]`` (a :class:`ProfileSpec` or its ``model_dump``) with the case's two amplitudes.

    Parameters
    ----------
    profile : ProfileSpec or Mapping
        The spec's fixed operating profile.
    speed_pct, torque_pct : float
        The case's speed and torque fluctuation amplitudes, % of the mean.

    Returns
    -------
    OperatingProfile
        The case's profile.

    Raises
    ------
    pydantic.ValidationError
        If the combination is invalid (e.g. a speed profile that reaches 0 rpm).
    """
    fixed = profile.model_dump() if isinstance(profile, ProfileSpec) else dict(profile)
    return OperatingProfile(
        **fixed,
        speed_fluctuation_pct=_f(speed_pct),
        torque_fluctuation_pct=_f(torque_pct),
    )


class SweepSpec(_Frozen):
    """A validated, frozen sweep spec.

    Attributes
    ----------
    name : str
        Catalog name (letters, digits, ``.``, ``_``, ``-``; starts with a letter or digit).
    model : str
        Built-in transmission config name or a TOML path (resolved by the caller).
    seed : int
        Master seed, 0 <= seed < 2**63: random designs and every case's noise seed derive from it.
    signal : SignalSettings
        Sampling and measurement settings shared by every case.
    profile : ProfileSpec
        The fixed part of every case's operating profile (the amplitudes are design axes).
    grid : GridSpec or None
    random : RandomSpec or None
        Exactly one of the two.
    """

    name: Annotated[str, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", max_length=200)]
    model: Annotated[str, Field(min_length=1, strict=True)] = "oh58c"
    # the master seed is stored in the manifest and the seed column (int64): it must fit 63 bits
    seed: Annotated[int, Field(ge=0, le=MAX_SEED, strict=True)] = 0
    signal: SignalSettings = SignalSettings()
    profile: ProfileSpec = ProfileSpec()
    grid: GridSpec | None = None
    random: RandomSpec | None = None

    @model_validator(mode="after")
    def _one_design(self):
        if (self.grid is None) == (self.random is None):
            raise ValueError(
                "give exactly one of [grid] or [random]"
                + (", not both" if self.grid is not None else "")
            )
        design = self.design
        top = max(design.torque_fluctuation_pct)
        if top + self.profile.torque_mast_pct >= 100:
            where = "grid" if self.grid is not None else "random"
            raise ValueError(
                f"{where}.torque_fluctuation_pct {top:g} % + profile.torque_mast_pct "
                f"{self.profile.torque_mast_pct:g} % takes the torque to zero or below"
            )
        if self.n_cases > MAX_CASES:
            raise ValueError(
                f"the design has {self.n_cases:,} cases, more than the {MAX_CASES:,} one catalog "
                "holds (the client writes every case's coordinates before the first batch: 25 to "
                "85 s per million on 2 cores); split it into several sweeps"
            )
        return self

    @property
    def design(self) -> GridSpec | RandomSpec:
        """The ``grid`` or the ``random`` design, whichever is given."""
        return self.grid if self.grid is not None else self.random

    @property
    def n_cases(self) -> int:
        """Number of rows :func:`expand` gives."""
        d = self.design
        return (d.n_points if isinstance(d, GridSpec) else d.n) * d.replicates


def parse_spec(data: Mapping) -> SweepSpec:
    """Validate a spec given as plain data (e.g. a parsed TOML document).

    Parameters
    ----------
    data : mapping
        The spec's keys and values.

    Returns
    -------
    SweepSpec

    Raises
    ------
    InputError
        One line naming the field path (``spec.grid.input_speed_rpm...``) and the value.
    """
    if not isinstance(data, Mapping):
        raise InputError("spec", "expected a table of keys and values", type(data).__name__)
    return parse_model(SweepSpec, dict(data), "spec")


def spec_file(name_or_path: str | Path) -> Path:
    """The file of a sweep spec given as a built-in name or a TOML path.

    A built-in name wins over a file of the same name in the working folder (as for configs).
    A bare word that is neither is a mistyped name, not a path: the error lists the built-ins.

    Parameters
    ----------
    name_or_path : str or Path
        A built-in sweep name (``"default"``) or a spec file.

    Returns
    -------
    Path
        The spec file (the installed package's for a built-in; a path is not checked to exist).

    Raises
    ------
    InputError
        A bare word that is not a built-in name and no file.
    """
    text = str(name_or_path)
    names = builtin.names()
    if text in names:
        return builtin.path(text)
    looks_like_a_path = text.endswith(".toml") or "/" in text or os.sep in text
    if looks_like_a_path or os.path.exists(text):  # os.path.exists: False on any OSError
        return Path(text)
    raise InputError("spec", f"not a built-in sweep ({', '.join(names)}) or a TOML file", text)


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec: a built-in name or a TOML file.

    Parameters
    ----------
    path : str or Path
        A built-in name (:func:`cbmsynth.sweep.builtin.names`) or the TOML file.

    Returns
    -------
    SweepSpec

    Raises
    ------
    InputError
        An unknown name, a missing or unreadable file, malformed TOML, or an invalid spec (one
        line naming the field).
    """
    return parse_spec(read_toml(spec_file(path), "spec"))


# ----------------------------------------------------------------------------------- hashing
def _canonical(obj) -> str:
    """Canonical JSON: sorted keys, no whitespace, floats in shortest round-trip form."""
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True, allow_nan=False
    )


def _sha256(obj) -> str:
    return hashlib.sha256(_canonical(obj).encode()).hexdigest()


class _Template:
    """:func:`_canonical` of dicts that share their keys and their constant values, as one
    ``%``-format: the keys in sorted order, the constants encoded once, a ``%s`` for each
    variable key. ``template.format(values)`` (values already in canonical JSON, in ``variable``
    order) gives the same string as ``_canonical`` of the whole dict, without walking it: the
    expansion hashes four such dicts per case (``tests/sweep/test_spec.py`` checks the equality)."""

    def __init__(self, constants: dict, variable: tuple):
        keys = sorted([*constants, *variable])
        self.order = tuple(variable.index(k) for k in keys if k not in constants)
        parts = [f"{json.encoder.encode_basestring_ascii(k)}:"
                 + ("%s" if k not in constants else _canonical(constants[k]).replace("%", "%%"))
                 for k in keys]
        self.text = "{" + ",".join(parts) + "}"

    def format(self, values) -> str:
        return self.text % tuple(values[i] for i in self.order)


def _json_scalar(v) -> str:
    """Canonical JSON of one finite float, int or str (as :func:`_canonical` writes it)."""
    return json.dumps(v, allow_nan=False) if isinstance(v, str) else repr(v)


def spec_hash(spec: SweepSpec) -> str:
    """Stable sha256 hex digest of the spec's canonical JSON (defaults filled in).

    Parameters
    ----------
    spec : SweepSpec

    Returns
    -------
    str
        64 hex characters; equal specs (however written) give equal hashes.
    """
    return _sha256(spec.model_dump(mode="json"))


def _f(x) -> float:
    # float() normalises ints and numpy scalars; + 0.0 turns -0.0 into 0.0
    return float(x) + 0.0


def _point(speed, torque, planets, wear, speed_pct, torque_pct, unit=None, faults=None) -> dict:
    point = {
        "input_speed_rpm": _f(speed),
        "input_torque_nm": _f(torque),
        "n_planets": int(planets),
        "wear_severity": _f(wear),
        "speed_fluctuation_pct": _f(speed_pct),
        "torque_fluctuation_pct": _f(torque_pct),
    }
    if unit is not None:  # only then: a spec without units keeps the ids it always had
        point["unit"] = int(unit)
    if faults is not None:  # the same for a spec without a faults axis
        point["faults"] = faults
    return point


def _hash_templates(spec: SweepSpec, keys: tuple, model_hash: str, format_version: int) -> dict:
    """The four dicts the expansion hashes for every case, as :class:`_Template`: the point
    (``keys``, the point's own), its operating condition, the case's seed (with the replicate)
    and the case id (with the replicate and the seed)."""
    profile = spec.profile.model_dump(mode="json")
    case = {"kind": "case", "profile": profile, "signal": _signal_json(spec),
            "model_hash": model_hash, "format_version": format_version}
    return {
        "point": _Template({"kind": "point", "profile": profile}, keys),
        "condition": _Template({"kind": "condition", "profile": profile}, CONDITION_COLUMNS),
        "seed": _Template({"kind": "seed", "spec_seed": spec.seed, "profile": profile},
                          keys + ("replicate",)),
        "case": _Template(case, keys + ("replicate", "seed")),
    }


def _digest(text: str) -> bytes:
    return hashlib.sha256(text.encode()).digest()


# ---------------------------------------------------------------------------------- sampling
#: the point axes in the table's sort order (the replicate, within a point, comes last)
_SORT_AXES = ("n_planets", "unit", "input_speed_rpm", "input_torque_nm", "speed_fluctuation_pct",
              "torque_fluctuation_pct", "wear_severity", "faults")
_FLOAT_AXES = ("input_speed_rpm", "input_torque_nm", "wear_severity", *PROFILE_AXES)


class _GridPoints:
    """The points of a grid, in the table's order, computed from their index: the grid is the
    product of its sorted axes (each strictly increasing: the values are distinct) in
    :data:`_SORT_AXES` order, so point ``p``'s values are its mixed-radix digits. Nothing per
    point is held."""

    def __init__(self, grid: GridSpec):
        self.axes = {
            "n_planets": np.sort(np.asarray(grid.n_planets, dtype=np.int64)),
            "unit": None if grid.unit_ids is None else np.sort(np.asarray(grid.unit_ids, np.int64)),
            **{a: np.sort(np.asarray([_f(v) for v in getattr(grid, a)], dtype=np.float64))
               for a in _FLOAT_AXES},
            "faults": None if grid.faults is None else np.asarray(sorted(grid.faults), dtype=object),
        }
        self.shape = tuple(1 if self.axes[a] is None else len(self.axes[a]) for a in _SORT_AXES)
        self.n = int(np.prod(self.shape))

    def take(self, p: np.ndarray) -> dict:
        digits = np.unravel_index(np.asarray(p, dtype=np.int64), self.shape)
        return {a: None if self.axes[a] is None else self.axes[a][d]
                for a, d in zip(_SORT_AXES, digits, strict=True)}

    def values(self, axis: str) -> np.ndarray | None:
        """Every distinct value of an axis (None: the design lacks the axis), sorted."""
        return self.axes[axis]

    def count_above(self, axis: str, limit: float) -> int:
        """How many points have ``axis`` above ``limit``."""
        i = _SORT_AXES.index(axis)
        return int((self.axes[axis] > limit).sum()) * (self.n // self.shape[i])

    def condition_points(self) -> np.ndarray:
        """Each operating condition's first point, ascending (conditions in the order of their
        first case): unit, wear and fault digits 0, the condition's digits in C order."""
        strides = np.cumprod((*self.shape[1:], 1)[::-1])[::-1]  # of the point index, C order
        first = np.zeros(1, dtype=np.int64)
        for axis, n, stride in zip(_SORT_AXES, self.shape, strides, strict=True):
            if axis in CONDITION_COLUMNS:
                first = (first[:, None] + stride * np.arange(n, dtype=np.int64)).ravel()
        return first


class _RandomPoints:
    """The sampled points of a random design, drawn once and held sorted in the table's order as
    arrays: about 70 bytes a point. A drawn fault set is held as its choice and its draw, and
    written out only for the rows asked for."""

    def __init__(self, rnd: RandomSpec, seed: int):
        values = _random_values(rnd, seed)
        self.choices = rnd.faults
        numeric = [values[a] for a in reversed(_SORT_AXES[:-1]) if values[a] is not None]
        order = np.lexsort(numeric)
        rank = np.zeros(rnd.n, dtype=np.int64)
        if rnd.faults is not None:
            # the fault text orders only points that tie on every other axis (a continuous axis
            # rarely does): their texts are written out and ranked, the others keep rank 0
            tied = order[_ties([v[order] for v in numeric])]
            texts = _fault_texts(rnd.faults, values["fault_choice"][tied], values["fault_draw"][tied])
            if len(tied):
                rank[tied] = np.unique(texts, return_inverse=True)[1]
            order = np.lexsort([rank, *numeric])
        self.arrays = {a: None if v is None else v[order] for a, v in values.items()}
        self.n = len(order)
        same = _same_as_previous([k[order] for k in [rank, *numeric]])  # twins are neighbours
        self.duplicate = int(np.flatnonzero(same)[0]) + 1 if same.any() else None

    def take(self, p: np.ndarray) -> dict:
        out = {a: None if v is None else v[p] for a, v in self.arrays.items()
               if a not in ("fault_choice", "fault_draw")}
        out["faults"] = None
        if self.choices is not None:
            out["faults"] = _fault_texts(self.choices, self.arrays["fault_choice"][p],
                                         self.arrays["fault_draw"][p])
        return out

    def values(self, axis: str) -> np.ndarray | None:
        v = self.arrays[axis]  # the numeric axes (the fault sets are drawn: fault_checks)
        return None if v is None else np.unique(v)

    def count_above(self, axis: str, limit: float) -> int:
        return int((self.arrays[axis] > limit).sum())

    def condition_points(self) -> np.ndarray:
        columns = [self.arrays[a] for a in CONDITION_COLUMNS]
        # a stable sort: each run of equal conditions starts with the condition's first point
        order = np.lexsort(columns[::-1])
        first = np.ones(self.n, dtype=bool)
        first[1:] = ~_same_as_previous([c[order] for c in columns])
        return np.sort(order[first])


def _same_as_previous(columns: list[np.ndarray]) -> np.ndarray:
    """Whether each row of sorted columns (each shape (n,)) equals the row before it, rows 1 to
    n - 1, column by column (no (n, d) copy). bool, shape (n - 1,)."""
    same = np.ones(max(len(columns[0]) - 1, 0), dtype=bool)
    for c in columns:
        same &= c[1:] == c[:-1]
    return same


def _ties(columns: list[np.ndarray]) -> np.ndarray:
    """Which rows of sorted columns equal a neighbour. bool, shape (n,)."""
    same = _same_as_previous(columns)
    tie = np.zeros(len(columns[0]), dtype=bool)
    tie[1:] |= same
    tie[:-1] |= same
    return tie


def _fault_texts(choices: tuple[str, ...], choice: np.ndarray, draw: np.ndarray) -> np.ndarray:
    """The fault sets of drawn points: choice ``choice`` (-1: made healthy) at draw ``draw`` of
    its size range. object array of str."""
    return np.asarray([NO_FAULT if k < 0 else _draw_fault(choices[k], u)
                       for k, u in zip(choice.tolist(), draw.tolist(), strict=True)], dtype=object)


def fault_checks(design: GridSpec | RandomSpec) -> tuple[str, ...]:
    """The fault sets that a check of a design against the model must cover.

    Parameters
    ----------
    design : GridSpec or RandomSpec

    Returns
    -------
    tuple of str
        Every set of a grid; each choice of a random design at both ends of its size range (a
        size between two that the model carries is carried too: the limits are a largest crack,
        spall or chip). Empty without a faults axis.
    """
    if design.faults is None:
        return ()
    if isinstance(design, GridSpec):
        return design.faults
    return tuple(dict.fromkeys(_draw_fault(c, u) for c in design.faults for u in (0.0, 1.0)))


def _unit_samples(rng: np.random.Generator, n: int, d: int, method: str) -> np.ndarray:
    """(n, d) samples in [0, 1); Latin hypercube puts exactly one in each of n bins per axis."""
    if method == "uniform":
        return rng.random((n, d))
    u = np.empty((n, d))
    for j in range(d):
        u[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return u


def _random_values(rnd: RandomSpec, seed: int) -> dict:
    """The design's draws, in draw order: the numeric axes of :data:`_SORT_AXES`, and
    ``fault_choice`` (the index of the choice, -1 for a point made healthy) and ``fault_draw``
    (where in its size range, in [0, 1)) for the faults; ``unit`` and the two fault arrays None
    when the design lacks the axis."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5EED]))
    # axes: speed, torque, wear (continuous) and the planet choice (stratified too for LHS, so
    # the choices come out as balanced as n allows)
    u = _unit_samples(rng, rnd.n, 4, rnd.method)
    values = {}
    for j, axis in enumerate(_CONTINUOUS_AXES):
        low, high = getattr(rnd, axis)
        values[axis] = np.minimum(low + (high - low) * u[:, j], high)
    k = len(rnd.n_planets)
    values["n_planets"] = np.asarray(rnd.n_planets, dtype=np.int64)[
        np.minimum((u[:, 3] * k).astype(int), k - 1)]
    # the profile axes from a stream of their own (the draws above are those of every spec
    # written before these axes existed)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5EED, _PROFILE_STREAM]))
    u = _unit_samples(rng, rnd.n, len(PROFILE_AXES), rnd.method)
    for j, axis in enumerate(PROFILE_AXES):
        low, high = getattr(rnd, axis)
        values[axis] = np.minimum(low + (high - low) * u[:, j], high)
    values["unit"] = values["fault_choice"] = values["fault_draw"] = None
    if rnd.units is not None:
        rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5EED, _UNIT_STREAM]))
        u = _unit_samples(rng, rnd.n, 1, rnd.method)[:, 0]
        values["unit"] = np.minimum((u * rnd.units).astype(np.int64), rnd.units - 1)
    if rnd.faults is not None:
        rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5EED, _FAULT_STREAM]))
        u = _unit_samples(rng, rnd.n, 2, rnd.method)
        k = len(rnd.faults)
        values["fault_choice"] = np.minimum((u[:, 0] * k).astype(np.int64), k - 1)
        values["fault_draw"] = u[:, 1]
    if rnd.healthy_fraction > 0:
        rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5EED, _HEALTHY_STREAM]))
        healthy = rng.permutation(rnd.n)[: int(round(rnd.n * rnd.healthy_fraction))]
        values["wear_severity"][healthy] = 0.0
        if rnd.faults is not None:
            values["fault_choice"][healthy] = -1  # no local fault
    for axis in _FLOAT_AXES:
        values[axis] = values[axis] + 0.0  # -0.0 is 0.0, as _f writes it
    return values


# --------------------------------------------------------------------------------- expansion
def _signal_json(spec: SweepSpec) -> dict:
    return spec.signal.model_dump(mode="json")


class CaseTable:
    """The table of a spec's cases (:func:`expand`'s), computed a slice at a time.

    The rows are the points in the table's sort order, each ``replicates`` times: row ``i`` is
    replicate ``i % replicates`` of point ``i // replicates``. A grid's points are computed from
    their index and a random design's are held as sorted arrays, so the table itself holds
    nothing per case: the sweep engine asks for one batch of rows at a time, and a grid of a
    million cases starts with the memory of one of a thousand (a random design holds about 70
    bytes a point).

    Parameters
    ----------
    spec : SweepSpec
    model_hash : str
        Hash of the transmission config / model version; part of every ``case_id``.
    format_version : int
        Catalog format version; part of every ``case_id``.

    Raises
    ------
    InputError
        If ``model_hash`` is empty or ``format_version`` is not a non-negative integer; if the
        design gives one case twice.
    """

    def __init__(self, spec: SweepSpec, model_hash: str, format_version: int):
        if not isinstance(model_hash, str) or not model_hash:
            raise InputError("model_hash", "expected a non-empty string", model_hash)
        if (
            isinstance(format_version, bool)
            or not isinstance(format_version, int | np.integer)
            or format_version < 0
        ):
            raise InputError("format_version", "expected a non-negative integer", format_version)
        design = spec.design
        self.replicates = int(design.replicates)
        if isinstance(design, GridSpec):
            self.points = _GridPoints(design)
        else:
            self.points = _RandomPoints(design, spec.seed)
        self.n_cases = self.points.n * self.replicates
        first = self.points.take(np.zeros(1, dtype=np.int64))
        # the keys of every point of the design (unit and faults only when it has those axes,
        # so a design without them keeps the ids it always had)
        self._keys = tuple(_point_keys(first))
        self._templates = _hash_templates(spec, self._keys, model_hash, int(format_version))
        self._at_condition = [self._keys.index(k) for k in CONDITION_COLUMNS]
        duplicate = getattr(self.points, "duplicate", None)
        if duplicate is not None:  # a design that samples one case twice
            dup = self.frame(np.asarray([duplicate * self.replicates]))["case_id"].iloc[0]
            raise InputError(
                "spec", "the design gives the same case twice; widen a range or lower n", dup
            )

    def __len__(self) -> int:
        return self.n_cases

    def rows(self, start: int, stop: int) -> pd.DataFrame:
        """Rows ``start:stop`` of the table.

        Parameters
        ----------
        start, stop : int
            Row numbers, clipped to the table.

        Returns
        -------
        pandas.DataFrame
            Columns :data:`CASE_COLUMNS`, indexed by row number.
        """
        start, stop = max(0, start), min(stop, self.n_cases)
        return self.frame(np.arange(start, max(start, stop), dtype=np.int64))

    def case_ids(self, start: int, stop: int) -> list[str]:
        """The ``case_id`` of rows ``start:stop``.

        Parameters
        ----------
        start, stop : int
            Row numbers, clipped to the table.

        Returns
        -------
        list of str
        """
        return self.rows(start, stop)["case_id"].tolist()

    @functools.cached_property
    def condition_rows(self) -> np.ndarray:
        """Each operating condition's first row, ascending: conditions are indexed in the order
        of their first case. int64, shape (n_conditions,)."""
        return self.points.condition_points().astype(np.int64) * self.replicates

    def frame(self, rows: np.ndarray, cases: bool = True) -> pd.DataFrame:
        """Any rows of the table.

        Parameters
        ----------
        rows : array_like of int
            Row numbers, shape (k,).
        cases : bool
            False: a point's columns only (no ``case_id``, ``replicate`` or ``seed``: the hashes
            of each case are most of the cost).

        Returns
        -------
        pandas.DataFrame
            Columns :data:`CASE_COLUMNS`, indexed by row number.
        """
        rows = np.asarray(rows, dtype=np.int64)
        p, replicate = np.divmod(rows, self.replicates)
        values = self.points.take(p)
        columns = {k: values[k].tolist() for k in self._keys}
        t = self._templates
        case_ids, seeds, point_ids, condition_ids = [], [], [], []
        last = None
        for i in range(len(rows)):
            if p[i] != last:  # a point's ids, once for its replicates
                last = p[i]
                encoded = [_json_scalar(columns[k][i]) for k in self._keys]
                point_id = _digest(t["point"].format(encoded)).hex()[:_ID_CHARS]
                condition_id = _digest(
                    t["condition"].format([encoded[j] for j in self._at_condition])
                ).hex()[:_ID_CHARS]
            point_ids.append(point_id)
            condition_ids.append(condition_id)
            if not cases:
                continue
            r = str(int(replicate[i]))
            seed = int.from_bytes(_digest(t["seed"].format(encoded + [r]))[:8], "big") >> (
                64 - _SEED_BITS)
            case_ids.append(_digest(t["case"].format(encoded + [r, str(seed)])).hex()[:_ID_CHARS])
            seeds.append(seed)
        n = len(rows)
        data = {
            "case_id": case_ids,
            "unit_id": (np.full(n, NOMINAL_UNIT, np.int64) if values["unit"] is None
                        else values["unit"].astype(np.int64)),
            **{a: values[a].astype(np.float64) for a in CASE_COLUMNS[2:6]},
            "n_planets": values["n_planets"].astype(np.int64),
            "wear_severity": values["wear_severity"].astype(np.float64),
            "faults": [NO_FAULT] * n if values["faults"] is None else values["faults"],
            "replicate": replicate.astype(np.int64),
            "seed": np.asarray(seeds, dtype=np.int64),
            "point_id": point_ids,
            "condition_id": condition_ids,
        }
        if not cases:
            for name in ("case_id", "replicate", "seed"):
                del data[name]
        # object columns of str, as the catalog has always held them (pandas would infer its
        # string dtype)
        df = pd.DataFrame(data).astype({c: object for c in _TEXT_COLUMNS if c in data})
        if n and rows[-1] - rows[0] == n - 1:
            df.index = pd.RangeIndex(int(rows[0]), int(rows[-1]) + 1)
        else:
            df.index = pd.Index(rows)
        return df


_TEXT_COLUMNS = ("case_id", "faults", "point_id", "condition_id")


def _point_keys(values: dict) -> list[str]:
    """The keys of a point's canonical dict (:func:`_point`'s), given one point's values."""
    point = _point(*(None if values[a] is None else values[a][0] for a in (
        "input_speed_rpm", "input_torque_nm", "n_planets", "wear_severity",
        "speed_fluctuation_pct", "torque_fluctuation_pct", "unit", "faults")))
    return list(point)


def expand(spec: SweepSpec, model_hash: str, format_version: int) -> pd.DataFrame:
    """One row per case of the spec, with content-hash ids and derived seeds: the whole
    :class:`CaseTable` at once.

    Parameters
    ----------
    spec : SweepSpec
    model_hash : str
        Hash of the transmission config / model version; part of every ``case_id``.
    format_version : int
        Catalog format version; part of every ``case_id``.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`CASE_COLUMNS`:

        - ``case_id`` (str): sha256 (16 hex chars) of the canonical JSON of the case's
          parameters (speed, torque, planets, wear, the two fluctuation amplitudes, the spec's
          fixed ``[profile]``, replicate, seed, signal settings), the ``model_hash`` and the
          ``format_version``; never of the row position.
        - ``input_speed_rpm``, ``input_torque_nm``, ``speed_fluctuation_pct``,
          ``torque_fluctuation_pct``, ``wear_severity`` (float64), ``n_planets``,
          ``replicate``, ``seed`` (int64).
        - ``seed``: derived from ``spec.seed``, the point (with the fixed profile) and the
          replicate, so a case keeps its seed when the grid grows.
        - ``point_id``: hash of (speed, torque, fluctuations, fixed profile, planets, wear, and the
          unit and fault set when the design has them): the group key of replicates.
        - ``faults`` (str): the case's local fault set in canonical text (``"none"``).
        - ``condition_id``: hash of (speed, torque, fluctuations, fixed profile, planets): the
          operating condition, shared by healthy and worn cases.

        - ``unit_id`` (int64): the gearbox unit, :data:`NOMINAL_UNIT` (-1) for the nominal
          design; part of the ids only when the design has units.

        Rows are sorted by ``n_planets``, ``unit_id``, ``input_speed_rpm``, ``input_torque_nm``,
        ``speed_fluctuation_pct``, ``torque_fluctuation_pct``, ``wear_severity``, ``faults``,
        ``replicate``, so the engine's model-key groups (:data:`model_key_columns`) are
        contiguous and the table does not depend on the order values were listed in. The same
        spec gives the identical table.

    Raises
    ------
    InputError
        As :class:`CaseTable`.
    """
    return CaseTable(spec, model_hash, format_version).rows(0, spec.n_cases)


def case_from_row(row, spec: SweepSpec) -> Case:
    """The :class:`~cbmsynth.signals.case.Case` of one row of :func:`expand`'s table.

    Parameters
    ----------
    row : mapping or pandas.Series or namedtuple
        Gives ``input_speed_rpm``, ``input_torque_nm``, ``n_planets``, ``wear_severity``,
        ``speed_fluctuation_pct``, ``torque_fluctuation_pct`` and ``seed`` (by key or attribute).
    spec : SweepSpec
        Supplies the signal settings and the fixed part of the operating profile.

    Returns
    -------
    Case

    Raises
    ------
    InputError
        A missing field or an invalid value (``case.<field>``).
    """

    def get(name):
        try:
            return row[name]
        except (KeyError, IndexError, TypeError):
            try:
                return getattr(row, name)
            except AttributeError:
                raise InputError(f"case.{name}", "missing from the row") from None

    return _build_case(get, spec.signal, spec.profile)


def case_from_values(row: Mapping, signal: SignalSettings, profile: ProfileSpec | Mapping) -> Case:
    """:func:`case_from_row` from a plain mapping, the signal settings and the fixed profile (a
    :class:`ProfileSpec` or its ``model_dump``): what a worker holds instead of the spec. The same
    row gives the equal case.

    Parameters
    ----------
    row : Mapping
        One row of the case table (speed rpm, torque N m, planets, wear, fluctuations %, seed,
        optionally unit and faults).
    signal : SignalSettings
        The spec's signal settings.
    profile : ProfileSpec or Mapping
        The spec's fixed ``[profile]``.

    Returns
    -------
    Case
        The row's case.

    Raises
    ------
    InputError
        A value missing from the row or invalid, naming ``case.<field>``.
    """

    def get(name):
        try:
            return row[name]
        except KeyError:
            raise InputError(f"case.{name}", "missing from the row") from None

    return _build_case(get, signal, profile)


def _build_case(get, signal: SignalSettings, profile) -> Case:
    """The case of the values ``get(name)``; one-line InputErrors naming ``case.<field>``."""
    speed_pct, torque_pct = (float(get(axis)) for axis in PROFILE_AXES)
    try:
        unit = int(get("unit_id"))
    except InputError:  # a row written before units existed: the nominal design
        unit = NOMINAL_UNIT
    try:
        faults = str(get("faults"))
    except InputError:  # a row written before local faults existed
        faults = NO_FAULT
    try:
        case_profile = operating_profile(profile, speed_pct, torque_pct)
    except ValidationError as err:
        loc, msg, value = validation_message(err)
        raise InputError(f"case.profile.{loc}" if loc else "case.profile", msg, value) from None
    return Case.from_dict(
        {
            "input_speed_rpm": float(get("input_speed_rpm")),
            "input_torque_nm": float(get("input_torque_nm")),
            "n_planets": int(get("n_planets")),
            "wear_severity": float(get("wear_severity")),
            "unit": None if unit == NOMINAL_UNIT else unit,
            "faults": faults,
            "seed": int(get("seed")),
            "profile": case_profile,
            "signal": signal,
        }
    )
