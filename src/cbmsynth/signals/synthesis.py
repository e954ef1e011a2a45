"""Closed-form synthesis of exactly periodic signals (sums of harmonics) and measurement noise."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

STANDARD_GRAVITY = 9.80665  # m/s^2 per g


def time_vector(fs_hz: float, n_samples: int) -> np.ndarray:
    """(n_samples,) sample times, s.

    Parameters
    ----------
    fs_hz : float
        Sampling rate, Hz.
    n_samples : int
        Number of samples.

    Returns
    -------
    ndarray, shape (n_samples,)
        ``n / fs_hz``, s.
    """
    return np.arange(n_samples) / fs_hz


def phasors(freqs_hz, fs_hz: float, n_samples: int) -> np.ndarray:
    """``exp(i 2 pi f t_n)`` for each frequency, (n_h, n_samples) complex128.

    Computed as the product of a short inner block and a coarse outer grid,
    ``exp(i w (m B + j) dt) = exp(i w m B dt) exp(i w j dt)``: about 2 sqrt(n) complex exponentials
    and n multiplications per line instead of n exponentials, with the same accuracy (~1e-15).

    Parameters
    ----------
    freqs_hz : array_like, shape (n_h,)
        Line frequencies, Hz.
    fs_hz : float
        Sampling rate, Hz.
    n_samples : int
        Number of samples.

    Returns
    -------
    ndarray of complex128, shape (n_h, n_samples)
        The phasors.
    """
    f = np.asarray(freqs_hz, float)[:, None]
    block = max(1, int(np.ceil(np.sqrt(n_samples))))
    n_outer = -(-n_samples // block)
    inner = np.exp(2j * np.pi * f * (np.arange(block) / fs_hz))
    outer = np.exp(2j * np.pi * f * (np.arange(n_outer) * block / fs_hz))
    grid = outer[:, :, None] * inner[:, None, :]
    return grid.reshape(f.shape[0], -1)[:, :n_samples]


def harmonic_sum(amplitudes, basis_real, basis_imag) -> np.ndarray:
    """``Re sum_k A[..., k] exp(i w_k t)`` from the phasors' real and imaginary parts.

    amplitudes (..., n_h) complex; basis_real, basis_imag (n_h, n_t) float (contiguous, for BLAS)
    -> (..., n_t).

    Parameters
    ----------
    amplitudes : array_like of complex, shape (..., n_h)
        Complex line amplitudes ``A``.
    basis_real, basis_imag : ndarray, shape (n_h, n_t)
        Real and imaginary parts of :func:`phasors`.

    Returns
    -------
    ndarray, shape (..., n_t)
        The real signal, in the amplitudes' unit.
    """
    a = np.asarray(amplitudes)
    return a.real @ basis_real - a.imag @ basis_imag


def channel_noise(seed: int, n_channels: int, n_samples: int, rms) -> np.ndarray:
    """Gaussian noise (n_channels, n_samples) float32, channel ``c`` drawn from
    ``SeedSequence([seed, c])``, so each channel's noise depends only on the case seed and its own
    index (not on how many channels or cases are drawn alongside).

    Parameters
    ----------
    seed : int
        Case seed.
    n_channels, n_samples : int
        Output shape.
    rms : float or array_like, shape (n_channels,)
        Rms of each channel's noise (the output's unit, e.g. m/s^2).

    Returns
    -------
    ndarray of float32, shape (n_channels, n_samples)
        White Gaussian noise.
    """
    rms = np.broadcast_to(np.asarray(rms, float), (n_channels,))
    out = np.empty((n_channels, n_samples), np.float32)
    for c in range(n_channels):
        rng = np.random.default_rng(np.random.SeedSequence([int(seed), c]))
        rng.standard_normal(n_samples, dtype=np.float32, out=out[c])
        out[c] *= np.float32(rms[c])
    return out


def order_phasors(orders, angle, out=None) -> np.ndarray:
    """``exp(i rho_k phi(t))`` for orders ``rho`` (n_lines,) of an angle ``phi`` (n,) rad, as its
    real and imaginary parts (2, n_lines, n). Orders that are integer multiples of the smallest one
    (mesh harmonics) come as powers of one exponential: n complex multiplications per line instead
    of n exponentials (round-off grows like k eps, ~1e-15).

    Parameters
    ----------
    orders : array_like, shape (n_lines,)
        Line orders ``rho`` of the angle.
    angle : array_like, shape (n,)
        The angle ``phi`` at each sample, rad.
    out : ndarray, shape (2, n_lines, n), optional
        Where to write them (any float dtype, e.g. float32 for a single-precision product).

    Returns
    -------
    ndarray, shape (2, n_lines, n)
        The phasors' real and imaginary parts (``out`` if given).
    """
    rho = np.asarray(orders, float)
    phi = np.asarray(angle, float)
    out = np.empty((2, rho.size, phi.size)) if out is None else out
    if rho.size == 0:
        return out
    base = rho.min()
    mult = rho / base if base > 0 else np.full(rho.shape, np.nan)
    integer = np.abs(mult - np.rint(mult)) < 1e-12
    if base > 0 and np.all(integer) and np.rint(mult).max() <= 64:
        e1 = np.exp(1j * base * phi)
        powers = {1: e1}
        for m in range(2, int(np.rint(mult).max()) + 1):
            powers[m] = powers[m - 1] * e1
        for k, m in enumerate(np.rint(mult).astype(int)):
            out[0, k], out[1, k] = powers[m].real, powers[m].imag
    else:
        for k, r in enumerate(rho):
            e = np.exp(1j * r * phi)
            out[0, k], out[1, k] = e.real, e.imag
    return out


def comb_sum(amplitudes, index, step_rad: float, n_samples: int) -> np.ndarray:
    """``Re sum_l A[..., l] exp(i q_l theta n)``, n = 0..n_samples-1, for lines on a comb: integer
    multiples ``q`` (index, (n_lines,) >= 0) of one angle step ``theta`` per sample (rad).

    The sum is a polynomial in ``exp(i theta n)`` evaluated on equally spaced points of the unit
    circle: a chirp-z transform (Bluestein; ``scipy.signal.czt``), ``O((q_max + n) log)`` instead of
    ``n`` operations per line (round-off ~1e-9 of the largest line for 10^4 comb orders).

    amplitudes (..., n_lines) complex -> (..., n_samples) float64.

    Parameters
    ----------
    amplitudes : array_like of complex, shape (..., n_lines)
        Complex line amplitudes ``A``.
    index : array_like of int, shape (n_lines,)
        Comb multiple ``q`` of each line (>= 0).
    step_rad : float
        Comb angle step per sample ``theta``, rad.
    n_samples : int
        Number of samples.

    Returns
    -------
    ndarray of float64, shape (..., n_samples)
        The real signal, in the amplitudes' unit.
    """
    a = np.asarray(amplitudes, complex)
    q = np.asarray(index, np.intp)
    dense = np.zeros(a.shape[:-1] + (int(q.max()) + 1 if q.size else 1,), complex)
    np.add.at(dense, (..., q), a)
    return _chirp_z(dense.shape[-1], int(n_samples), float(step_rad))(dense, axis=-1).real


@lru_cache(maxsize=4)
def _chirp_z(n_in: int, n_out: int, step_rad: float):
    """The chirp-z transform's precomputed chirps (shared by the cases of one speed)."""
    from scipy.signal import CZT

    return CZT(n_in, m=n_out, w=np.exp(1j * step_rad), a=1.0)


def comb_phasors(index, angle, out=None) -> np.ndarray:
    """``exp(i q_l angle)`` for integer comb multiples ``q`` (n_lines,) of a per-sample ``angle``
    (n,) rad, as real and imaginary parts (2, n_lines, n), by multiplying up from the smallest
    ``q`` with one cached exponential per distinct gap between consecutive sorted ``q`` (round-off
    grows like sqrt(lines) eps).

    Parameters
    ----------
    index : array_like of int, shape (n_lines,)
        Comb multiples ``q``.
    angle : array_like, shape (n,)
        Comb angle at each sample, rad.
    out : ndarray, shape (2, n_lines, n), optional
        Where to write them (any float dtype).

    Returns
    -------
    ndarray, shape (2, n_lines, n)
        The phasors' real and imaginary parts, in the order of ``index`` (``out`` if given).
    """
    q = np.asarray(index, np.intp)
    phi = np.asarray(angle, float)
    out = np.empty((2, q.size, phi.size)) if out is None else out
    if q.size == 0:
        return out
    order = np.argsort(q, kind="stable")
    gaps: dict[int, np.ndarray] = {}
    cur = np.exp(1j * q[order[0]] * phi)
    out[0, order[0]], out[1, order[0]] = cur.real, cur.imag
    for prev, i in zip(order[:-1], order[1:], strict=True):
        g = int(q[i] - q[prev])
        if g not in gaps:
            gaps[g] = np.exp(1j * g * phi)
        cur = cur * gaps[g]
        out[0, i], out[1, i] = cur.real, cur.imag
    return out
