"""Shared numerics: single-threaded BLAS for reproducibility (BLAS / LAPACK results depend, in the
last bits, on their thread count, so everything that writes a catalog runs single-threaded and
parallelises over worker processes), the allocator setting of a worker process, and cubic
interpolation on uniform grids."""

from __future__ import annotations

import contextlib
import sys
from functools import lru_cache

import numpy as np

#: glibc ``mallopt`` parameters (malloc.h)
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
#: arrays below this come from the heap, not from a fresh mmap: glibc's own ceiling for its
#: adaptive threshold on 64-bit (``DEFAULT_MMAP_THRESHOLD_MAX``)
HEAP_ARRAY_BYTES = 32 << 20


@lru_cache(maxsize=1)
def _controller():
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@contextlib.contextmanager
def single_threaded():
    """Run BLAS / OpenMP with one thread: bit-identical results whatever the machine's defaults.

    A context manager (threadpoolctl): the thread limit holds inside the ``with`` block only.

    Yields
    ------
    None
    """
    with _controller().limit(limits=1):
        yield


@lru_cache(maxsize=1)
def keep_large_arrays_on_the_heap() -> bool:
    """Serve arrays up to :data:`HEAP_ARRAY_BYTES` from the heap and keep up to twice that free
    at its top (glibc only; once per process, for the sweep's worker processes).

    A case allocates dozens of 0.1-2 MB temporaries. With glibc's defaults each one starts as an
    mmap (page faults on first touch, munmap on free) until its adaptive threshold catches up;
    a Dask nanny's ``MALLOC_TRIM_THRESHOLD_=65536`` freezes that threshold at 128 KiB for good,
    which made every Dask worker, ours or a user's ``dask worker``, 2.2x slower than a plain
    process (``make bench``, generate_parallel). Fixed at the adaptive ceiling, a worker runs as
    fast in any environment as a plain process. The cost: up to 64 MiB of freed memory a worker
    keeps rather than returns to the system. Allocation does not change any computed value.

    Returns
    -------
    bool
        Whether the setting took (False off glibc).
    """
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        mallopt = ctypes.CDLL("libc.so.6").mallopt
    except (OSError, AttributeError):  # musl or another C library: keep its defaults
        return False
    return bool(mallopt(_M_MMAP_THRESHOLD, HEAP_ARRAY_BYTES)
                and mallopt(_M_TRIM_THRESHOLD, 2 * HEAP_ARRAY_BYTES))


def lagrange4_weights(frac) -> np.ndarray:
    """Weights (4, n) of the cubic through nodes -1, 0, 1, 2 at ``frac`` in [0, 1) (4th-order
    accurate; used to interpolate responses between speed nodes).

    Parameters
    ----------
    frac : float or array_like, shape (n,)
        Position(s) between nodes 0 and 1, in node units.

    Returns
    -------
    numpy.ndarray, shape (4, n)
        The weights of nodes -1, 0, 1, 2 (each column sums to 1); shape (4,) for a scalar
        ``frac``.
    """
    f = np.asarray(frac, float)
    fm1, fp1, fm2 = f - 1.0, f + 1.0, f - 2.0
    return np.stack(
        [-f * fm1 * fm2 / 6.0, fp1 * fm1 * fm2 / 2.0, -fp1 * f * fm2 / 2.0, fp1 * f * fm1 / 6.0]
    )


def interpolate_nodes(nodes, position) -> np.ndarray:
    """Cubic (4-point Lagrange) interpolation of values on a uniform grid.

    nodes (n_nodes, ...) complex or float, position (n,) in node units with
    ``1 <= position <= n_nodes - 2`` -> (n, ...).

    Parameters
    ----------
    nodes : numpy.ndarray, shape (n_nodes, ...)
        Values (float or complex) on the uniform grid, the grid along axis 0; ``n_nodes >= 4``.
    position : array_like, shape (n,)
        Where to interpolate, in node units (node ``i`` at ``i``), with
        ``1 <= position <= n_nodes - 2``; outside, the end cubics extrapolate.

    Returns
    -------
    numpy.ndarray, shape (n, ...)
        The interpolated values.
    """
    pos = np.asarray(position, float)
    base = np.clip(np.floor(pos).astype(np.intp), 1, nodes.shape[0] - 3)
    w = lagrange4_weights(pos - base)
    shape = (-1,) + (1,) * (nodes.ndim - 1)
    out = w[0].reshape(shape) * np.take(nodes, base - 1, axis=0)
    for j in range(1, 4):
        out += w[j].reshape(shape) * np.take(nodes, base + j - 1, axis=0)
    return out
