"""The shared lattice of speed nodes: accuracy of the cubic between its nodes, the fallback where it
is too coarse, its memory bound, and that a record's bits do not depend on what came before."""

import numpy as np
import pytest

from cbmsynth.numerics import interpolate_nodes
from cbmsynth.signals.case import Case
from cbmsynth.signals.speed_lattice import (
    BLOCK,
    LATTICE_STEP,
    NODE_TOLERANCE,
    SpeedLattice,
    lattice_step,
)
from helpers import SHAFT_CHANNELS


def _resonance(zeta, w_n=600.0):
    """at(speeds) -> (n, 2): a damped mode's receptance and its derivative in speed."""
    pole = complex(-zeta * w_n, w_n * np.sqrt(1 - zeta**2))

    def at(w):
        s = 1j * np.asarray(w, float)
        return np.stack([1.0 / (s - pole), 1.0 / (s - pole) ** 2], axis=-1)

    return at


def test_the_lattice_step_is_fixed_per_octave():
    assert lattice_step(600.0) == LATTICE_STEP * 512
    assert lattice_step(512.0) == lattice_step(1023.9) == lattice_step(700.0)
    assert lattice_step(1024.0) == 2 * lattice_step(1000.0)
    # as fine as the span grid's 5e-4 of the speed, or finer
    for w in (512.0, 700.0, 1023.0):
        assert 0.25 * LATTICE_STEP <= lattice_step(w) / w <= LATTICE_STEP


def test_nodes_cover_the_span_and_interpolate_a_two_percent_resonance():
    """A mode with 2 % damping at the middle of the span: the cubic between the lattice's nodes
    matches the exact response at 500 random speeds to NODE_TOLERANCE of its peak."""
    at = _resonance(0.02)
    lattice = SpeedLattice()
    w_lo, w_hi = 590.0, 612.0
    nodes, step, w_first = lattice.nodes("mode", at, w_lo, w_hi)
    assert step == lattice_step(w_lo)
    assert w_first <= w_lo - step and w_first + (nodes.shape[0] - 2) * step >= w_hi
    assert np.isclose(w_first / step, round(w_first / step))  # on the lattice
    w = np.random.default_rng(3).uniform(w_lo, w_hi, 500)
    got = interpolate_nodes(nodes, (w - w_first) / step)
    exact = at(w)
    assert np.all(np.abs(got - exact) <= NODE_TOLERANCE * np.abs(exact).max(axis=0))


def test_a_span_the_lattice_cannot_resolve_gets_its_own_refined_grid():
    """A mode with 0.05 % damping is sharper than the lattice: the nodes come from the record's own
    grid, halved until the cubic passes (a finer step, off the lattice), still within tolerance."""
    at = _resonance(0.0005)
    lattice = SpeedLattice()
    w_lo, w_hi = 597.0, 603.0
    nodes, step, w_first = lattice.nodes("sharp", at, w_lo, w_hi)
    assert step < lattice_step(w_lo)
    w = np.linspace(w_lo, w_hi, 2001)
    got = interpolate_nodes(nodes, (w - w_first) / step)
    assert np.all(np.abs(got - at(w)) <= 2 * NODE_TOLERANCE * np.abs(at(w)).max(axis=0))


def test_nodes_do_not_depend_on_what_was_computed_before():
    """Blocks are computed whole and always alike: a span's nodes are bit-identical on a fresh
    lattice and on one that computed (and evicted) other spans first."""
    at = _resonance(0.02)
    fresh = SpeedLattice().nodes("mode", at, 601.3, 604.9)
    used = SpeedLattice(max_bytes=2 * BLOCK * 2 * 2 * 16)  # room for one block
    for lo, hi in ((560.0, 575.0), (600.0, 603.0), (630.0, 640.0)):
        used.nodes("mode", at, lo, hi)
    again = used.nodes("mode", at, 601.3, 604.9)
    assert fresh[1:] == again[1:]
    assert np.array_equal(fresh[0], again[0])


def test_the_lattice_keeps_to_its_memory_bound():
    at = _resonance(0.02)
    block_bytes = 2 * BLOCK * 2 * 16  # values and mid-values, 2 complex per speed
    lattice = SpeedLattice(max_bytes=3 * block_bytes)
    for lo in np.arange(520.0, 1000.0, 20.0):
        lattice.nodes("mode", at, lo, lo + 5.0)
        assert lattice._bytes <= 3 * block_bytes
    assert len(lattice._blocks) == 3


@pytest.fixture(scope="module")
def sim(model4, one_blas_thread):
    from cbmsynth.signals.simulate import Simulator

    return Simulator(model4, SHAFT_CHANNELS)


def test_a_varying_record_is_bit_identical_whatever_the_simulator_did_before(model4, sim):
    """The catalog's reproducibility: a record at a varying speed from a fresh simulator equals
    the same record after others whose spans share its lattice blocks."""
    from cbmsynth.signals.simulate import Simulator

    jitter = {"speed_fluctuation_pct": 0.5, "speed_fluctuation_hz": 2.0}
    case = Case.from_dict({"input_speed_rpm": 6010.0, "profile": jitter, "seed": 4,
                           "input_torque_nm": 300.0})
    for speed, torque in ((6000.0, 350.1), (6025.0, 200.0)):
        sim.clean(Case.from_dict({"input_speed_rpm": speed, "profile": jitter, "seed": 9,
                                  "input_torque_nm": torque}))
    after = sim.clean(case)[0]
    fresh = Simulator(model4, SHAFT_CHANNELS).clean(case)[0]
    assert np.array_equal(after, fresh)
