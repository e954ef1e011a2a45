"""The per-case condition-indicator set that the catalog stores for every channel.

Pure functions over arrays: signals ``(..., n_time)`` (leading axes = cases, channels) in, one array
``(...)`` per indicator out. Which shaft and mesh the gear indicators refer to is the caller's input
(the monitored mesh's pinion shaft, from the case's kinematics).

Everything that depends on the shaft angle is computed in the angle (order) domain from the
tachometer, as a HUMS does: the record is resampled at uniform angle of the monitored shaft by
computed order tracking (:mod:`.order_tracking`: tachometer pulse times, band-limited resampling),
the TSA is the mean over its revolutions, and FE2 compares order spectra (Hann, resolution 1/R
order), so mesh harmonics sit on bins whatever the speed and its variation. A record without a
tachometer is tracked from ideal once-per-revolution pulses of the monitored shaft at its nominal
speed, starting at t = 0 (valid only for a constant speed).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import gear, statistics, tsa
from .fe2 import DEFAULT_REL_FLOOR, fe2_spectrum, line_amplitude_spectrum
from .order_tracking import (
    TAPER_MAIN_LOBE,
    angle_domain,
    order_spectrum,
    regime_synchronous_average,
    revolution_regime,
    revolution_times,
    synchronous_average,
    without_lines,
)

#: FE2 band half-width about each mesh harmonic, in orders of the monitored shaft: 5 Hz at its
#: 101 Hz (6,060 rpm), wider than the Hann main lobe (+-1 bin = 1/R order), narrower than the
#: closest sideband spacing (shaft B, 0.27 order)
FE2_HALF_WIDTH_ORDERS = 0.05
#: bins of a band whose reference is this far below the band's peak are excluded from FE2 (-20 dB):
#: FE2 compares the shape of each mesh harmonic's peak, and its ``100 (d / r)^2`` weighting lets
#: the measurement noise at weak bins dominate the band maximum. At constant speed the kept bins
#: are the line's Hann main lobe (-6 dB), unchanged; with a varying speed the reference's weak
#: modulation sidebands (-20 to -60 dB) are left out: with them, +-0.5 % / 2 Hz jitter at 0.02 g
#: noise raised the healthy fe2_max 50x at A (0.04 against 8e-4), from noise alone
FE2_BAND_REL_FLOOR = 0.1
#: a measured reference's band is kept only where its peak stands this far above the reference's
#: own noise around it (:func:`fe2_reference_from_angle`), dB
FE2_MIN_SNR_DB = 20.0


@dataclass(frozen=True)
class GearSetup:
    """What the spectral and gear indicators need: the monitored mesh, its pinion shaft, and how the
    tachometer relates to that shaft.

    Attributes
    ----------
    mesh_hz : float
        Mesh frequency at the nominal speed, Hz.
    n_harmonics : int
        Mesh harmonics summarised by FE2 bands.
    shaft_hz : float
        Nominal speed of the shaft the TSA is synchronised to, Hz.
    n_teeth : int
        Teeth of the gear on that shaft (the mesh order of the TSA).
    tach_ratio : float
        Revolutions of the monitored shaft per tachometer-shaft revolution.
    pulses_per_rev : int
        Tachometer pulses per tachometer-shaft revolution.
    max_order : float or None
        The TSA indicators' top order of the monitored shaft (the record's Nyquist frequency on
        the pinion side, the resampler's accurate band ``PASSBAND fs`` on the gear side:
        :func:`~cbmsynth.signals.monitoring.gear_setup`). None: every order of the TSA.
    other_orders : tuple of float
        Orders of the monitored shaft at which the other meshes' harmonics fall (below
        ``max_order``): those within the tapered average's main lobe of an integer order pass
        into the TSA, and :func:`gear_set_tsa` removes them (:func:`near_synchronous_orders`).
    """

    mesh_hz: float  # mesh frequency at the nominal speed, Hz
    n_harmonics: int  # mesh harmonics summarised by FE2 bands
    shaft_hz: float  # nominal speed of the shaft the TSA is synchronised to, Hz
    n_teeth: int  # teeth of the gear on that shaft
    tach_ratio: float = 1.0  # revolutions of the monitored shaft per tachometer-shaft revolution
    pulses_per_rev: int = 1  # tachometer pulses per tachometer-shaft revolution
    max_order: float | None = None  # the TSA indicators' top order of the shaft
    other_orders: tuple = ()  # orders of the other meshes' harmonics


def indicator_names(n_harmonics: int) -> list[str]:
    """Names of the indicators of one channel, in the catalog's column order.

    Parameters
    ----------
    n_harmonics : int
        Mesh harmonics with an FE2 band (``fe2_h1`` .. ``fe2_h<n>``).

    Returns
    -------
    list of str
        Statistics, FE2, TSA gear indicators and the gear-shaft ``gear_`` indicators.
    """
    return (
        ["rms", "peak", "crest_factor", "kurtosis", "fe2_max"]
        + [f"fe2_h{k}" for k in range(1, n_harmonics + 1)]
        + ["fe2_oracle_max"]
        + ["fm0", "fm4", "na4", "m6a", "m8a", "energy_ratio", "sideband_energy_ratio"]
        + [f"gear_{k}" for k in GEAR_SIDE]
    )


#: the TSA indicators also computed synchronous with the monitored mesh's gear shaft (``gear_``):
#: a gear tooth fault is averaged out of the pinion-synchronous TSA
GEAR_SIDE = ("fm4", "na4", "sideband_energy_ratio")


def statistics_set(x) -> dict[str, np.ndarray]:
    """The statistical indicators of records (:func:`~cbmsynth.indicators.statistics.summary`).

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Records.

    Returns
    -------
    dict of str to ndarray
        ``rms``, ``peak``, ``crest_factor``, ``kurtosis``, each shape ``(...)``.
    """
    return statistics.summary(x)


def nominal_pulses(n: int, fs: float, shaft_hz: float) -> np.ndarray:
    """Ideal once-per-revolution pulse times (s) of a shaft at constant ``shaft_hz`` from t = 0,
    within a record of ``n`` samples (for records without a tachometer).

    Parameters
    ----------
    n : int
        Samples of the record.
    fs : float
        Sampling rate, Hz.
    shaft_hz : float
        Shaft speed, Hz (revolutions per second).

    Returns
    -------
    ndarray, shape (n_pulses,)
        Pulse times ``k / shaft_hz``, s, up to the record's last sample.
    """
    return np.arange(int(np.floor((n - 1) / fs * shaft_hz)) + 1) / shaft_hz


def tracking(n: int, fs: float, setup: GearSetup, pulse_times=None):
    """(pulse times s, pulses per revolution, monitored revolutions per tach revolution) that a
    record of ``n`` samples is order-tracked from: the tachometer's, or ideal once-per-revolution
    pulses of the monitored shaft at its nominal speed when ``pulse_times`` is None.

    Parameters
    ----------
    n : int
        Samples of the record.
    fs : float
        Sampling rate, Hz.
    setup : GearSetup
        The monitored shaft and the tachometer's relation to it.
    pulse_times : array_like, optional
        The tachometer's pulse times, s.

    Returns
    -------
    pulse_times : ndarray
        Pulse times, s.
    pulses_per_rev : int
        Pulses per tachometer-shaft revolution.
    ratio : float
        Monitored-shaft revolutions per tachometer-shaft revolution.
    """
    if pulse_times is None:
        return nominal_pulses(n, fs, setup.shaft_hz), 1, 1.0
    return pulse_times, setup.pulses_per_rev, setup.tach_ratio


def revolution_grid(n: int, fs: float, setup: GearSetup, pulse_times, n_revs: int,
                    points: int) -> np.ndarray:
    """Times (s) of ``points`` uniform angles per averaged revolution (:func:`revolution_times`)
    of a record tracked as :func:`angle_record` tracks it.

    Parameters
    ----------
    n : int
        Samples of the record.
    fs : float
        Sampling rate, Hz.
    setup : GearSetup
        The monitored shaft.
    pulse_times : array_like or None
        The tachometer's pulse times, s (None: ideal pulses at the nominal speed).
    n_revs : int
        Averaged revolutions.
    points : int
        Angles per revolution.

    Returns
    -------
    ndarray, shape (n_revs * points,)
        Times of the angles, s.
    """
    pulses, ppr, ratio = tracking(n, fs, setup, pulse_times)
    return revolution_times(pulses, fs, n, ppr, ratio, n_revs, points)


def angle_record(x, fs: float, setup: GearSetup, pulse_times=None, n_revs=None,
                 n_points_per_rev=None) -> np.ndarray:
    """The record at uniform angle of the monitored shaft, (..., R, P), from the tachometer's
    ``pulse_times`` (s), or ideal pulses at the nominal speed when None.

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Records.
    fs : float
        Sampling rate, Hz.
    setup : GearSetup
        The monitored shaft and the tachometer's relation to it.
    pulse_times : array_like, optional
        The tachometer's pulse times, s.
    n_revs : int, optional
        Revolutions to keep (default all complete ones).
    n_points_per_rev : int, optional
        Angular samples per revolution (default :func:`points_per_rev`).

    Returns
    -------
    ndarray, shape (..., R, P)
        The records at uniform angle: R revolutions of P points.

    Raises
    ------
    InputError
        Bad or non-finite input, fewer than 2 pulses, no usable revolution, ``n_revs`` larger
        than available (:func:`~cbmsynth.indicators.order_tracking.angle_domain`).
    """
    x = np.asarray(x, float)
    pulses, ppr, ratio = tracking(x.shape[-1], fs, setup, pulse_times)
    if n_points_per_rev is None:
        n_points_per_rev = points_per_rev(pulses, fs, ppr, ratio)
    return angle_domain(x, fs, pulses, ppr, ratio, n_points_per_rev, n_revs)


#: the angular grid's points per revolution are a multiple of this (an even TSA length whose DFT
#: is fast), at least the samples per revolution: no angular decimation
POINTS_QUANTUM = 32


def points_per_rev(pulse_times, fs: float, pulses_per_rev: int = 1, ratio: float = 1.0) -> int:
    """Angular samples per revolution of the monitored shaft: the samples per revolution at the
    mean speed of the record (the slowest of several), rounded up to a multiple of
    ``POINTS_QUANTUM``. (A power of two, the other habit, would cost up to 2x the resampling work
    below 6,000 rpm for nothing: every TSA length is a fast FFT size here.)

    Parameters
    ----------
    pulse_times : array_like, shape (n_pulses,) or (..., n_pulses)
        Tachometer pulse times, s (NaN-padded rows for several records).
    fs : float
        Sampling rate, Hz.
    pulses_per_rev : int
        Pulses per tachometer-shaft revolution.
    ratio : float
        Monitored-shaft revolutions per tachometer-shaft revolution.

    Returns
    -------
    int
        Points per revolution, a multiple of ``POINTS_QUANTUM``.
    """
    t = np.asarray(pulse_times, float).reshape(-1, np.shape(pulse_times)[-1])
    first = t[:, 0]
    count = np.sum(np.isfinite(t), axis=-1)
    last = np.array([row[k - 1] for row, k in zip(t, count, strict=True)])
    spr = np.max(fs * (last - first) * ratio ** -1 / ((count - 1) / pulses_per_rev))
    return int(POINTS_QUANTUM * np.ceil(spr / POINTS_QUANTUM - 1e-9))


@dataclass(frozen=True)
class FE2Reference:
    """A healthy reference reduced to what FE2 needs: its order spectrum (``n_revs`` revolutions of
    ``points_per_rev`` points) at the bins of the mesh-harmonic bands, and the floor below which bins
    are excluded (``DEFAULT_REL_FLOOR`` times the maximum of its full spectrum, as
    :func:`fe2_spectrum`).

    Attributes
    ----------
    bins : ndarray of int, shape (n_sel,)
        Indices into the order spectrum.
    band : ndarray of int, shape (n_sel,)
        Index of each bin's band (mesh harmonic k + 1).
    amplitude : ndarray, shape (..., n_sel)
        The reference's order-spectrum amplitude at those bins (0 where excluded).
    floor : ndarray, shape (...)
        Amplitude below which reference bins are excluded.
    n_bands : int
        Number of mesh-harmonic bands.
    n_revs : int
        Revolutions R of the reference.
    points_per_rev : int
        Points P per revolution.
    """

    bins: np.ndarray  # (n_sel,) indices into the order spectrum
    band: np.ndarray  # (n_sel,) index of each bin's band
    amplitude: np.ndarray  # (..., n_sel)
    floor: np.ndarray  # (...,)
    n_bands: int
    n_revs: int
    points_per_rev: int


def _band_bins(setup: GearSetup, n_revs: int, points_per_rev: int):
    orders = np.arange(n_revs * points_per_rev // 2 + 1) / n_revs
    centers = setup.n_teeth * np.arange(1, setup.n_harmonics + 1)
    in_band = np.abs(orders[None, :] - centers[:, None]) <= FE2_HALF_WIDTH_ORDERS * (1 + 1e-12)
    band, bins = np.nonzero(in_band)
    return band, bins


def fe2_reference_from_spectrum(amp, setup: GearSetup, n_revs: int, points_per_rev: int
                                ) -> FE2Reference:
    """Reduce a healthy reference's order spectrum (..., R P // 2 + 1) for :func:`fe2_set`.

    Parameters
    ----------
    amp : ndarray, shape (..., R P // 2 + 1)
        Amplitude order spectrum (:func:`~cbmsynth.indicators.order_tracking.order_spectrum`).
    setup : GearSetup
        The monitored mesh (teeth, harmonics).
    n_revs, points_per_rev : int
        R and P of the angle-domain record it came from.

    Returns
    -------
    FE2Reference
        The band bins of the spectrum and its floor.
    """
    band, bins = _band_bins(setup, n_revs, points_per_rev)
    return FE2Reference(bins, band, amp[..., bins], DEFAULT_REL_FLOOR * amp.max(axis=-1),
                        setup.n_harmonics, n_revs, points_per_rev)


def fe2_reference_from_angle(y_ref, setup: GearSetup, min_snr_db: float | None = None
                             ) -> FE2Reference:
    """Reduce a healthy angle-domain reference record (..., R, P) for :func:`fe2_set`.

    ``min_snr_db``: for a *measured* reference (noise and floor in it), only the band bins that
    stand this far above the reference's own noise (the median of its order spectrum within half
    a mesh order of the band, the band's bins excluded) are compared; a band with none left is
    NaN and not in ``fe2_max``. Elsewhere FE2 would compare noise with noise, and
    ``100 ((s - r) / r)^2`` of two noise samples is large (healthy ``fe2_max`` reached 1e4 at the
    weak third harmonic of oh58c with the default floor). None: every bin (a noise-free
    reference).

    Parameters
    ----------
    y_ref : ndarray, shape (..., R, P)
        Healthy reference at uniform angle (:func:`angle_record`).
    setup : GearSetup
        The monitored mesh.
    min_snr_db : float, optional
        Required height of a band bin above the reference's noise, dB.

    Returns
    -------
    FE2Reference
        The reduced reference.
    """
    r, p = y_ref.shape[-2:]
    _, amp = order_spectrum(y_ref)
    ref = fe2_reference_from_spectrum(amp, setup, r, p)
    if min_snr_db is None:
        return ref
    orders = np.arange(amp.shape[-1]) / r
    keep = np.ones(ref.amplitude.shape, bool)
    for k in range(ref.n_bands):
        centre = setup.n_teeth * (k + 1)
        near = (np.abs(orders - centre) <= setup.n_teeth / 2) & (
            np.abs(orders - centre) > FE2_HALF_WIDTH_ORDERS * (1 + 1e-12))
        noise = np.median(amp[..., near], axis=-1)
        sel = ref.band == k
        keep[..., sel] = ref.amplitude[..., sel] >= (noise * 10 ** (min_snr_db / 20))[..., None]
    return FE2Reference(ref.bins, ref.band, np.where(keep, ref.amplitude, 0.0), ref.floor,
                        ref.n_bands, ref.n_revs, ref.points_per_rev)


def fe2_reference(x_ref, fs: float, setup: GearSetup, pulse_times=None) -> FE2Reference:
    """Reduce a healthy reference record (..., n_time) (and its tachometer's pulse times) for
    :func:`fe2_set`.

    Parameters
    ----------
    x_ref : array_like, shape (..., n_time)
        Healthy reference record.
    fs : float
        Sampling rate, Hz.
    setup : GearSetup
        The monitored mesh and shaft.
    pulse_times : array_like, optional
        The tachometer's pulse times, s (default ideal pulses at the nominal speed).

    Returns
    -------
    FE2Reference
        The reduced reference (every bin kept: no SNR threshold).

    Raises
    ------
    InputError
        Bad or non-finite input, fewer than 2 pulses, no usable revolution, ``n_revs`` larger
        than available (:func:`~cbmsynth.indicators.order_tracking.angle_domain`).
    """
    return fe2_reference_from_angle(angle_record(x_ref, fs, setup, pulse_times), setup)


def fe2_reference_from_lines(orders, amplitudes, n_revs: int, points_per_rev: int,
                             setup: GearSetup) -> FE2Reference:
    """:func:`fe2_reference` of a noise-free constant-speed record given as its lines (orders of the
    monitored shaft, complex amplitudes (..., n_lines)), in closed form (:func:`line_amplitude_spectrum`
    in the angle domain: ``points_per_rev`` samples per revolution, ``n_revs`` revolutions). The floor's
    maximum is taken over the band bins and the bins around every line, where a line spectrum has its
    peaks.

    Parameters
    ----------
    orders : array_like, shape (n_lines,)
        Line orders of the monitored shaft (those at or above ``points_per_rev / 2`` are dropped).
    amplitudes : array_like, shape (..., n_lines)
        Complex line amplitudes.
    n_revs, points_per_rev : int
        R and P of the angle-domain grid.
    setup : GearSetup
        The monitored mesh.

    Returns
    -------
    FE2Reference
        The reduced reference.
    """
    band, bins = _band_bins(setup, n_revs, points_per_rev)
    o = np.asarray(orders, float)
    o = o[o < points_per_rev / 2]
    n = n_revs * points_per_rev
    near = np.rint(o * n_revs).astype(int)[:, None] + np.arange(-2, 3)
    peaks = np.unique(np.clip(near, 0, n // 2))
    lines = np.asarray(amplitudes)[..., : o.size]
    amp = line_amplitude_spectrum(o, lines, points_per_rev, n, np.concatenate([bins, peaks]))
    return FE2Reference(bins, band, amp[..., : bins.size], DEFAULT_REL_FLOOR * amp.max(axis=-1),
                        setup.n_harmonics, n_revs, points_per_rev)


def fe2_set_angle(y, reference: FE2Reference, spectrum=None) -> dict[str, np.ndarray]:
    """FE2 band maxima at each mesh harmonic (``fe2_h<k>``) and their maximum (``fe2_max``) of an
    angle-domain record (..., R', P) with R' >= the reference's R (its first R revolutions are used).

    Per bin ``FE2 = 100 ((s - r) / r)^2`` (:func:`fe2_spectrum`), bins where the reference is below
    its floor or below ``FE2_BAND_REL_FLOOR`` of its band's peak excluded; a band with no valid bin
    gives NaN.

    Parameters
    ----------
    y : ndarray, shape (..., R', P)
        Record at uniform angle of the monitored shaft.
    reference : FE2Reference
        The healthy reference.
    spectrum : ndarray, shape (..., R P // 2 + 1), optional
        The amplitude order spectrum of ``y``'s first R revolutions
        (:func:`~cbmsynth.indicators.order_tracking.order_spectrum`), if the caller has it (two
        references of the same record share it).

    Returns
    -------
    dict of str to ndarray
        ``fe2_h1`` .. ``fe2_h<n>`` and ``fe2_max`` (dimensionless), each shape ``(...)``.

    Raises
    ------
    InputError
        If ``y`` has fewer revolutions or other points per revolution than the reference.
    """
    if y.shape[-2] < reference.n_revs or y.shape[-1] != reference.points_per_rev:
        raise InputError(
            "x",
            f"holds {y.shape[-2]} revolutions of {y.shape[-1]} points; the FE2 reference needs "
            f"{reference.n_revs} of {reference.points_per_rev}",
        )
    amp = order_spectrum(y[..., : reference.n_revs, :])[1] if spectrum is None else spectrum
    per_bin = fe2_spectrum(amp[..., reference.bins], reference.amplitude, floor=reference.floor)
    out = {}
    for k in range(reference.n_bands):
        sel = reference.band == k
        r = reference.amplitude[..., sel]
        weak = r < FE2_BAND_REL_FLOOR * r.max(axis=-1, keepdims=True, initial=0.0)
        vals = np.where(weak, np.nan, per_bin[..., sel])
        with np.errstate(all="ignore"):
            best = (
                np.nanmax(np.where(np.isnan(vals), -np.inf, vals), axis=-1)
                if vals.shape[-1]
                else np.full(vals.shape[:-1], np.nan)
            )
        out[f"fe2_h{k + 1}"] = np.where(np.isfinite(best), best, np.nan)
    stacked = np.stack([out[f"fe2_h{k + 1}"] for k in range(reference.n_bands)], axis=-1)
    with np.errstate(all="ignore"):
        best = np.nanmax(np.where(np.isnan(stacked), -np.inf, stacked), axis=-1)
    out["fe2_max"] = np.where(np.isfinite(best), best, np.nan)
    return out


def fe2_set(x, fs: float, reference: FE2Reference, setup: GearSetup,
            pulse_times=None) -> dict[str, np.ndarray]:
    """:func:`fe2_set_angle` of a time record (..., n_time) and its tachometer's pulse times.

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Records.
    fs : float
        Sampling rate, Hz.
    reference : FE2Reference
        The healthy reference.
    setup : GearSetup
        The monitored mesh and shaft.
    pulse_times : array_like, optional
        The tachometer's pulse times, s.

    Returns
    -------
    dict of str to ndarray
        As :func:`fe2_set_angle`.

    Raises
    ------
    InputError
        As :func:`angle_record` and :func:`fe2_set_angle`.
    """
    y = angle_record(x, fs, setup, pulse_times, n_points_per_rev=reference.points_per_rev)
    return fe2_set_angle(y, reference)


def near_synchronous_orders(setup: GearSetup, n_revs: int) -> np.ndarray:
    """The other meshes' harmonics that reach the TSA through an average of ``n_revs``
    revolutions, at their exact (non-integer) orders: each harmonic within
    :data:`~cbmsynth.indicators.order_tracking.TAPER_MAIN_LOBE` ``/ n_revs`` orders of an
    integer order passes the average (the tapered average stops the rest by >= 92 dB). Those
    nearest a multiple of the monitored gear's tooth count (its own mesh harmonics, removed
    anyway) are left out.

    A HUMS knows the tooth counts and removes these lines, as the regular signal removes the
    monitored gear's own mesh harmonics. For the OH-58C the planetary mesh (99 carrier orders) is
    21.214 orders of shaft B, the sun's shaft: in the 1 s TSA of B (23 revolutions at 6,060 rpm)
    harmonics 4, 5, 9, 10, 14 (exactly 297: 14 x 99 x 27 / 126), 18 and 19 fall within 0.17
    orders of B's bins, and left the healthy ``gear_fm4`` at 1.6-2.5 (2.8-3.3 without them); in
    the pinion's TSA (88 revolutions) only harmonic 3 does (17.03).

    Parameters
    ----------
    setup : GearSetup
        The monitored mesh and shaft (its ``other_orders`` and ``n_teeth``).
    n_revs : int
        Revolutions averaged.

    Returns
    -------
    ndarray of float
        The lines' orders of the monitored shaft, sorted.
    """
    o = np.asarray(setup.other_orders, float)
    k = np.rint(o)
    near = (np.abs(o - k) < TAPER_MAIN_LOBE / max(int(n_revs), 1)) & (k >= 1)
    near &= k.astype(int) % setup.n_teeth != 0
    return np.sort(o[near])


def _without_other_meshes(y, setup: GearSetup):
    """The angle record (..., R, P) without the other meshes' near-synchronous lines
    (:func:`~cbmsynth.indicators.order_tracking.without_lines`): their leakage across the TSA."""
    if not setup.other_orders:
        return y
    return without_lines(y, near_synchronous_orders(setup, np.shape(y)[-2]))


def gear_set_tsa(avg, setup: GearSetup, n_revs: int | None = None) -> dict[str, np.ndarray]:
    """TSA-based gear indicators (Zakrajsek et al. 1993; Lebold et al. 2000) of a TSA (..., P).

    NA4 is a run indicator (each record normalised by the run's mean variance so far); a catalog
    record is a run of its own, so here it is that of a run's first record: the kurtosis of the
    residual signal. (NB4, the same of the mesh envelope, is left out: on one record of a healthy
    gear its envelope is nearly constant, and its kurtosis read 2.2-5.5 across healthy oh58c units.)

    The TSA is first limited to the orders up to ``setup.max_order`` (at most the record's Nyquist
    frequency): the TSA's points per revolution are rounded up (:func:`points_per_rev`), so its
    top bins lie above it, where the record holds nothing but the resampler's images of the lines
    just below fs/2 (a line 3 Hz below fs/2 left 6.5 mg there, 1.4x the averaged noise, in the
    difference signal of a healthy record at 4,950 rpm: FM4 2.2). On the gear side it stops at
    the resampler's accurate band (:func:`~cbmsynth.signals.monitoring.gear_setup`).

    With ``n_revs`` (the revolutions averaged) the other meshes' near-synchronous orders
    (:func:`near_synchronous_orders`) are removed from the TSA first.

    Parameters
    ----------
    avg : ndarray, shape (..., P)
        Time-synchronous average over one revolution of the monitored shaft.
    setup : GearSetup
        The monitored mesh (its ``n_teeth``, ``max_order``, ``other_orders``).
    n_revs : int, optional
        Revolutions averaged.

    Returns
    -------
    dict of str to ndarray
        ``fm0``, ``fm4``, ``na4``, ``m6a``, ``m8a``, ``energy_ratio``,
        ``sideband_energy_ratio``, each shape ``(...)``.
    """
    if setup.max_order is not None:
        avg = tsa.band_limited(avg, setup.max_order)
    if n_revs is not None and setup.other_orders:
        avg = tsa.without_orders(avg, np.rint(near_synchronous_orders(setup, n_revs)))
    diff = tsa.difference_signal(avg, setup.n_teeth)
    reg = tsa.regular_signal(avg, setup.n_teeth)
    residual = tsa.residual_signal(avg, setup.n_teeth)
    return {
        "fm0": gear.fm0(avg, setup.n_teeth),
        "fm4": gear.fm4(diff),
        "na4": gear.na4(residual[..., None, :])[..., 0],
        "m6a": gear.m6a(diff),
        "m8a": gear.m8a(diff),
        "energy_ratio": gear.energy_ratio(diff, reg),
        "sideband_energy_ratio": gear.sideband_energy_ratio(avg, setup.n_teeth),
    }


def gear_set(x, fs: float, setup: GearSetup, pulse_times=None) -> dict[str, np.ndarray]:
    """:func:`gear_set_tsa` of the order-tracked TSA of a time record.

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Records.
    fs : float
        Sampling rate, Hz.
    setup : GearSetup
        The monitored mesh and shaft.
    pulse_times : array_like, optional
        The tachometer's pulse times, s.

    Returns
    -------
    dict of str to ndarray
        As :func:`gear_set_tsa`.

    Raises
    ------
    InputError
        Bad or non-finite input, fewer than 2 pulses, no usable revolution, ``n_revs`` larger
        than available (:func:`~cbmsynth.indicators.order_tracking.angle_domain`).
    """
    y = _without_other_meshes(angle_record(x, fs, setup, pulse_times), setup)
    return gear_set_tsa(synchronous_average(y), setup, y.shape[-2])


def angle_indicators(x, y, setup: GearSetup, reference: FE2Reference | None = None,
                     regime=None, oracle: FE2Reference | None = None,
                     gear=None) -> dict[str, np.ndarray]:
    """All indicators of :func:`indicator_names` from a time record (..., n_time) and the same
    record at uniform angle ``y`` (..., R, P) (:func:`angle_record`); FE2 entries are NaN without a
    reference. ``regime``: the revolutions' (speed, rate) (:func:`record_regime`) for the
    regime-aware synchronous average, None for the plain mean. ``oracle``: the model's noise-free
    healthy reference, for ``fe2_oracle_max`` (NaN without). ``gear``: ``(y_gear, setup_gear[,
    regime_gear])``, the record at uniform angle of the gear's shaft, its setup and its
    revolutions' regime (averaged as ``y`` with ``regime``), for the ``gear_`` indicators (NaN
    without).

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Records.
    y : ndarray, shape (..., R, P)
        The same records at uniform angle of the monitored shaft.
    setup : GearSetup
        The monitored mesh and shaft.
    reference, oracle : FE2Reference, optional
        The FE2 reference and the model's noise-free one.
    regime : tuple of ndarray, optional
        ``(speed, rate)`` per revolution (:func:`record_regime`).
    gear : tuple, optional
        ``(y_gear, setup_gear)`` or ``(y_gear, setup_gear, regime_gear)``
        (:func:`~cbmsynth.signals.monitoring.gear_side_record`).

    Returns
    -------
    dict of str to ndarray
        Every name of :func:`indicator_names`, each shape ``(...)``.

    Raises
    ------
    InputError
        As :func:`fe2_set_angle`.
    """
    x = np.asarray(x, float)
    out = statistics_set(x)
    spectra: dict[int, np.ndarray] = {}  # by revolutions: the reference and the oracle share one

    def fe2(ref):
        if ref.n_revs not in spectra and ref.n_revs <= y.shape[-2]:
            spectra[ref.n_revs] = order_spectrum(y[..., : ref.n_revs, :])[1]
        return fe2_set_angle(y, ref, spectra.get(ref.n_revs))

    out["fe2_oracle_max"] = (fe2(oracle)["fe2_max"] if oracle is not None
                             else np.full(x.shape[:-1], np.nan))
    if reference is not None:
        out.update(fe2(reference))
    else:
        nan = np.full(x.shape[:-1], np.nan)
        out.update(
            {k: nan for k in ["fe2_max"] + [f"fe2_h{k}" for k in range(1, setup.n_harmonics + 1)]}
        )
    y = _without_other_meshes(y, setup)
    avg = synchronous_average(y) if regime is None else regime_synchronous_average(y, *regime)
    out.update(gear_set_tsa(avg, setup, y.shape[-2]))
    if gear is not None:
        y_gear, setup_gear, *rest = gear
        y_gear = _without_other_meshes(y_gear, setup_gear)
        regime_gear = rest[0] if rest else None
        avg_gear = (synchronous_average(y_gear) if regime_gear is None
                    else regime_synchronous_average(y_gear, *regime_gear))
        side = gear_set_tsa(avg_gear, setup_gear, y_gear.shape[-2])
        out.update({f"gear_{k}": side[k] for k in GEAR_SIDE})
    else:
        out.update({f"gear_{k}": np.full(x.shape[:-1], np.nan) for k in GEAR_SIDE})
    return {k: out[k] for k in indicator_names(setup.n_harmonics)}


def record_regime(n: int, fs: float, setup: GearSetup, pulse_times, n_revs: int, times=None,
                  points: int = 4):
    """The averaged revolutions' speed and rate (:func:`revolution_regime`) of a record of ``n``
    samples tracked from ``pulse_times`` (None: ideal pulses, a constant regime: None), read at
    ``points`` angles per revolution; ``times``: that :func:`revolution_grid`, if the caller has
    it.

    Parameters
    ----------
    n : int
        Samples of the record.
    fs : float
        Sampling rate, Hz.
    setup : GearSetup
        The monitored shaft.
    pulse_times : array_like or None
        The tachometer's pulse times, s.
    n_revs : int
        Averaged revolutions.
    times : ndarray, optional
        :func:`revolution_grid` of the record.
    points : int
        Angles per revolution.

    Returns
    -------
    tuple of ndarray or None
        ``(speed, rate)``, each shape ``(n_revs,)``; None for ideal pulses.
    """
    if pulse_times is None:
        return None
    if times is None:
        times = revolution_grid(n, fs, setup, pulse_times, n_revs, points)
    return revolution_regime(times, points)


def case_indicators(
    x, fs: float, setup: GearSetup, reference: FE2Reference | None = None, pulse_times=None
) -> dict[str, np.ndarray]:
    """All indicators of :func:`indicator_names` of records (..., n_time); FE2 entries are NaN
    without a reference. ``pulse_times``: the tachometer's (s), None for ideal pulses at the
    nominal speed. The record is resampled at uniform angle once, for the TSA and for FE2.

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Records (any acceleration unit; the statistics keep it).
    fs : float
        Sampling rate, Hz.
    setup : GearSetup
        The monitored mesh and shaft.
    reference : FE2Reference, optional
        The healthy FE2 reference.
    pulse_times : array_like, optional
        The tachometer's pulse times, s.

    Returns
    -------
    dict of str to ndarray
        Every name of :func:`indicator_names`, each shape ``(...)``.

    Raises
    ------
    InputError
        Bad or non-finite input, fewer than 2 pulses, no usable revolution, ``n_revs`` larger
        than available (:func:`~cbmsynth.indicators.order_tracking.angle_domain`).
    """
    p = None if reference is None else reference.points_per_rev
    y = angle_record(x, fs, setup, pulse_times, n_points_per_rev=p)
    regime = record_regime(np.shape(x)[-1], fs, setup, pulse_times, y.shape[-2])
    return angle_indicators(x, y, setup, reference, regime)
