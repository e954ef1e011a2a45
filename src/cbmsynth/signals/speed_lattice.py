"""The lines' responses on a fixed lattice of input speeds, computed once and shared by every record.

A record at a varying speed needs each line's steady state and sweep term at every speed it passes
through, cubic between speed nodes (:func:`~cbmsynth.numerics.interpolate_nodes`). Nodes placed on
each record's own span are computed anew for every record; in a sweep where every case has its own
speed, and its FE2 baseline its own fluctuation, that cost oh58c's planetary lines 9 ms of a
~25 ms record (0.9 ms on a warm lattice; 3 shaft channels). Here the nodes
sit on a lattice that does not depend on the record: speed ``k h``, ``h = LATTICE_STEP 2^e`` with
``2^e <= w_lo < 2^(e+1)`` (so ``h / w`` is 2.5e-4 to 5e-4: as fine as the 5e-4 of a span's own grid,
1/40 of a 2 % half-power bandwidth), and any record whose span lies on them reuses them.

Nodes are computed in aligned blocks of ``BLOCK`` consecutive ``k``, always with the same speeds
in one call, so a node's bits do not depend on which records came before (BLAS may round a batch
differently from a single evaluation): a catalog stays bit-identical on one worker or many.

Every use checks the cubic at the mid-points of the intervals it reads against the exact values
there (also kept per block) to ``NODE_TOLERANCE`` of each line's largest value over the span; a
span that fails (a mode sharper than the lattice resolves) falls back to the record's own grid,
refined until it passes (:func:`span_nodes`).
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from ..numerics import interpolate_nodes

#: lattice step per unit of the octave's lower speed (rad/s per rad/s)
LATTICE_STEP = 5e-4
#: nodes computed together (aligned on multiples of BLOCK)
BLOCK = 16
#: relative accuracy of the cubic between speed nodes, at every mid-node
NODE_TOLERANCE = 1e-5


def span_nodes(at, w_lo: float, w_hi: float):
    """The steady-state response and the sweep term of each line, ``at(speeds) -> (n_speeds, ...)``,
    on a uniform grid of input speeds covering [w_lo, w_hi] (one node beyond each end for the
    cubic), refined until the cubic between nodes is within ``NODE_TOLERANCE`` of the exact values
    at every mid-node.

    Parameters
    ----------
    at : callable
        ``at(speeds (n,) rad/s) -> (n, ...)`` complex.
    w_lo, w_hi : float
        The span, rad/s.

    Returns
    -------
    nodes : ndarray, shape (n_nodes, ...)
        The values on the grid.
    step : float
        The grid step, rad/s.
    w_first : float
        The first node's speed, rad/s.

    Raises
    ------
    ArithmeticError
        If 12 halvings of the step do not reach the tolerance.
    """
    span = max(w_hi - w_lo, 1e-9 * w_hi)
    step = LATTICE_STEP * 0.5 * (w_lo + w_hi)
    for _ in range(12):
        n_nodes = int(np.ceil(span / step)) + 4
        grid = w_lo - step + step * np.arange(n_nodes)
        nodes, exact = at(grid), at(grid[1:-2] + 0.5 * step)
        if _within_tolerance(nodes, exact):
            return nodes, step, grid[0]
        step *= 0.5
    raise ArithmeticError("the response could not be interpolated between speed nodes")


def _within_tolerance(nodes, mids) -> bool:
    """Whether the cubic through ``nodes`` (n, ...) matches ``mids`` (n - 3, ...), the exact values
    half-way between nodes 1..n-2, to NODE_TOLERANCE of each component's largest node value."""
    approx = interpolate_nodes(nodes, np.arange(1, nodes.shape[0] - 2) + 0.5)
    scale = np.abs(nodes).max(axis=0, keepdims=True)
    return bool(np.all(np.abs(approx - mids) <= NODE_TOLERANCE * scale))


def lattice_step(w_lo: float) -> float:
    """The lattice step (rad/s) of a span starting at ``w_lo`` rad/s (> 0).

    Parameters
    ----------
    w_lo : float
        The span's lowest speed, rad/s.

    Returns
    -------
    float
        ``LATTICE_STEP 2^floor(log2 w_lo)``, rad/s.
    """
    return LATTICE_STEP * 2.0 ** np.floor(np.log2(w_lo))


class SpeedLattice:
    """Speed nodes shared between records (module docstring), kept up to ``max_bytes``.

    Parameters
    ----------
    max_bytes : int
        Most bytes of node values held; the blocks used longest ago are dropped first.
    """

    def __init__(self, max_bytes: int = 64 << 20):
        self.max_bytes = int(max_bytes)
        self._blocks: OrderedDict[tuple, tuple[np.ndarray, np.ndarray]] = OrderedDict()
        self._bytes = 0

    def nodes(self, key, at, w_lo: float, w_hi: float):
        """The nodes covering [w_lo, w_hi] of the lines ``key``.

        Parameters
        ----------
        key : hashable
            What ``at`` computes (the same key must always mean the same function).
        at : callable
            ``at(speeds (n,) rad/s) -> (n, ...)``: the values at those speeds.
        w_lo, w_hi : float
            The record's span, rad/s (0 < w_lo <= w_hi).

        Returns
        -------
        nodes : ndarray, shape (n_nodes, ...)
            The values on the nodes.
        step : float
            The node step, rad/s.
        w_first : float
            The first node's speed, rad/s.
        """
        h = lattice_step(w_lo)
        k0 = int(np.floor(w_lo / h)) - 1
        k1 = int(np.ceil(w_hi / h)) + 1  # nodes k0..k1: the cubic's positions lie in [1, n - 2]
        b0, b1 = k0 // BLOCK, k1 // BLOCK
        blocks = [self._block(key, h, b, at) for b in range(b0, b1 + 1)]
        lo = k0 - b0 * BLOCK
        n = k1 - k0 + 1
        nodes = np.concatenate([v for v, _ in blocks])[lo : lo + n]
        mids = np.concatenate([m for _, m in blocks])[lo + 1 : lo + n - 2]
        if _within_tolerance(nodes, mids):
            return nodes, h, k0 * h
        return span_nodes(at, w_lo, w_hi)

    def _block(self, key, h: float, b: int, at):
        """Values and mid-values (BLOCK, ...) of block ``b`` (nodes ``b BLOCK ..``), cached."""
        name = (key, h, b)
        got = self._blocks.get(name)
        if got is not None:
            self._blocks.move_to_end(name)
            return got
        k = b * BLOCK + np.arange(BLOCK)
        got = (at(k * h), at((k + 0.5) * h))
        size = got[0].nbytes + got[1].nbytes
        while self._blocks and self._bytes + size > self.max_bytes:
            _, old = self._blocks.popitem(last=False)
            self._bytes -= old[0].nbytes + old[1].nbytes
        self._blocks[name] = got
        self._bytes += size
        return got
