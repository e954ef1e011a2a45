"""Computed order tracking from a tachometer: pulse times, shaft angle, band-limited resampling at
uniform shaft angle, the order-tracked TSA and the order spectrum.

Signal flow::

    tach (..., n) --pulse_times--> t_k (..., K)      rising-edge times, s
    t_k --cubic spline theta(t)--> angle of the monitored shaft, inverted at uniform angle
    x (..., n) --bandlimited_resample at those times--> angle_domain (..., R, P)
                                                      --tapered mean over R--> order_tracked_tsa (..., P)

**Angle.** The tach shaft is at angle ``k / pulses_per_rev`` revolutions at pulse ``k`` (angle 0 =
the first pulse); between pulses the angle is the not-a-knot cubic spline of angle against pulse
time (computed order tracking, Fyfe & Munck 1997, who fit theta(t) by a quadratic through
successive pulses; the spline is its smooth, C2 version). A shaft turning ``ratio`` times per tach
revolution has angle ``ratio * theta_tach(t)``. Resampling needs the *inverse*, the time at
given angles: it is solved by Newton's method on each spline piece (to round-off: residual
1e-14 rev), not by the usual shortcut of a second spline of time against angle. For a +-0.5 %
speed fluctuation at 2 Hz (101 Hz shaft) the two differ by 2e-9 rev, 2 % of the error of either
against the true angle (1e-7 rev between pulses), so the shortcut would do; at +-5 % / 10 Hz its
error is 1.5 times larger (5.4e-5 vs 3.6e-5 rev), and the exact inverse costs no more (0.34 vs
0.36 ms for 25,600 angles).

**Resampling** (:func:`bandlimited_resample`): a two-stage Kaiser-windowed-sinc interpolator,
cut-off fs/2 in both stages, designed so that every component below 0.41 fs is reproduced to
<= 1e-5 of its amplitude at any evaluation time, gain error and every image / alias included
(measured worst case 1.6e-6, tests/indicators/test_order_tracking.py). Its noise gain (mean
square out / in for white noise) is 0.973: flat to 0.41 fs, rolling off over 0.41-0.59 fs.

1. Upsampling by 2: the even samples are x, the odd ones (half-sample points) the 48-tap
   ``sinc(j - 1/2) kaiser(beta = 13.5)``. Below 0.41 fs the first image is at 0.59 fs; for a
   0.18 fs transition and 120 dB Kaiser's formulas give 44 taps, beta 12.3; 48 taps / 13.5 (tuned
   on the computed error) give <= 6e-7. The odd samples of 24 consecutive points are one window of
   71 samples times a fixed banded matrix, so a record takes one BLAS product (faster than an FFT
   correlation: 0.6 vs 0.9 ms for 3 x 25,600 samples).
2. Evaluation of the 2x record at the wanted times with the 14-tap ``sinc(tau) kaiser(tau / 7,
   beta = 13)``, tau in half-samples. At 2 fs the band of interest ends at 0.205 and its first
   image starts at 0.795, hence the short kernel (<= 2.1e-6). Its phases form a continuum: the
   weight of each tap as a function of the fractional position u is a degree-9 polynomial in
   ``2u - 1`` (a Farrow structure; Chebyshev interpolation at 64 phases, weight error 6e-9), so
   the weights of all evaluation points are one matrix product. A table of 512 phases with linear
   interpolation between them would do too (it adds 5e-7), but gathering its rows costs 1.4x as
   much.

The per-case cost is mostly the number of (point, tap) weights: a single stage needs 40-44 taps per
point for the same accuracy, the 2x stage (a fixed filter) cuts that to 14. Evaluation times closer
than :data:`EDGE_SAMPLES` samples to either end of the record (where some taps of either stage
would fall outside it) are refused; :func:`angle_domain` uses only revolutions fully inside.

**TSA.** :func:`angle_domain` resamples whole revolutions of the monitored shaft inside the usable
span; revolution ``r`` covers monitored angle ``[r, r + 1)`` counted from the first pulse, so the
TSA's sample ``j`` is at angle ``2 pi j / P`` from the pulse and its DFT bin ``m`` is shaft order
``m`` exactly (:func:`cbmsynth.indicators.tsa.regular_signal`, ``difference_signal``, ... apply
unchanged). A revolution starting before the first usable time is skipped whole (the phase stays
referenced to the first pulse).

**Tapered average** (:func:`synchronous_weights`). The mean over R revolutions is a comb filter
whose response to a component at order ``m + delta`` (``m`` an integer) is the Dirichlet kernel
``sin(pi R delta) / (R sin(pi delta))`` (McFadden 1987): its sidelobes fall off only as
``1 / (pi R delta)``, so a strong line that is *not* synchronous with the shaft leaks into the
TSA at every order near it. In the OH-58C the planetary stage's lines sit on the carrier comb
(spacing 0.057 orders of the input shaft, 5 bins of a 1 s TSA at 88 revolutions), and through
the plain mean they left 6.5 mg of deterministic, sub-Gaussian content in the input pinion's
difference signal against 2 mg of averaged sensor noise: a healthy FM4 of 2.1-2.5 at 0.02 g of
noise, where a Gaussian difference signal reads 3. The average is therefore weighted by the
4-term Blackman-Harris window over the revolutions (Harris 1978: sidelobes <= -92 dB, main lobe
+-4/R orders), the ensemble analogue of the tapered windows McFadden (1994) uses for the planet
averages: that residue drops to 0.002-0.007 mg and FM4 to 2.9-3.0 on every shaft and casing
sensor at 4,918-6,060 rpm (``tests/indicators/test_order_tracking.py``). Synchronous components
pass unchanged (the weights sum to 1); independent noise is reduced by
``sqrt(ENBW / R)`` instead of ``1 / sqrt(R)``, ENBW = 2.0 (1.41x the plain mean's noise rms), which
changed the FM4 of the default spec's 1.5 mm pinion crack by less than 0.1 (10.4 and 15.3 at
5,400 and 6,060 rpm; a 0.5 mm crack's rose from 9.6 to 10.4, the leakage gone). A line within
4/R orders of an integer order (a near-synchronous line: on the ring sensor the carrier comb puts
one within 2.5 bins of every order) passes any window of R revolutions.

References
----------
Fyfe, K. R. & Munck, E. D. S. (1997), "Analysis of computed order tracking", Mech. Syst. Signal
Process. 11(2), 187-205.
Farrow, C. W. (1988), "A continuously variable digital delay element", Proc. IEEE ISCAS, 2641-2645.
Kaiser, J. F. (1974), "Nonrecursive digital filter design using the I0-sinh window function",
Proc. IEEE ISCAS, 20-23.
McFadden, P. D. (1987), "A revised model for the extraction of periodic waveforms by time domain
averaging", Mech. Syst. Signal Process. 1(1), 83-95.
McFadden, P. D. (1994), "Window functions for the calculation of the time domain averages of the
vibration of the individual planet gears and sun gear in an epicyclic gearbox", J. Vib. Acoust.
116(2), 179-187.
Harris, F. J. (1978), "On the use of windows for harmonic analysis with the discrete Fourier
transform", Proc. IEEE 66(1), 51-83.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy import sparse
from scipy.interpolate import CubicSpline

from cbmsynth.errors import InputError
from cbmsynth.indicators.statistics import _as_signal, _positive, _positive_int

__all__ = [
    "EDGE_SAMPLES",
    "pulse_times",
    "bandlimited_resample",
    "angle_domain",
    "order_tracked_tsa",
    "order_spectrum",
    "synchronous_weights",
    "synchronous_average",
    "without_lines",
    "TAPER_MAIN_LOBE",
]

# ---------------------------------------------------------------------------------- design
_L1, _BETA1 = 24, 13.5  # stage 1: half-sample interpolator, 2 * 24 taps at fs
_L2, _BETA2 = 7, 13.0  # stage 2: 2 * 7 taps at 2 fs
_DEGREE = 9  # Farrow polynomial degree of the stage-2 weights
_T2 = 2 * _L2

#: the resampler's accurate band, a fraction of fs: every component below it is reproduced to
#: <= 1e-5 (module docstring); above it, up to fs/2, its transition band attenuates progressively
PASSBAND = 0.41
#: samples at each end of a record where no evaluation time may lie: both stages' taps inside it
#: (L1 + L2 // 2 = 27 needed, one spare)
EDGE_SAMPLES = _L1 + _L2 // 2 + 1


def _kaiser_sinc(tau, half_width, beta):
    """``sinc(tau) I0(beta sqrt(1 - (tau/L)^2)) / I0(beta)`` for ``|tau| < L``, else 0."""
    tau = np.asarray(tau, float)
    arg = np.clip(1.0 - (tau / half_width) ** 2, 0.0, None)
    return np.where(np.abs(tau) < half_width, np.sinc(tau) * np.i0(beta * np.sqrt(arg)), 0.0) / (
        np.i0(beta)
    )


# stage 1: z[q] = sum_j h1[j] x[q + j] estimates x(q + 1/2), j = -L1 + 1 .. L1
_J1 = np.arange(-_L1 + 1, _L1 + 1)
_H1 = _kaiser_sinc(_J1 - 0.5, _L1, _BETA1)


def _farrow_coefficients():
    """(D + 1, T2): weight of tap k (2x-sample ``floor(s2) - L2 + 1 + k``) at fractional position
    u is ``sum_q C[q, k] (2u - 1)^q``; Chebyshev interpolation at 64 nodes, converted to powers."""
    nodes = np.cos(np.pi * (np.arange(64) + 0.5) / 64)  # v = 2u - 1 in (-1, 1)
    u = (nodes + 1.0) / 2.0
    w = _kaiser_sinc(np.arange(_T2)[None, :] - _L2 + 1 - u[:, None], _L2, _BETA2)
    cheb = np.polynomial.chebyshev.chebfit(nodes, w, _DEGREE)  # (D + 1, T2)
    return np.stack([np.polynomial.chebyshev.cheb2poly(cheb[:, k]) for k in range(_T2)], axis=1)


_FARROW = _farrow_coefficients()
_FARROW.setflags(write=False)


#: stage 1 as a matrix product: the odd samples of _B1 consecutive half-sample points are one
#: window of _W1 samples times a banded (W1, B1) matrix, so a record is one BLAS call
_B1 = 24
_W1 = _B1 + 2 * _L1 - 1


def _stage1_block():
    h = np.zeros((_W1, _B1))
    for s in range(_B1):
        h[s : s + 2 * _L1, s] = _H1
    h.setflags(write=False)
    return h


_H1_BLOCK = _stage1_block()


def _upsample2(flat: np.ndarray) -> np.ndarray:
    """(G, n) -> (G, 2n): even samples = x, odd sample 2q + 1 = the stage-1 estimate of
    x(q + 1/2) for q = L1 - 1 .. n - 1 - L1 (0 outside: never read)."""
    g, n = flat.shape
    q0, nz = _L1 - 1, n - 2 * _L1 + 1  # first valid half-sample point, their count
    full = min(-(-nz // _B1), (n - _W1) // _B1 + 1)  # blocks wholly inside the record
    done = full * _B1  # block b gives the points q0 + b B1 .. from x[b B1 : b B1 + W1]
    s1 = flat.strides[1]
    out = np.zeros((g, 2 * n))
    out[:, 0::2] = flat
    odd = out[:, 2 * q0 + 1 :: 2]
    for k in range(g):  # one record at a time: BLAS copies the overlapping windows first
        windows = np.lib.stride_tricks.as_strided(flat[k], (full, _W1), (_B1 * s1, s1))
        odd[k, :done] = (windows @ _H1_BLOCK).ravel()
    if done < nz:  # the last block, zero-padded past the record's end
        win = np.zeros((g, _W1))
        win[:, : n - done] = flat[:, done:]
        odd[:, done:nz] = (win @ _H1_BLOCK)[:, : nz - done]
    return out


#: evaluation points per operator: every temporary stays small (cache- and allocator-friendly)
_CHUNK = 4096
_TAPS_TILED = np.tile(np.arange(_T2, dtype=np.int32), _CHUNK)  # column offsets in a chunk
_TAPS_TILED.setflags(write=False)


def _operator(pos2: np.ndarray, n: int) -> sparse.csr_matrix:
    """CSR (M, 2n): row m evaluates the 2x record at ``pos2[m]`` (2x-rate samples)."""
    base = np.floor(pos2)
    v = pos2 - base
    v *= 2.0
    v -= 1.0  # 2u - 1 in [-1, 1)
    powers = np.empty((_DEGREE + 1, pos2.size))
    powers[0] = 1.0
    powers[1] = v
    for q in range(2, _DEGREE + 1):
        np.multiply(powers[q - 1], v, out=powers[q])
    weights = powers.T @ _FARROW  # (M, T2), C order
    first = base.astype(np.int32)
    first -= _L2 - 1
    cols = np.repeat(first, _T2)
    cols += _TAPS_TILED[: cols.size]
    indptr = np.arange(0, pos2.size * _T2 + 1, _T2, dtype=np.int32)
    return sparse.csr_matrix((weights.ravel(), cols, indptr), shape=(pos2.size, 2 * n), copy=False)


def _evaluate_into(x2: np.ndarray, pos2: np.ndarray, out: np.ndarray) -> None:
    """out (G, M) = the 2x records x2 (G, 2n) at 2x-rate positions pos2 (M,)."""
    op = _operator(pos2, x2.shape[-1] // 2)
    for g in range(x2.shape[0]):
        out[g] = op @ x2[g]


# ---------------------------------------------------------------------------------- public API
def pulse_times(tach, fs, threshold=None, pulses_per_rev=1):
    """Rising-edge times of a tachometer waveform.

    An edge is where the waveform crosses ``threshold`` upwards between samples ``i`` and
    ``i + 1`` (``tach[i] < threshold <= tach[i+1]``); its time is the linear interpolation
    ``t = (i + (threshold - tach[i]) / (tach[i+1] - tach[i])) / fs``, exact for a pulse whose rising
    edge is linear over >= 2 samples around the threshold. A pulse already high at sample 0, or
    still rising at the last sample, gives no edge.

    Parameters
    ----------
    tach : array_like, shape (..., n_time)
        Tachometer waveform, any unit (e.g. V), sampled at ``fs`` from t = 0.
    fs : float
        Sampling frequency, Hz, > 0.
    threshold : float or array_like broadcastable to ``tach.shape[:-1]``, optional
        Crossing level, unit of ``tach``. Default: midway between the low and high levels, taken
        as the minimum and the maximum of each record.
    pulses_per_rev : int, default 1
        Pulses per revolution of the tach shaft; a record must hold at least ``pulses_per_rev + 1``
        pulses (one revolution).

    Returns
    -------
    ndarray, shape (..., K)
        Edge times, s, increasing. ``K`` is the largest count of any record; a record with fewer
        edges is padded at the end with NaN (a 1-D ``tach`` gives no padding).

    Raises
    ------
    InputError
        Non-finite or flat ``tach``, a threshold outside the waveform's range, fewer than
        ``pulses_per_rev + 1`` (and at least 2) pulses in a record, bad ``fs``.
    """
    a = _as_signal(tach, "tach")
    fs = _positive(fs, "fs")
    ppr = _positive_int(pulses_per_rev, "pulses_per_rev")
    lo, hi = a.min(axis=-1), a.max(axis=-1)
    if np.any(hi <= lo):
        raise InputError("tach", "flat signal: no pulses")
    if threshold is None:
        thr = 0.5 * (lo + hi)
    else:
        try:
            thr = np.broadcast_to(np.asarray(threshold, float), lo.shape)
        except (TypeError, ValueError) as exc:
            raise InputError("threshold", "must be a number per record", threshold) from exc
        if not np.all(np.isfinite(thr)) or np.any((thr <= lo) | (thr > hi)):
            raise InputError("threshold", "must lie within each record's range", threshold)
    flat = a.reshape(-1, a.shape[-1])
    thr_flat = np.reshape(thr, (-1, 1))
    above = flat >= thr_flat
    rec, idx = np.nonzero(~above[:, :-1] & above[:, 1:])
    counts = np.bincount(rec, minlength=flat.shape[0])
    need = max(2, ppr + 1)
    if counts.min() < need:
        bad = int(np.argmin(counts))
        where = f" (record {np.unravel_index(bad, a.shape[:-1])})" if a.ndim > 1 else ""
        raise InputError(
            "tach", f"fewer than {need} pulses{where}: need one tach revolution", int(counts[bad])
        )
    x0, x1 = flat[rec, idx], flat[rec, idx + 1]
    times = (idx + (thr_flat[rec, 0] - x0) / (x1 - x0)) / fs
    k = counts.max()
    out = np.full((flat.shape[0], k), np.nan)
    starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
    out[rec, np.arange(rec.size) - starts[rec]] = times
    return out.reshape(a.shape[:-1] + (k,))


def bandlimited_resample(x, fs, t):
    """Band-limited interpolation of a uniformly sampled record at arbitrary times.

    Two-stage Kaiser-windowed-sinc interpolator (module docstring): components below 0.41 fs are
    reproduced to <= 1e-5 of their amplitude at any time (measured 1.6e-6), their images and
    aliases included. Content between 0.41 fs and fs/2 is attenuated progressively (transition
    band).

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Signal, any unit, sampled at ``fs`` from t = 0.
    fs : float
        Sampling frequency, Hz, > 0.
    t : array_like, shape (m,)
        Evaluation times, s, any order, each within
        ``[EDGE_SAMPLES / fs, (n_time - 1 - EDGE_SAMPLES) / fs]``.

    Returns
    -------
    ndarray, shape (..., m)
        Unit of ``x``.

    Raises
    ------
    InputError
        Non-finite ``x`` or ``t``, a time outside the usable span, bad ``fs``.
    """
    a = _as_signal(x, "x", min_len=2 * EDGE_SAMPLES + 1)
    fs = _positive(fs, "fs")
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1 or not np.all(np.isfinite(tt)):
        raise InputError("t", "must be a finite 1-D array of times", tt.shape)
    n = a.shape[-1]
    pos = tt * fs
    slack = 1e-9 * n  # round-off of t * fs
    if tt.size and (pos.min() < EDGE_SAMPLES - slack or pos.max() > n - 1 - EDGE_SAMPLES + slack):
        raise InputError(
            "t",
            f"times must lie in [{EDGE_SAMPLES / fs:.6g}, {(n - 1 - EDGE_SAMPLES) / fs:.6g}] s "
            f"({EDGE_SAMPLES} samples inside the record)",
            (float(tt.min()), float(tt.max())),
        )
    flat = a.reshape(-1, n)
    x2 = _upsample2(flat)
    out = np.empty((flat.shape[0], tt.size))
    for start in range(0, tt.size, _CHUNK):
        stop = min(start + _CHUNK, tt.size)
        _evaluate_into(x2, 2.0 * pos[start:stop], out[:, start:stop])
    return out.reshape(a.shape[:-1] + (tt.size,))


def _check_pulses(times, ppr):
    """Finite prefix of one record's pulse times: strictly increasing, >= max(2, ppr + 1)."""
    k = int(np.count_nonzero(np.isfinite(times)))
    if np.any(np.isinf(times)) or np.any(np.isfinite(times[k:])):
        raise InputError("pulse_times", "must be finite (NaN allowed only as trailing padding)")
    t = times[:k]
    if k < max(2, ppr + 1):
        raise InputError("pulse_times", f"fewer than {max(2, ppr + 1)} pulses", k)
    if np.any(np.diff(t) <= 0):
        raise InputError("pulse_times", "must be strictly increasing")
    return t


def _tach_angle(t, ppr):
    """Cubic spline theta(t) of the tach shaft, rev, through (t_k, k / ppr), checked monotonic."""
    spline = CubicSpline(t, np.arange(t.size) / ppr, bc_type="not-a-knot")
    c3, c2, c1 = spline.c[0], spline.c[1], spline.c[2]
    h = np.diff(t)
    slope_end = c1 + h * (2.0 * c2 + 3.0 * c3 * h)
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(c3 != 0, -c2 / (3.0 * c3), -1.0)
    inside = (vertex > 0) & (vertex < h)
    slope_min = np.where(inside, c1 + vertex * (2.0 * c2 + 3.0 * c3 * vertex), np.inf)
    if min(c1.min(), slope_end.min(), slope_min.min()) <= 0:
        raise InputError(
            "pulse_times", "the spline through the pulses is not monotonic (irregular pulses?)"
        )
    return spline


#: Newton stops when its last step is below this, s; the error left is then ~ |c2/c1| step^2,
#: < 1e-15 s even for a speed changing by 10 % per revolution
_NEWTON_STEP_TOL = 1e-8


def _newton(c3, c2, c1, tau, d):
    """Solve ``c3 tau^3 + c2 tau^2 + c1 tau = d`` (arrays broadcasting to tau's shape) by Newton's
    method from ``tau`` (in place): quadratic convergence, 1-3 steps from the secant guess."""
    for _ in range(30):
        q = c3 * tau
        p = q + c2
        p *= tau
        p += c1  # c1 + c2 tau + c3 tau^2
        q *= 2.0
        q += c2
        q *= tau
        q += p  # derivative c1 + 2 c2 tau + 3 c3 tau^2
        p *= tau
        p -= d  # residual
        p /= q
        tau -= p
        if np.abs(p).max() < _NEWTON_STEP_TOL:
            return tau
    raise InputError("pulse_times", "angle inversion did not converge")  # pragma: no cover


def _times_at(spline, ppr, ratio, first, n_revs, p_pts):
    """Times (s), (R P,), of the monitored angles ``first + r + j / P`` (rev), r < R, j < P.

    Pulse ``k`` is at tach angle ``k / ppr`` exactly, so the spline piece of tach angle ``theta``
    is ``floor(theta ppr)``; on it ``c3 tau^3 + c2 tau^2 + c1 tau = theta - k / ppr`` is solved
    by :func:`_newton` from the secant guess (exact at both ends of the piece). When a monitored
    revolution spans a whole number ``m`` of pieces holding ``P / m`` points each (the tach on the
    monitored shaft: ``m = ppr``), the pieces are the rows of an (R m, P / m) grid.
    """
    knots, h = spline.x, np.diff(spline.x)
    c3, c2, c1 = spline.c[0], spline.c[1], spline.c[2]
    per_rev = ppr / ratio  # spline pieces per monitored revolution
    m = int(round(per_rev))
    if m >= 1 and abs(per_rev - m) < 1e-12 and p_pts % m == 0:
        q = p_pts // m
        i = np.arange(first * m, (first + n_revs) * m)[:, None]  # (R m, 1)
        d = (np.arange(q) / (q * ppr))[None, :]  # tach rev past the piece's knot
        c3, c2, c1, h, t0 = c3[i], c2[i], c1[i], h[i], knots[i]
    else:
        theta = (first + np.arange(n_revs, dtype=float))[:, None] + np.arange(p_pts) / p_pts
        theta = theta.ravel()
        theta /= ratio  # tach revolutions
        i = (theta * ppr).astype(np.intp)  # theta >= 0: truncation is floor
        np.minimum(i, knots.size - 2, out=i)
        d = theta - i / ppr
        c3, c2, c1, h, t0 = c3.take(i), c2.take(i), c1.take(i), h.take(i), knots.take(i)
    tau = d * ppr * h
    tau = _newton(c3, c2, c1, tau, d)
    tau += t0
    return tau.ravel()


def _revolution_plan(times, ppr, ratio, n, fs):
    """(spline, first usable rev, usable revs, samples per monitored rev at the mean speed)."""
    t = _check_pulses(times, ppr)
    spline = _tach_angle(t, ppr)
    t_lo = max(EDGE_SAMPLES / fs, t[0])
    t_hi = min((n - 1 - EDGE_SAMPLES) / fs, t[-1])
    if t_hi <= t_lo:
        return spline, 0, 0, np.inf
    th_lo, th_hi = ratio * spline(np.array([t_lo, t_hi]))
    first = int(np.ceil(th_lo - 1e-9))
    last = int(np.floor(th_hi + 1e-9))  # revolution r needs angles [r, r + 1]
    spr = fs * (t[-1] - t[0]) / (ratio * (t.size - 1) / ppr)
    return spline, first, max(last - first, 0), spr


def angle_domain(x, fs, pulse_times, pulses_per_rev=1, ratio=1, n_points_per_rev=None, n_revs=None):
    """The record resampled at uniform angle of the monitored shaft, one row per revolution.

    ``y[..., r, j] = x(t(theta = r0 + r + j / P))`` with ``theta`` the monitored shaft's angle in
    revolutions from the first tach pulse, ``t(theta)`` the inverse of
    ``ratio * theta_tach(t)`` (module docstring) and :func:`bandlimited_resample` between samples.
    ``r0`` is the first revolution wholly inside the usable span (the pulses' span and the record
    less :data:`EDGE_SAMPLES` at each end).

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Signal, any unit, sampled at ``fs`` from t = 0.
    fs : float
        Sampling frequency, Hz, > 0.
    pulse_times : array_like, shape (K,) or (..., K)
        Tach pulse times, s (:func:`pulse_times`; trailing NaN padding allowed). A 1-D array serves
        every record of ``x``; otherwise its leading axes broadcast against ``x.shape[:-1]``.
    pulses_per_rev : int, default 1
        Tach pulses per revolution of the tach shaft.
    ratio : float, default 1
        Revolutions of the monitored shaft per tach-shaft revolution, > 0.
    n_points_per_rev : int, optional
        Angular samples per revolution ``P`` (>= 4). Default: the next power of two >= the
        samples per monitored revolution at the mean speed (of the slowest tach record).
    n_revs : int, optional
        Revolutions ``R``. Default: every usable revolution (the fewest of any tach record).

    Returns
    -------
    ndarray, shape (..., n_revs, n_points_per_rev)
        Unit of ``x``.

    Raises
    ------
    InputError
        Bad or non-finite input, fewer than 2 pulses, no usable revolution, ``n_revs`` larger
        than available.
    """
    a = _as_signal(x, "x", min_len=2 * EDGE_SAMPLES + 1)
    fs = _positive(fs, "fs")
    ppr = _positive_int(pulses_per_rev, "pulses_per_rev")
    ratio = _positive(ratio, "ratio")
    try:
        pt = np.asarray(pulse_times, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError("pulse_times", "must be a numeric array", pulse_times) from exc
    if pt.ndim == 0:
        raise InputError("pulse_times", "must have a pulse axis (shape (..., K))", pt.shape)
    try:
        lead = np.broadcast_shapes(a.shape[:-1], pt.shape[:-1])
    except ValueError as exc:
        raise InputError(
            "pulse_times", f"leading axes do not broadcast against x's {a.shape[:-1]}", pt.shape
        ) from exc
    n = a.shape[-1]
    tach_records = pt.reshape(-1, pt.shape[-1])
    plans = [_revolution_plan(r, ppr, ratio, n, fs) for r in tach_records]
    available = min(p[2] for p in plans)
    if available < 1:
        raise InputError(
            "pulse_times",
            "no whole revolution of the monitored shaft between the first and last pulse "
            f"and {EDGE_SAMPLES} samples inside the record ends",
            int(np.count_nonzero(np.isfinite(pt))),
        )
    if n_revs is None:
        n_revs = available
    else:
        n_revs = _positive_int(n_revs, "n_revs")
        if n_revs > available:
            raise InputError("n_revs", f"only {available} usable revolutions", n_revs)
    if n_points_per_rev is None:
        spr = max(p[3] for p in plans)
        p_pts = int(2 ** np.ceil(np.log2(max(spr, 4.0))))
    else:
        p_pts = _positive_int(n_points_per_rev, "n_points_per_rev", minimum=4)
    # which tach record each output record uses
    which = np.broadcast_to(np.arange(tach_records.shape[0]).reshape(pt.shape[:-1]), lead).ravel()
    xb = np.broadcast_to(a, lead + (n,)).reshape(-1, n)
    out = np.empty((xb.shape[0], n_revs * p_pts))
    for k, (spline, first, _, _) in enumerate(plans):
        rows = np.flatnonzero(which == k)
        if rows.size == 0:
            continue
        every = rows.size == out.shape[0]
        res = out if every else np.empty((rows.size, out.shape[1]))
        x2 = _upsample2(xb if every else xb[rows])
        pos2 = _times_at(spline, ppr, ratio, first, n_revs, p_pts)
        pos2 *= 2.0 * fs  # 2x-rate samples
        for start in range(0, pos2.size, _CHUNK):
            stop = min(start + _CHUNK, pos2.size)
            _evaluate_into(x2, pos2[start:stop], res[:, start:stop])
        if res is not out:
            out[rows] = res
    return out.reshape(lead + (n_revs, p_pts))


def revolution_times(pulse_times, fs, n, pulses_per_rev=1, ratio=1, n_revs=None, points=4):
    """Times (s) at ``points`` uniform angles per revolution of the revolutions that
    :func:`angle_domain` resamples (the same first revolution, the same angle model): angle
    ``r0 + m / points`` of the monitored shaft, ``m = 0 .. n_revs * points - 1``.

    Parameters
    ----------
    pulse_times : array_like, shape (K,)
        One record's tach pulse times, s.
    fs : float
        Sampling frequency, Hz.
    n : int
        Record length, samples.
    pulses_per_rev, ratio, n_revs :
        As :func:`angle_domain`.
    points : int
        Angles per revolution.

    Returns
    -------
    ndarray, shape (n_revs * points,)
    """
    fs = _positive(fs, "fs")
    ppr = _positive_int(pulses_per_rev, "pulses_per_rev")
    ratio = _positive(ratio, "ratio")
    spline, first, available, _ = _revolution_plan(np.asarray(pulse_times, float), ppr, ratio,
                                                   int(n), fs)
    r = available if n_revs is None else _positive_int(n_revs, "n_revs")
    if r > available or r < 1:
        raise InputError("n_revs", f"only {available} usable revolutions", r)
    return _times_at(spline, ppr, ratio, first, r, int(points))


def order_tracked_tsa(
    x, fs, pulse_times, pulses_per_rev=1, ratio=1, n_points_per_rev=None, n_revs=None
):
    """Time-synchronous average over whole revolutions of the monitored shaft, order-tracked.

    ``tsa[..., j] = sum_r w_r angle_domain(...)[..., r, j]``, ``w`` the tapered weights
    (:func:`synchronous_weights`): sample ``j`` is at angle ``2 pi j / P`` from the first tach
    pulse (modulo whole revolutions), DFT bin ``m`` is shaft order ``m``. Components at integer
    orders pass unchanged whatever the speed variation; noise independent between revolutions has
    its rms reduced by ``sqrt(2.0 / R)`` (the plain mean's ``1 / sqrt(R)``, McFadden 1987, times
    the window's noise bandwidth); non-synchronous lines >= 4/R orders from an integer order
    are suppressed by >= 92 dB.

    Parameters are those of :func:`angle_domain`.

    Parameters
    ----------
    x : array_like, shape (..., n_time)
        Records, any unit.
    fs : float
        Sampling rate, Hz.
    pulse_times : array_like
        Tachometer pulse times, s.
    pulses_per_rev : int
        Pulses per tachometer-shaft revolution.
    ratio : float
        Monitored-shaft revolutions per tachometer-shaft revolution.
    n_points_per_rev : int, optional
        Angular samples per revolution.
    n_revs : int, optional
        Revolutions averaged (default all complete ones).

    Returns
    -------
    ndarray, shape (..., n_points_per_rev)
        One revolution, unit of ``x``.

    Raises
    ------
    InputError
        As :func:`angle_domain`.
    """
    y = angle_domain(x, fs, pulse_times, pulses_per_rev, ratio, n_points_per_rev, n_revs)
    return synchronous_average(y)


#: 4-term Blackman-Harris coefficients (Harris 1978, Table 1, "-92 dB")
_BLACKMAN_HARRIS = (0.35875, 0.48829, 0.14128, 0.01168)
#: half-width of the tapered average's main lobe, in orders times the revolutions averaged: a line
#: within ``TAPER_MAIN_LOBE / R`` orders of an integer order passes into the TSA
TAPER_MAIN_LOBE = 4.0


@lru_cache(maxsize=64)
def synchronous_weights(n_revs: int) -> np.ndarray:
    """Weights of the tapered synchronous average over ``n_revs`` revolutions (sum 1).

    The 4-term Blackman-Harris window sampled at the revolutions' centres,
    ``w_r ~ sum_k (-1)^k a_k cos(2 pi k (r + 1/2) / R)``, normalised to sum 1: components
    synchronous with the shaft pass unchanged; one at ``delta >= 4 / R`` orders from every integer
    order is attenuated by >= 92 dB (the plain mean's sidelobes: -13 dB, falling as
    ``1 / (pi R delta)``). See the module notes (**Tapered average**).

    Parameters
    ----------
    n_revs : int
        Revolutions averaged, >= 1.

    Returns
    -------
    ndarray, shape (n_revs,)
        Read-only, positive, sum 1.
    """
    r = _positive_int(n_revs, "n_revs")
    phase = 2 * np.pi * (np.arange(r) + 0.5) / r
    w = sum((-1) ** k * a * np.cos(k * phase) for k, a in enumerate(_BLACKMAN_HARRIS))
    w = w / w.sum()
    w.setflags(write=False)
    return w


def synchronous_average(y):
    """Tapered time-synchronous average of an angle-domain record (:func:`synchronous_weights`).

    Parameters
    ----------
    y : array_like, shape (..., R, P)
        Angle-domain record (:func:`angle_domain`), any unit.

    Returns
    -------
    ndarray, shape (..., P)
        One revolution, unit of ``y``.
    """
    y = np.asarray(y, float)
    if y.ndim < 2:
        raise InputError("y", "must have shape (..., n_revs, n_points_per_rev)", y.shape)
    return np.tensordot(y, synchronous_weights(y.shape[-2]), axes=([-2], [0]))


#: a line is fitted only where the revolutions see it move by at least this share of its power
#: (``1 - g^2``, ``g`` the tapered average's gain at its order): closer to a bin it is
#: indistinguishable from that bin's own content, and the bin is removed instead
LINE_MOTION_MIN = 0.02


def without_lines(y, orders):
    """An angle-domain record without the lines at the (non-integer) shaft orders ``orders``: each
    line's amplitude and phase fitted over the whole record and the line subtracted.

    A line ``o`` orders from the nearest integer passes the synchronous average with the taper's
    gain near ``o``, and what the average keeps of it is one revolution of a sinusoid that does
    not close on itself: its DFT leaks into every order of the TSA as ``sin(pi d) / (pi (m -
    o))``. Removing the nearest order from the TSA leaves the rest (a planetary-mesh harmonic
    0.07 orders off order 106 of shaft B leaves 2-3 % of its amplitude at orders 105 and 107,
    more than 0.5 % out to 103 and 109, ...: 5-60 mg in the healthy gear-side difference signal,
    up to 10 times the averaged noise; ``tests/indicators/test_order_tracking.py``). Across the
    revolutions, though, the line's phase advances by ``2 pi o`` per revolution, while every
    synchronous component repeats: the revolutions' deviations from their tapered mean are
    regressed (weighted by the taper) on the lines' own deviations, which identifies each line
    apart from the synchronous content, and the fitted lines are subtracted from every
    revolution. Lines the revolutions barely see move (:data:`LINE_MOTION_MIN`) are
    left to the caller (they sit on a bin: remove that order from the TSA).

    Parameters
    ----------
    y : array_like, shape (..., R, P)
        Angle-domain record (:func:`angle_domain`), any unit.
    orders : array_like of float
        The lines' orders, known from the kinematics, in (0, P/2).

    Returns
    -------
    ndarray, shape (..., R, P)
        Unit of ``y``.
    """
    y = np.asarray(y, float)
    if y.ndim < 2:
        raise InputError("y", "must have shape (..., n_revs, n_points_per_rev)", y.shape)
    r, p = y.shape[-2:]
    o = np.asarray(orders, float).ravel()
    o = o[(o > 0) & (o < p / 2)]
    w = synchronous_weights(r)
    gain = np.abs(np.exp(2j * np.pi * np.outer(o, np.arange(r))) @ w)
    o = o[1.0 - gain**2 > LINE_MOTION_MIN]
    if not o.size:
        return y
    # Each basis function is separable in revolution r and angle theta: the line is
    # e(r) s(theta), e = exp(2 pi i o r), s = exp(2 pi i o theta), and its deviation from the
    # tapered mean is z(r) s(theta), z = e - sum_r w_r e. The real basis (Re, Im of z s for each
    # line) is sum_k F[r, a, k] S[theta, a, k], so the weighted normal equations need only
    # R x P products with S, never the R P x 2L basis itself. The deviations' right-hand side
    # needs no mean: sum_r w_r z(r) = 0.
    rot = np.exp(2j * np.pi * np.outer(np.arange(r), o))  # (R, L)
    z = rot - (w @ rot)
    s = np.exp(2j * np.pi * np.outer(np.arange(p) / p, o))  # (P, L)

    def factors(c):  # Re(c s) = Re c Re s - Im c Im s;  Im(c s) = Re c Im s + Im c Re s
        return np.stack([np.concatenate([c.real, c.real], axis=1),
                         np.concatenate([-c.imag, c.imag], axis=1)], axis=-1)  # (R, 2L, 2)

    angle = np.stack([np.concatenate([s.real, s.imag], axis=1),
                      np.concatenate([s.imag, s.real], axis=1)], axis=-1)  # (P, 2L, 2)
    f_dev, f_line = factors(z), factors(rot)
    gram = np.einsum("akbj,akbj->ab", np.einsum("r,rak,rbj->akbj", w, f_dev, f_dev),
                     np.einsum("pak,pbj->akbj", angle, angle))
    flat = y.reshape(-1, r, p)
    proj = (flat.reshape(-1, p) @ angle.reshape(p, -1)).reshape(flat.shape[0], r, *angle.shape[1:])
    rhs = np.einsum("r,rak,crak->ca", w, f_dev, proj)
    coef = rhs @ np.linalg.pinv(gram, rcond=1e-10).T  # (M, 2L)
    lines = (coef[:, None, :, None] * f_line[None]).reshape(-1, angle[0].size)
    return (flat - (lines @ angle.reshape(p, -1).T).reshape(flat.shape)).reshape(y.shape)


@lru_cache(maxsize=8)
def _hann(n: int) -> np.ndarray:
    w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)  # periodic (DFT-even)
    w.setflags(write=False)
    return w


def order_spectrum(x_angle):
    """Single-sided amplitude spectrum per shaft order of an angle-domain record.

    The ``R`` revolutions (``R P`` samples) are taken as one record, Hann-windowed (periodic form)
    and transformed: ``amp_k = c_k |sum_n w_n y_n exp(-2 pi i k n / (R P))| / sum_n w_n``,
    ``c_k = 2`` except at order 0 and the Nyquist order, where ``c_k = 1``. Bin ``k`` is order
    ``k / R`` (resolution ``1/R``); a cosine of amplitude ``A`` at an integer order ``m`` reads
    ``amp[m R] = A`` exactly (and ``A/2`` at the neighbouring bins, the Hann main lobe).

    Parameters
    ----------
    x_angle : array_like, shape (..., n_revs, n_points_per_rev)
        Angle-domain record (:func:`angle_domain`), any unit.

    Returns
    -------
    orders : ndarray, shape (R P // 2 + 1,)
        Shaft order of each bin.
    amp : ndarray, shape (..., R P // 2 + 1)
        Amplitude, unit of ``x_angle``.
    """
    a = _as_signal(x_angle, "x_angle", min_len=1)
    if a.ndim < 2:
        raise InputError("x_angle", "must have shape (..., n_revs, n_points_per_rev)", a.shape)
    r, p = a.shape[-2:]
    y = a.reshape(a.shape[:-2] + (r * p,))
    w = _hann(r * p)
    amp = np.abs(np.fft.rfft(y * w, axis=-1)) / w.sum()
    amp[..., 1:] *= 2.0
    if (r * p) % 2 == 0:
        amp[..., -1] /= 2.0
    return np.arange(amp.shape[-1]) / r, amp


#: relative spread (std) of the revolutions' speeds below which the synchronous average is the plain
#: mean: the regime-induced modulation is then negligible, and a regression on tach timing noise
#: would only add variance
REGIME_SPREAD_MIN = 2e-4


def revolution_regime(times, points):
    """Each averaged revolution's mean speed (rev/s) and its rate of change (rev/s^2), from the
    times of ``points`` uniform angles per revolution (:func:`revolution_times`, the tachometer's
    angle model, the revolutions :func:`angle_domain` resamples).

    Parameters
    ----------
    times : ndarray, shape (n_revs * points,)
    points : int
        Angles per revolution, >= 2.

    Returns
    -------
    speed, rate : ndarray, shape (n_revs,)
    """
    q = _positive_int(points, "points", minimum=2)
    t = np.asarray(times, float).reshape(-1, q)
    # over each revolution's first (q - 1) / q: the last revolution's end may lie outside the
    # angle model's span
    speed = (1 - 1 / q) / (t[:, -1] - t[:, 0])
    mid = 0.5 * (t[:, -1] + t[:, 0])
    rate = np.gradient(speed, mid) if speed.size > 1 else np.zeros_like(speed)
    return speed, rate


def regime_synchronous_average(y, speed, rate):
    """Synchronous average of revolutions recorded at a varying speed, without the rate-induced seam.

    A line whose amplitude changes with the speed drifts within each revolution; the plain average
    of such revolutions is a ramp across the revolution with a step at its start (the net drift over
    the averaged span / R): deterministic content at every order, impulsive, which the difference
    signal (FM4, M6A, M8A) takes for a fault. As in the generalised synchronous average for
    cyclo-non-stationary signals (Abboud, Antoni, Sieg-Zieba & Eltabach 2016, who model the
    synchronous part's order amplitudes as smooth functions of the regime), each order's complex
    amplitude per revolution is regressed on the revolution's regime,
    ``Y_r = a + b u_r + c (u_r^2 - <u^2>) + v_r (d + e u_r + f u_r^2)``, ``u`` the relative speed
    deviation and ``v`` the relative rate per revolution, and the average is ``a``: the revolutions'
    mean at a steady regime (``v = 0``). The speed terms are centred (``<.>`` the mean in the
    taper's weights below), so the lines keep the revolutions' mean amplitude (as the plain mean;
    evaluating at ``u = 0`` as well would give the
    constant-speed signal, but extrapolating a sine's ``u^2`` to 0 costs 1.7x the noise). The same
    regression holds at every order and angle, so it is a fixed weighting of the revolutions; it is
    weighted by the taper of :func:`synchronous_weights` (weighted least squares), so the
    non-synchronous lines stay suppressed as in the constant-speed average. Below
    :data:`REGIME_SPREAD_MIN` of speed spread it is :func:`synchronous_average` (bit-identical).

    Parameters
    ----------
    y : ndarray, shape (..., R, P)
        Angle-domain record (:func:`angle_domain`).
    speed, rate : ndarray, shape (R,)
        :func:`revolution_regime` (any consistent units).

    Returns
    -------
    ndarray, shape (..., P)
    """
    y = np.asarray(y, float)
    speed, rate = np.asarray(speed, float), np.asarray(rate, float)
    r = y.shape[-2]
    if speed.shape != (r,) or rate.shape != (r,):
        raise InputError("speed", f"needs one value per revolution ({r})", speed.shape)
    w = synchronous_weights(r)
    mean = np.sum(w * speed)
    u = speed / mean - 1.0
    if u.std() < REGIME_SPREAD_MIN or r < 8:
        return synchronous_average(y)
    v = rate / (mean * mean)  # relative change per revolution
    u2 = u * u - np.sum(w * u * u)  # centred in the taper's weighting, as u
    x = np.column_stack([np.ones(r), u, u2, v, u * v, u * u * v])
    # the same regression for every order and angle: the intercept is a fixed weighting of the
    # revolutions, applied in the angle domain directly
    sw = np.sqrt(w)
    coef = np.linalg.pinv(x * sw[:, None])[0] * sw  # (R,), weighted least squares
    return np.tensordot(y, coef, axes=([-2], [0]))
