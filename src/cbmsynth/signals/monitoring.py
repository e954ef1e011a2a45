"""Glue between simulated signals and the indicator library: which mesh and shaft to monitor."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..errors import InputError
from ..indicators.indicator_set import (
    FE2_MIN_SNR_DB,
    GearSetup,
    angle_indicators,
    angle_record,
    fe2_reference_from_angle,
    fe2_reference_from_lines,
    fe2_reference_from_spectrum,
    record_regime,
    revolution_grid,
)
from ..indicators.order_tracking import PASSBAND, pulse_times
from ..model.build import Model
from ..solve.kinematics import kinematics
from .synthesis import STANDARD_GRAVITY
from .tachometer import Tachometer


def gear_setup(model: Model, speed_rpm: float, fs_hz: float, mesh: str | None = None,
               tachometer=None, side: str = "pinion") -> GearSetup:
    """The monitored mesh (default: the config's first mesh load, the spiral bevel) and the shaft
    of its ``side`` (``"pinion"``, default, or ``"gear"``: the TSA synchronous with that gear's
    shaft, where that gear's tooth faults stand out); FE2 bands at the mesh harmonics the forcing
    excites below Nyquist. ``tachometer``: the
    :class:`~cbmsynth.signals.tachometer.Tachometer` the record is order-tracked from (its shaft
    and pulses per revolution), None for ideal pulses of the monitored shaft.

    Parameters
    ----------
    model : Model
        The assembled model.
    speed_rpm : float
        Input speed, rpm.
    fs_hz : float
        Sampling rate, Hz.
    mesh : str, optional
        Name of the monitored mesh.
    tachometer : Tachometer, optional
        The record's tachometer.
    side : {"pinion", "gear"}
        Whose shaft the TSA is synchronous with.

    Returns
    -------
    GearSetup
        Mesh frequency (Hz), FE2 harmonics, shaft speed (Hz), teeth and the tracking ratio.

    Raises
    ------
    InputError
        Without a gear mesh to monitor, with another ``side``, a sampling rate too low for the
        mesh frequency, a tachometer shaft not in the model, or a bad ``speed_rpm``.
    """
    loads = model.config.forcing
    name = mesh or (loads[0].mesh if loads else next(iter(model.meshes), None))
    if name is None or name not in model.meshes:
        raise InputError("mesh", "no gear mesh to monitor", name)
    if side not in ("pinion", "gear"):
        raise InputError("side", "'pinion' or 'gear'", side)
    kin = kinematics(model, speed_rpm)
    element = model.meshes[name]
    member = 0 if side == "pinion" else 1
    shaft = element.nodes[member].split(":")[0]
    f_mesh = kin.mesh_frequencies_hz[name]
    n_forced = next((len(f.normal_a) for f in loads if f.mesh == name), 5)
    n_harm = int(min(n_forced, np.ceil(fs_hz / 2 / f_mesh) - 1))
    if n_harm < 1:
        raise InputError("fs_hz", "too low to see the mesh frequency", fs_hz)
    shaft_hz = kin.shaft_speeds_hz[shaft]
    # The TSA's top order. The pinion's: the record's Nyquist frequency (a crack's impulse at A
    # excites modes at 0.41-0.5 fs: FM4 of a 2 mm pinion crack 10.0 there, 5.7 without that band).
    # The gear's: the top of the resampler's accurate band, PASSBAND fs. Its 1 s TSA averages
    # only ~23 revolutions (the pinion's ~88), too few to suppress the planetary harmonics that
    # the transition band (0.41-0.5 fs) attenuates by a frequency-dependent amount and images
    # (healthy gear-side FM4 of A 2.0-2.1 at 4,950 and 6,000 rpm; 3.0 within the band, where a
    # 3 mm gear crack still reads 7.9, 12.2 with the full band).
    max_order = (0.5 if side == "pinion" else PASSBAND) * fs_hz / shaft_hz
    others = tuple(
        float(h * f / shaft_hz)
        for other, f in kin.mesh_frequencies_hz.items() if other != name and f > 0
        for h in range(1, int(max_order * shaft_hz / f) + 1)
    )
    if tachometer is None:
        return GearSetup(f_mesh, n_harm, shaft_hz, element.teeth[member], max_order=max_order,
                         other_orders=others)
    ratios = model.spin_ratios
    if not ratios.get(tachometer.shaft):
        raise InputError("tachometer.shaft", "not a shaft of the model", tachometer.shaft)
    return GearSetup(
        f_mesh,
        n_harm,
        shaft_hz,
        element.teeth[member],
        tach_ratio=abs(ratios[shaft] / ratios[tachometer.shaft]),
        pulses_per_rev=tachometer.pulses_per_rev,
        max_order=max_order,
        other_orders=others,
    )


#: whole revolutions of the gear's shaft a record needs for the gear-synchronous TSA
MIN_GEAR_REVS = 2


def gear_side_record(model: Model, case, x, tachometer, pulses):
    """``(y_gear, setup_gear, regime)``: a record (..., n_time) at uniform angle of the monitored mesh's
    gear shaft, for the ``gear_`` indicators; None when the record holds fewer than
    ``MIN_GEAR_REVS`` of its revolutions (a short record of the slow shaft: those indicators are
    NaN). ``case``: a :class:`~cbmsynth.signals.case.Case` or a signal file's attributes.

    Parameters
    ----------
    model : Model
        The assembled model.
    case : Case or dict
        The case, or a signal file's attributes (``input_speed_rpm``, ``fs_hz``).
    x : array_like, shape (..., n_time)
        The record.
    tachometer : Tachometer or None
        The record's tachometer (None: ideal pulses).
    pulses : ndarray or None
        The tachometer's pulse times, s.

    Returns
    -------
    tuple of (ndarray, GearSetup, tuple or None) or None
        The record at uniform angle of the gear's shaft, (..., R, P), its setup and its
        revolutions' regime (:func:`~cbmsynth.indicators.indicator_set.record_regime`: None for
        ideal pulses); None when it holds too few revolutions.
    """
    get = case.get if isinstance(case, dict) else (lambda k: getattr(case, k, None))
    speed = float(get("input_speed_rpm"))
    if isinstance(case, dict):
        fs, n = float(case["fs_hz"]), np.shape(x)[-1]
    else:
        fs, n = case.signal.fs_hz, case.signal.n_samples
    side = gear_setup(model, speed, fs, tachometer=tachometer, side="gear")
    if side.shaft_hz * n / fs < MIN_GEAR_REVS + 1:
        return None
    try:
        y = angle_record(x, fs, side, pulses)
    except InputError:  # the tachometer's pulses span too few of the gear's revolutions
        return None
    return y, side, record_regime(np.shape(x)[-1], fs, side, pulses, y.shape[-2])


def record_tachometer(ds: xr.Dataset):
    """The first tachometer of a signal file as (Tachometer, pulse times s), or (None, None).

    Parameters
    ----------
    ds : xarray.Dataset
        A signal file (:func:`~cbmsynth.signals.io.read_signals`).

    Returns
    -------
    tachometer : Tachometer or None
        Its name, shaft and pulses per revolution.
    pulses : ndarray or None
        Pulse times from the waveform, s.
    """
    if "tachometer" not in ds or ds.sizes.get("tacho", 0) == 0:
        return None, None
    tach = Tachometer(
        name=str(ds.tacho.values[0]),
        shaft=str(ds.tacho_shaft.values[0]),
        pulses_per_rev=int(ds.pulses_per_rev.values[0]),
    )
    wave = ds.tachometer.values[0].astype(float)
    return tach, pulse_times(wave, float(ds.attrs["fs_hz"]), pulses_per_rev=tach.pulses_per_rev)


def dataset_indicators(model: Model, ds: xr.Dataset, reference: xr.Dataset | None = None) -> dict:
    """Indicators per channel of a signal file (as written by ``cbmsynth simulate``).

    Parameters
    ----------
    model : Model
        The model the file was simulated with.
    ds : xarray.Dataset
        The signal file.
    reference : xarray.Dataset, optional
        A healthy record at the same operating condition, sampling and channels: the FE2
        reference (without it the FE2 indicators are None).

    Returns
    -------
    dict
        ``setup`` (mesh and shaft frequencies, Hz; teeth; FE2 harmonics; the order tracking) and
        ``channels``: per channel name, each indicator's value (None for NaN).

    Raises
    ------
    InputError
        If ``reference`` differs in sampling rate, length, channels or operating condition, or
        the mesh cannot be monitored (:func:`gear_setup`).
    """
    fs = float(ds.attrs["fs_hz"])
    tach, pulses = record_tachometer(ds)
    setup = gear_setup(model, float(ds.attrs["input_speed_rpm"]), fs, tachometer=tach)
    x = ds.acceleration.values.astype(float)
    y = angle_record(x, fs, setup, pulses)
    ref = None
    if reference is not None:
        if reference.sizes["time"] != ds.sizes["time"] or float(reference.attrs["fs_hz"]) != fs:
            raise InputError("reference", "must have the same sampling rate and length")
        if list(reference.channel.values) != list(ds.channel.values):
            raise InputError("reference", "must have the same channels")
        for key in ("input_speed_rpm", "input_torque_nm", "n_planets"):
            if reference.attrs.get(key) != ds.attrs.get(key):
                raise InputError(
                    "reference",
                    f"is at another operating condition ({key} "
                    f"{reference.attrs.get(key)} vs {ds.attrs.get(key)})",
                )
        ref_tach, ref_pulses = record_tachometer(reference)
        ref_setup = gear_setup(model, float(reference.attrs["input_speed_rpm"]), fs,
                               tachometer=ref_tach)
        y_ref = angle_record(reference.acceleration.values.astype(float), fs, ref_setup,
                             ref_pulses, n_points_per_rev=y.shape[-1])
        n_revs = min(y_ref.shape[-2], y.shape[-2])
        ref = fe2_reference_from_angle(y_ref[..., :n_revs, :], setup)
    regime = record_regime(x.shape[-1], fs, setup, pulses, y.shape[-2])
    values = angle_indicators(x, y, setup, ref, regime,
                              gear=gear_side_record(model, ds.attrs, x, tach, pulses))
    channels = [str(c) for c in ds.channel.values]
    return {
        "setup": {
            "mesh_hz": setup.mesh_hz,
            "shaft_hz": setup.shaft_hz,
            "n_teeth": setup.n_teeth,
            "fe2_harmonics": setup.n_harmonics,
            "order_tracking": (
                f"tachometer {tach.name} on shaft {tach.shaft}" if tach is not None
                else "ideal pulses at the nominal speed (no tachometer in the file)"
            ),
        },
        "channels": {
            c: {k: (None if np.isnan(v[i]) else float(v[i])) for k, v in values.items()}
            for i, c in enumerate(channels)
        },
    }


#: angles per revolution at which a varying case's line envelopes are sampled for its FE2
#: reference: far above the envelopes' bandwidth (a few cycles per record) plus the band offsets
ENVELOPE_POINTS_PER_REV = 4


def steady_fe2_reference(signature, case, setup: GearSetup, n_revs: int, points_per_rev: int):
    """FE2 reference of a constant case, in closed form from its condition's steady-state
    signature (orders of the input shaft, frequencies, complex line amplitudes (lines, ch) in
    m/s^2: ``sweep.worker.reference``), for an angle record of ``n_revs`` revolutions of
    ``points_per_rev`` points, in the case's units.

    Parameters
    ----------
    signature : tuple
        ``(orders, freqs_hz, lines)``: line orders of the input shaft, frequencies (Hz) and
        complex amplitudes ``(n_lines, n_channels)``, m/s^2.
    case : Case
        The case (its speed and units).
    setup : GearSetup
        The monitored mesh and shaft.
    n_revs : int
        Revolutions of the angle record.
    points_per_rev : int
        Points per revolution.

    Returns
    -------
    FE2Reference
        The reduced reference for the FE2 indicator
        (:mod:`cbmsynth.indicators.indicator_set`), in the case's units.
    """
    orders, _, lines = signature
    scale = STANDARD_GRAVITY if case.signal.units == "g" else 1.0
    shaft_order = setup.shaft_hz / (case.input_speed_rpm / 60.0)  # monitored / input speed
    return fe2_reference_from_lines(orders / shaft_order, lines.T / scale, n_revs,
                                    points_per_rev, setup)


def healthy_fe2_reference(sim, case, setup: GearSetup, pulse_times, n_revs: int,
                          points_per_rev: int, times=None):
    """FE2 reference of a case with a varying speed or torque: the order spectrum of its noise-free
    healthy twin (same profile and seed, so the same speed history and tachometer), order-tracked
    like the case over ``n_revs`` revolutions, in the case's units. (A constant case's reference
    comes in closed form from its lines: :func:`steady_fe2_reference`.) Like every FE2
    reference the catalog computes it is the model's own: an oracle no monitoring system has.

    In closed form from the lines' envelopes, without synthesising or resampling the twin: in the
    angle domain line ``l`` is ``Re B_l(theta) exp(2 pi i o_l theta)`` (``o_l`` an order of the
    monitored shaft, ``B_l`` slowly varying), so its Hann spectrum at bin ``c_l + d``, ``c_l`` the
    bin nearest ``o_l R``, is ``(2 / M) |sum_m w_m B_l(theta_m) exp(2 pi i (o_l R - c_l - d) m /
    M)|``, one FFT of the windowed envelope sampled at ``M = ENVELOPE_POINTS_PER_REV R`` uniform
    angles ``theta_m``, the envelope taken with the line's own phase relative to its bin,
    ``rho_l phi(t_m) - 2 pi c_l m / M`` (the fractional-bin ramp of lines at other shafts' orders,
    the line's phase at the first pulse, and the pulses' tracking error). Lines closer than
    ``M / 2`` bins share bins, and their complex spectra add: the planetary stage's carrier orders
    beside every pinion order, a gearbox unit's hunting-tooth comb. Exact while the envelope and
    the offsets stay below ``M / 2`` cycles per record; farther lines and the negative-frequency
    images are left out (their Hann leakage is below 1e-9). It equals the synthesised, resampled
    twin (:func:`twin_fe2_reference`) to ~2e-6 of each channel's largest band line on every
    channel, with the planetary stage and on gearbox units.
    ``times``: :func:`~cbmsynth.indicators.indicator_set.revolution_grid` at ``ENVELOPE_POINTS_PER_REV``
    per revolution, if the caller has it.

    Parameters
    ----------
    sim : Simulator
        The simulator of the case's model.
    case : Case
        The case.
    setup : GearSetup
        The monitored mesh and shaft.
    pulse_times : ndarray or None
        The case's tachometer pulse times, s.
    n_revs : int
        Revolutions of the angle record.
    points_per_rev : int
        Points per revolution.
    times : ndarray, optional
        The revolution grid (above), s.

    Returns
    -------
    FE2Reference
        The reduced reference for the FE2 indicator
        (:mod:`cbmsynth.indicators.indicator_set`), in the case's units.
    """
    healthy = case.healthy()
    if times is None:
        times = revolution_grid(case.signal.n_samples, case.signal.fs_hz, setup, pulse_times,
                                n_revs, ENVELOPE_POINTS_PER_REV)
    orders, env = sim.line_amplitudes(healthy, times)  # (M, ch, lines), m/s^2
    if case.signal.units == "g":
        env = env / STANDARD_GRAVITY
    shaft_order = setup.shaft_hz / (case.input_speed_rpm / 60.0)
    o = orders / shaft_order
    m = times.size
    centre = np.rint(o * n_revs).astype(int)
    # each line's phase at the grid's angles, relative to its bin's: rho phi(t_m) - 2 pi c m / M
    # (the fractional-bin ramp of lines at other shafts' orders, each line's phase at the first
    # pulse, which matters where lines share bins, and the tracking error of the pulses' angle)
    phi = case.speed_history().angle(times)
    rel = np.outer(phi, orders) - 2 * np.pi * np.outer(np.arange(m) / m, centre)
    env = env * np.exp(1j * rel)[:, None, :]
    hann = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(m) / m)
    spec = np.fft.fft(hann[:, None, None] * env, axis=0) * (2.0 / m)  # offset d at index d % m
    n_bins = n_revs * points_per_rev // 2 + 1
    offsets = np.arange(-(m // 2) + 1, m // 2)
    k = centre[None, :] + offsets[:, None]  # (offsets, lines): the bin each offset lands on
    ok = (k >= 0) & (k < n_bins) & (o < points_per_rev / 2)[None, :]
    # the lines' complex spectra superpose (lines closer than M / 2 bins share bins: the
    # planetary stage's carrier orders beside every pinion order, a unit's hunting-tooth comb)
    vals = spec[offsets % m].transpose(1, 0, 2)[:, ok]  # (ch, kept)
    amp = np.empty(env.shape[1:2] + (n_bins,))
    for c in range(amp.shape[0]):
        amp[c] = np.abs(np.bincount(k[ok], vals[c].real, n_bins)
                        + 1j * np.bincount(k[ok], vals[c].imag, n_bins))
    return fe2_reference_from_spectrum(amp, setup, n_revs, points_per_rev)


def twin_fe2_reference(sim, case, setup: GearSetup, pulse_times, n_revs: int,
                       points_per_rev: int):
    """FE2 reference of a case from its synthesised noise-free healthy twin (same unit, profile and
    seed), order-tracked with the case's own pulses: the general route, for a gearbox unit's lines
    at orders of every shaft (hunting-tooth orders, where :func:`healthy_fe2_reference`'s closed
    form needs integer orders of the monitored shaft). An oracle like every catalog reference.

    Parameters
    ----------
    sim : Simulator
        The simulator of the case's model.
    case : Case
        The case.
    setup : GearSetup
        The monitored mesh and shaft.
    pulse_times : ndarray or None
        The case's tachometer pulse times, s.
    n_revs : int
        Revolutions of the angle record.
    points_per_rev : int
        Points per revolution.

    Returns
    -------
    FE2Reference
        The reduced reference for the FE2 indicator
        (:mod:`cbmsynth.indicators.indicator_set`), in the case's units.
    """
    healthy = case.healthy()
    x, _ = sim.clean(healthy)
    if case.signal.units == "g":
        x = x / STANDARD_GRAVITY
    y = angle_record(x, case.signal.fs_hz, setup, pulse_times, n_revs=n_revs,
                     n_points_per_rev=points_per_rev)
    return fe2_reference_from_angle(y, setup)


def baseline_seed(condition_id: str, unit_id: int, spec_seed: int = 0) -> int:
    """The noise seed of the healthy baseline record of a condition and unit: one earlier
    measurement shared by every case of that gearbox at that condition.

    Parameters
    ----------
    condition_id : str
        The operating condition's id.
    unit_id : int
        The gearbox unit.
    spec_seed : int, default 0
        The sweep spec's seed.

    Returns
    -------
    int
        A seed in [0, 2**63), from SHA-256 of the three.
    """
    import hashlib

    digest = hashlib.sha256(f"baseline:{spec_seed}:{condition_id}:{unit_id}".encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def baseline_fe2_reference(sim, case, setup: GearSetup, n_revs: int, points_per_rev: int,
                           seed: int):
    """FE2 reference from a *recorded* healthy baseline: the case's healthy twin (same unit,
    condition and profile settings) measured with its own noise, floor, speed fluctuation and
    tachometer (``seed``), order-tracked from its own tachometer like the case: what a HUMS holds
    (an earlier measurement of the same gearbox), not the model's noise-free spectrum. Its
    measurement noise enters FE2 as it would in service.

    Parameters
    ----------
    sim : Simulator
        The simulator of the case's model.
    case : Case
        The case.
    setup : GearSetup
        The monitored mesh and shaft.
    n_revs : int
        Revolutions of the angle record.
    points_per_rev : int
        Points per revolution.
    seed : int
        The baseline's seed (:func:`baseline_seed`).

    Returns
    -------
    FE2Reference
        The reduced reference for the FE2 indicator
        (:mod:`cbmsynth.indicators.indicator_set`), in the case's units.
    """
    base = case.healthy().model_copy(update={"seed": int(seed)})
    x, _ = sim.accelerations(base)
    _, edges = sim.tachometers(base)
    pulses = edges[0] if edges else None
    y = angle_record(x.astype(float), case.signal.fs_hz, setup, pulses, n_revs=n_revs,
                     n_points_per_rev=points_per_rev)
    return fe2_reference_from_angle(y, setup, FE2_MIN_SNR_DB)

