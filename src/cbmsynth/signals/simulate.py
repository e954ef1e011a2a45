"""Forced response of a model to its excitation lines, as accelerometer and tachometer signals.

Every excitation line is an order ``rho`` of the input-shaft angle ``phi(t)``. The signal of channel
``c`` is synthesised in the order domain, quasi-statically in the response:

    x_c(t) = g(t) Re sum_k H_ck(rho_k w(t)) F_k exp(i rho_k phi(t)),

``w`` the input speed, ``g = T(t)/T_mean`` the torque ripple (the mesh loads scale with torque), and
``H_ck`` the acceleration per unit load at the line's instantaneous frequency, from the exact
per-order modal response (:mod:`cbmsynth.solve.response`): one eigendecomposition per line order
gives the response at any speed, so a case with its own speed costs a few pole-residue sums. At
constant speed the sum is the exact steady state. With a varying speed ``H`` is the slowly-varying
(WKB) expansion to first order: the steady state plus the sweep term ``i w' sum_j R_j lambda_j /
(i w - lambda_j)^3`` of each mode (:meth:`~cbmsynth.solve.response.OrderResponse.sweep_term`).
The first-order term's relative size ``eps`` (:func:`~cbmsynth.solve.response.quasi_static_error`:
the line's frequency change during a mode's decay time against the mode's half-power bandwidth) is
reported per record; what is neglected is of order ``eps^2``. Against a direct time integration of
the equations of motion (``tests/signals/test_quasi_static.py``) a run-up 5,400 -> 6,060 rpm in 1 s
(``eps`` = 0.028) errs by 0.012 % of the rms at A (0.12 % at B; 0.6-1.7 % without the sweep term).
A record with ``eps`` above :data:`QUASI_STATIC_LIMIT` is refused. The torque ripple is applied
quasi-statically (its rate, at the mast orders, is far below every modal bandwidth).

The planetary meshes' lines (:mod:`~cbmsynth.signals.planetary_forcing`) are orders of the carrier
angle: they go through the unit's (or the nominal design's) response at any speed as one combined
load per mesh harmonic and are synthesised on their own comb of carrier orders. Casing channels
read the routes' source rows through the modal casing (:mod:`~cbmsynth.signals.casing_channels`);
a ring-gear channel also through its planet-pass window, which moves the planetary lines to the
carrier orders ``h Z_r + p``. The planetary gears' tooth faults
(:mod:`~cbmsynth.signals.planetary_fault`) take the same route on a comb of their own (``1 / D`` of
the carrier order), the ring-gear channels' window spreading them to ``q / D + p``. The casing's
modal factors follow the lines' instantaneous frequency quasi-statically (its modes, 2-4 % damped,
are far wider than any speed change in a record).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np
import xarray as xr

from .. import __version__
from ..errors import InputError
from ..model.build import Model
from ..numerics import interpolate_nodes
from ..solve.damping import damping_matrix
from ..solve.kinematics import kinematics
from ..solve.response import (
    SPEED_STEP,
    SpeedGrid,
    modal_basis,
    order_response,
    perturbed_basis,
    quasi_static_error,
)
from . import background
from .bearing_fault import spall_limit
from .bearing_response import (
    DEFECT_KINDS,
    bearing_fault_signal,
    bearing_geometry,
    bearing_of,
    planet_bearing_of,
    planet_bearing_signal,
    planet_bearing_vectors,
    radial_vectors,
)
from .case import CF_UNITS, Case, SignalSettings
from .casing import window
from .casing_channels import casing_channels
from .faults import format_faults
from .forcing import default_forcing
from .planetary_fault import check_planetary_fault, comb_denominator, planetary_fault_loads
from .planetary_forcing import planetary_forcing, stage_meshes
from .profile import torque_gain
from .sensors import select_channels
from .speed_lattice import SpeedLattice, span_nodes
from .synthesis import (
    STANDARD_GRAVITY,
    channel_noise,
    comb_phasors,
    comb_sum,
    harmonic_sum,
    order_phasors,
    phasors,
    time_vector,
)
from .tachometer import edge_times, waveform
from .tooth_fault import check_fault, tooth_fault_lines
from .unit import (
    Unit,
    bearing_energy_fractions,
    comb_step,
    draw_unit,
    nominal_unit,
    unit_excitations,
    unit_factors,
)

#: largest first-order (slowly-varying) term accepted, relative to the steady-state modal response:
#: the speed change of a line during a mode's decay time over the mode's half-power bandwidth (see
#: :func:`~cbmsynth.solve.response.quasi_static_error`); the neglected second-order term is then
#: ~1 % at most
QUASI_STATIC_LIMIT = 0.1
#: relative accuracy of the line amplitudes' linear interpolation in time between coarse-grid
#: points (checked on every record), of each line's largest amplitude: smooth errors at the grid
#: rate, sidebands 1e-4 below a line at most (between speed nodes: ``speed_lattice.NODE_TOLERANCE``)
TIME_TOLERANCE = 1e-4
#: input torque (N m) of the planetary loads' pattern (any: the loads scale with the torque)
PATTERN_TORQUE_NM = 100.0
#: at constant speed a comb of at most this many lines is summed directly on its (cached) phasors,
#: a longer one by the chirp-z transform (whose cost, ~2 ms a record at 25.6 kHz, does not grow
#: with the lines; 26 planetary lines directly: 0.4 ms with the phasors cached, ~2 ms without)
DIRECT_SUM_MAX_LINES = 32
#: a unit's modes above this multiple of the sampling rate (six times Nyquist) enter its response
#: as residual flexibility: within 1.5e-5 of the full model's response for oh58c at 25.6 kHz (2 x fs:
#: 1.3e-4), 1.5 x faster than all 189 modes
UNIT_MODE_CUTOFF = 3.0
#: the unit id of the nominal design on the comb route
NOMINAL = -1


@dataclass(frozen=True)
class _Lines:
    """A case's lines: input-shaft orders (all), which are kept (below Nyquist), the speed history,
    the coarse time grid (None at constant speed), the amplitude envelope ``amplitude_at(times) ->
    (m, ch, kept lines)`` without the torque ripple, the first-order term's size, and the constant
    amplitudes (ch, kept lines) at constant speed."""

    orders: np.ndarray
    keep: np.ndarray
    history: object
    grid: object
    amplitude_at: object
    quasi_static_error: float
    steady: np.ndarray | None
    comb_step: float | None = None
    ring: object = None  # ring(fs, n) -> (ch, n): a part synthesised in time, or None


@dataclass(frozen=True, eq=False)
class _UnitDynamics:
    """One gearbox unit as the simulator sees it: its draw, its perturbed modal basis, the index
    of every load path in ``load_vectors``, its channels' mounting gains, and the basis's response
    at any speed per sampling rate (:meth:`grid`)."""

    unit: Unit
    basis: object
    loads: dict
    load_vectors: np.ndarray
    rows: np.ndarray
    sensor_gain: np.ndarray
    grids: dict = field(default_factory=dict)

    def grid(self, fs_hz: float) -> SpeedGrid:
        """The response at any speed, modes above ``UNIT_MODE_CUTOFF * fs`` as residual
        flexibility."""
        if fs_hz not in self.grids:
            _bounded_put(self.grids, fs_hz, SpeedGrid(
                self.basis, self.load_vectors, self.rows, UNIT_MODE_CUTOFF * fs_hz), 2)
        return self.grids[fs_hz]


@dataclass(frozen=True)
class ResponseBasis:
    """Acceleration per unit load amplitude of each excitation line at one speed.

    ``accel[k, c]`` (m/s^2 per N): channel ``c`` response to a unit complex load on line ``k``.
    ``lines`` are (load name, harmonic) pairs; ``freqs_hz`` their frequencies, ``orders`` their
    orders of the input-shaft angle.

    Attributes
    ----------
    speed_rpm : float
        Input speed, rpm.
    freqs_hz : ndarray, shape (n_lines,)
        Line frequencies, Hz.
    lines : tuple of (str, int)
        ``(load name, harmonic)`` of each line.
    accel : ndarray of complex, shape (n_lines, n_channels)
        Acceleration per unit complex load, m/s^2 per N.
    orders : ndarray, shape (n_lines,)
        Line orders of the input-shaft angle.
    """

    speed_rpm: float
    freqs_hz: np.ndarray
    lines: tuple
    accel: np.ndarray
    orders: np.ndarray


class Simulator:
    """Simulates cases of one model; caches the damping matrix and the per-order modal responses.

    Parameters
    ----------
    model : Model
    channels : sequence of str, optional
        Channel names (default: the config's sensors).
    forcing : list of forcing models, optional
        Default: the config's mesh loads.
    planetary : list of planetary forcing models, optional
        Default: the config's planetary mesh loads (:mod:`~cbmsynth.signals.planetary_forcing`);
        ``[]`` leaves the planetary stage silent.

    Raises
    ------
    InputError
        If a channel name is unknown, or the forcing defines no mesh loads.

    Notes
    -----
    The response routes compute the shaft channels' rows and, after them, the casing channels'
    source rows (:mod:`~cbmsynth.signals.casing_channels`); :meth:`_outputs` turns those into the
    channels in their order.
    """

    def __init__(self, model: Model, channels=None, forcing=None, planetary=None):
        self.model = model
        self.channels = select_channels(model, channels)
        shaft = [c for c in self.channels if c.kind == "shaft"]
        self._shaft_index = [i for i, c in enumerate(self.channels) if c.kind == "shaft"]
        self._casing_index = [i for i, c in enumerate(self.channels) if c.kind == "casing"]
        self.casing = casing_channels(
            model, [self.channels[i].name for i in self._casing_index])
        self.rows = np.stack([c.row for c in shaft]
                             + ([] if self.casing is None else list(self.casing.rows)))
        self.forcing = default_forcing(model) if forcing is None else list(forcing)
        if not self.forcing:
            raise InputError("forcing", "the configuration defines no mesh loads")
        self.planetary = planetary_forcing(model) if planetary is None else list(planetary)
        self._meshes = stage_meshes(model) if self.planetary else None
        self._last_planetary: tuple | None = None
        self._last_planetary_faults: tuple | None = None
        self.damping = damping_matrix(model)
        self._responses: dict = {}
        self._modal = None
        self._phasor_cache: dict[tuple, tuple] = {}
        self._lattice = SpeedLattice()  # the lines' speed nodes, shared by every record
        self._node_cache: dict[tuple, tuple] = {}  # a record's own nodes (its parts share them)
        self._units: dict[int, _UnitDynamics] = {}
        self._last_lines: tuple | None = None
        stages = model.stages
        self.n_planets = stages[0].n_planets if stages else None
        # the main rotor turns with the planetary carrier (the mast); without a stage, the last shaft
        mast = stages[0].carrier_body if stages else model.config.shafts[-1].name
        self.mast_ratio = abs(model.spin_ratios.get(mast, 1.0))

    def _outputs(self, amp, freqs_hz, direct=None):
        """The channels' amplitudes (..., n_ch, L) from the routes' rows (..., n_rows, L): shaft
        channels as they are, casing channels through the casing's modes at the lines'
        frequencies ``freqs_hz`` (broadcastable to (..., L), Hz) with the loads' ``direct`` forces
        on the source rows (n_sources, L), N, or None."""
        if self.casing is None:
            return amp
        n_shaft = len(self._shaft_index)
        out = np.empty(amp.shape[:-2] + (len(self.channels), amp.shape[-1]), complex)
        out[..., self._shaft_index, :] = amp[..., :n_shaft, :]
        out[..., self._casing_index, :] = self.casing.fixed(amp[..., n_shaft:, :], freqs_hz, direct)
        return out

    def _mapped(self, amplitude_at, orders, history):
        """``amplitude_at(times)`` of the routes' rows -> of the channels (:meth:`_outputs`)."""
        if self.casing is None:
            return amplitude_at

        def at(times):
            freqs = orders[None, :] * history.speed(times)[:, None] / (2 * np.pi)
            return self._outputs(amplitude_at(times), freqs)

        return at

    def check(self, case: Case) -> None:
        """Refuse a case this model cannot simulate: another planet count, a fault its gears or
        bearings cannot carry (one-line InputError naming the field).

        Parameters
        ----------
        case : Case
            The case to check.

        Raises
        ------
        InputError
            If ``case.n_planets`` is not the model's, or a fault names a gear, tooth or bearing
            the model does not have (or a planetary fault without planetary forcing).
        """
        if self.n_planets is not None and case.n_planets != self.n_planets:
            raise InputError(
                "n_planets", f"the model was built with {self.n_planets} planets", case.n_planets
            )
        self.check_faults(case.faults)

    def check_faults(self, faults) -> None:
        """Refuse faults this model's gears or bearings cannot carry (:meth:`check`).

        Parameters
        ----------
        faults : tuple of Fault
            The faults (:func:`~cbmsynth.signals.faults.parse_faults`).

        Raises
        ------
        InputError
            Naming the fault (``faults.<i>``), as :meth:`check`.
        """
        for i, fault in enumerate(faults):
            if fault.is_planetary:
                if not self.planetary:
                    raise InputError(f"faults.{i}", "a planetary tooth fault needs the planetary "
                                     "stage as a source (its mesh loads, planetary_forcing)",
                                     fault.component)
                check_planetary_fault(self.model, fault, f"faults.{i}")
            elif fault.is_gear:
                check_fault(self.model, fault, f"faults.{i}")
            else:
                kind = DEFECT_KINDS[fault.type]
                limit = spall_limit(kind, bearing_geometry(self.model, fault, f"faults.{i}"))
                if fault.size * 1e-3 >= limit:
                    raise InputError(
                        f"faults.{i}.length",
                        f"must be shorter than {limit * 1e3:.4g} mm, the {kind} spacing of the "
                        "bearing's elements (two elements would be in the spall at once)",
                        f"{fault.size:g}mm",
                    )

    def excitations(self, case: Case):
        """The mesh-load excitations (:class:`~cbmsynth.signals.forcing.Excitation`) of every
        forcing model at the case's speed, torque and wear.

        Parameters
        ----------
        case : Case
            Operating point and wear.

        Returns
        -------
        list of Excitation
            One per load path and forcing model.
        """
        kin = kinematics(self.model, case.input_speed_rpm)
        return [e for f in self.forcing for e in f.excitations(self.model, case, kin)]

    def response(self, load: str, load_vector: np.ndarray, order: float):
        """The exact modal response of one line order along one load path (cached).

        Parameters
        ----------
        load : str
            Name of the load path (the cache key with ``order``).
        load_vector : ndarray, shape (n_dof,)
            Generalised load per newton (N, N m).
        order : float
            Line order of the input-shaft angle (> 0).

        Returns
        -------
        OrderResponse
            Poles and residues at the simulator's output rows
            (:func:`~cbmsynth.solve.response.order_response`).
        """
        key = (load, float(order))
        if key not in self._responses:
            if self._modal is None:  # one undamped modal basis shared by every order
                self._modal = modal_basis(self.model, self.damping)
            self._responses[key] = order_response(
                self.model, self.damping, float(order), load_vector, self.rows, basis=self._modal
            )
        return self._responses[key]

    def _line_responses(self, exc) -> list:
        return [self.response(e.load, e.load_vector, r) for e in exc for r in e.input_orders]

    def basis(self, case: Case, exc=None) -> ResponseBasis:
        """The response of every line at the case's (mean, or ramp-start) speed.

        Parameters
        ----------
        case : Case
            Operating point.
        exc : list of Excitation, optional
            The excitations; default :meth:`excitations` of ``case``.

        Returns
        -------
        ResponseBasis
            Acceleration per unit load of every line at every channel.
        """
        exc = self.excitations(case) if exc is None else exc
        speed = float(case.input_speed_rpm)
        orders = np.concatenate([e.input_orders for e in exc]).astype(float)
        freqs = orders * speed / 60.0
        accel = np.stack(
            [r.acceleration(f) for r, f in zip(self._line_responses(exc), freqs, strict=True)]
        )
        accel = self._outputs(accel.T, freqs).T
        lines = tuple((e.load, int(o)) for e in exc for o in e.orders)
        return ResponseBasis(speed, freqs, lines, accel, orders)

    def amplitudes(self, case: Case) -> tuple[ResponseBasis, np.ndarray]:
        """Complex acceleration amplitude of every line at every channel at the case's speed,
        (n_lines, n_ch), m/s^2 (the steady state at constant speed and torque).

        Parameters
        ----------
        case : Case
            Operating point, wear and faults.

        Returns
        -------
        basis : ResponseBasis
            The lines and their response per unit load.
        amplitudes : ndarray of complex, shape (n_lines, n_channels)
            Acceleration amplitudes, m/s^2.

        Raises
        ------
        InputError
            If the model cannot simulate the case (:meth:`check`).
        """
        self.check(case)
        exc = self.excitations(case)
        basis = self.basis(case, exc)
        amps = np.concatenate([e.amplitudes for e in exc])
        return basis, basis.accel * amps[:, None]

    def _phasors(self, freqs, fs_hz: float, n: int):
        key = (tuple(freqs.tolist()), fs_hz, n)
        if key not in self._phasor_cache:
            e = phasors(freqs, fs_hz, n)
            _bounded_put(
                self._phasor_cache,
                key,
                (np.ascontiguousarray(e.real), np.ascontiguousarray(e.imag)),
                4,
            )
        return self._phasor_cache[key]

    def unit_dynamics(self, unit_id: int) -> _UnitDynamics:
        """The gearbox ``unit_id`` of the model's design (cached, a few units at a time); -1 the
        nominal design (:func:`~cbmsynth.signals.unit.nominal_unit`).

        Parameters
        ----------
        unit_id : int
            Gearbox unit id (>= 0), or -1 for the nominal design.

        Returns
        -------
        _UnitDynamics
            The unit's draw, perturbed modal basis, load paths and sensor gains.
        """
        if unit_id not in self._units:
            if self._modal is None:
                self._modal = modal_basis(self.model, self.damping)
            config = self.model.config
            unit = nominal_unit(config) if unit_id == NOMINAL else draw_unit(config, unit_id)
            fractions = bearing_energy_fractions(self.model, self._modal)
            freq, damp = unit_factors(unit, fractions, self._modal.n)
            basis = perturbed_basis(self._modal, freq, damp)
            nominal_case = Case(n_planets=self.n_planets or 1)
            exc = self.excitations(nominal_case) + self._planetary_excitations(nominal_case)
            loads = {}
            for e in exc:
                loads.setdefault(e.load, (len(loads), e.load_vector))
            # each bearing's two radial directions: the load paths of its faults' forces
            for b in config.bearings:
                for d, v in enumerate(radial_vectors(self.model, b.node)):
                    loads[("bearing", b.name, d)] = (len(loads), v)
            # each planet bearing's radial and tangential directions, where its geometry is given
            if self.model.stages and config.planetary[0].planet_bearing is not None:
                for n, pair in enumerate(planet_bearing_vectors(self.model), start=1):
                    for d, v in enumerate(pair):
                        loads[("planet_bearing", n, d)] = (len(loads), v)
            names = [s.name for s in self.model.config.sensors]
            shaft = [self.channels[i] for i in self._shaft_index]
            gain = np.array([unit.sensor_gain[names.index(c.name)] if c.name in names else 1.0
                             for c in shaft] + [1.0] * (self.rows.shape[0] - len(shaft)))
            _bounded_put(
                self._units, unit_id,
                _UnitDynamics(unit, basis, {k: i for k, (i, _) in loads.items()},
                              np.stack([v for _, v in loads.values()]), self.rows, gain), 16,
            )
        return self._units[unit_id]

    @staticmethod
    def _comb_unit(case: Case) -> int | None:
        """The unit whose comb carries the case's lines: its own, the nominal design's for a
        nominal case with tooth faults (their lines are orders of either gear's shaft), or None
        (the nominal design's exact per-order route)."""
        if case.unit is not None:
            return case.unit
        return NOMINAL if any(not f.is_planetary for f in case.gear_faults) else None

    def _lines(self, case: Case) -> _Lines:
        """The case's lines below Nyquist and their amplitudes as a function of time (the last
        case's kept: a record's synthesis and its SNR, or a twin and its reference, ask twice)."""
        key = self._comb_unit(case)
        dyn = None if key is None else self._units.get(key)
        last = self._last_lines
        if last is not None and last[1] is dyn and last[0] == case:
            return last[2]
        lines = self._compute_lines(case)
        self._last_lines = (case, None if key is None else self._units.get(key), lines)
        return lines

    def _compute_lines(self, case: Case) -> _Lines:
        self.check(case)
        if self._comb_unit(case) is not None:
            return self._unit_lines(case)
        sig: SignalSettings = case.signal
        fs = sig.fs_hz
        exc = self.excitations(case)
        responses = self._line_responses(exc)
        orders = np.concatenate([e.input_orders for e in exc]).astype(float)
        loads = np.concatenate([e.amplitudes for e in exc])
        history, grid, w_lo, w_hi = _record_span(case)
        keep = orders * w_hi < np.pi * fs  # below Nyquist throughout the record
        if not keep.any():
            f_low = orders.min() * w_hi / (2 * np.pi)
            raise InputError(
                "signal.fs_hz",
                f"too low for any excitation line (lowest {f_low:.1f} Hz needs fs > "
                f"{2 * f_low:.1f})",
                fs,
            )
        kept = [r for r, k in zip(responses, keep, strict=True) if k]
        if history.constant:
            freqs = orders[keep] * history.w0 / (2 * np.pi)
            steady = np.stack([r.acceleration(f) for r, f in zip(kept, freqs, strict=True)])
            steady = self._outputs((steady * loads[keep, None]).T, freqs)  # (ch, lines)

            def amplitude_at(times):
                return np.broadcast_to(steady, (np.size(times),) + steady.shape)

            return _Lines(orders, keep, history, grid, amplitude_at, 0.0, steady)
        rate = grid.max_rate
        qs = max(
            quasi_static_error(r, o * w_lo / (2 * np.pi), o * w_hi / (2 * np.pi),
                               o * rate / (2 * np.pi))
            for r, o in zip(kept, orders[keep], strict=True)
        )
        self._refuse_fast(qs, history, rate)
        nodes = self._lattice.nodes((None, tuple(orders[keep])),
                                    _order_nodes(kept, orders[keep]), w_lo, w_hi)
        amplitude_at = self._mapped(
            _sweep_envelope(nodes, loads[keep], orders[keep], history), orders[keep], history)
        return _Lines(orders, keep, history, grid, amplitude_at, qs, None)

    def _unit_lines(self, case: Case) -> _Lines:
        """:meth:`_lines` of a case on a gearbox unit: its many lines through the unit's
        :class:`~cbmsynth.solve.response.SpeedGrid` (one eigendecomposition per speed node)."""
        sig: SignalSettings = case.signal
        fs = sig.fs_hz
        dyn = self.unit_dynamics(self._comb_unit(case))
        response = dyn.grid(fs)
        history, grid, w_lo, w_hi = _record_span(case)
        exc = unit_excitations(self.model, dyn.unit, self.excitations(case), np.pi * fs / w_hi,
                               self._tooth_fault_lines(case, dyn.unit))
        step = comb_step(self.model, dyn.unit)
        orders = np.concatenate([e.input_orders for e in exc]).astype(float)
        loads = np.concatenate([e.amplitudes for e in exc])
        paths = np.concatenate([np.full(e.input_orders.size, dyn.loads[e.load]) for e in exc])
        keep = orders * w_hi < np.pi * fs
        orders_k, loads_k, paths_k = orders[keep], loads[keep], paths[keep]
        gain = dyn.sensor_gain[:, None]

        if history.constant:  # exact pole-residue sums at the one speed
            steady = np.empty((orders_k.size, self.rows.shape[0]), complex)
            for p in np.unique(paths_k):
                sel = paths_k == p
                steady[sel] = response.acceleration(int(p), orders_k[sel], [history.w0])[0]
            steady = self._outputs(steady.T * loads_k[None, :] * gain,
                                   orders_k * history.w0 / (2 * np.pi))

            def amplitude_at(times):
                return np.broadcast_to(steady, (np.size(times),) + steady.shape)

            return _Lines(orders, keep, history, grid, amplitude_at, 0.0, steady, step)
        rate = grid.max_rate
        node = response.node(int(np.floor(np.log(w_lo) / np.log1p(SPEED_STEP))))
        qs = _quasi_static_bound(node.poles, orders_k, w_lo, w_hi, rate)
        self._refuse_fast(qs, history, rate)
        line_rate = 1j * orders_k[None, :, None]
        scale = loads_k[None, :, None] * gain.T[:, None, :]  # (1, lines, ch)

        def amplitude_at(times):  # (m,) s -> (m, ch, lines): steady state + sweep term
            h = np.empty((np.size(times), 2, orders_k.size, self.rows.shape[0]), complex)
            speeds = history.speed(times)
            for p in np.unique(paths_k):
                sel = paths_k == p
                h[:, :, sel] = response.interpolated(int(p), orders_k[sel], speeds)
            rate = history.acceleration(times)[:, None, None]
            return ((h[:, 0] + line_rate * rate * h[:, 1]) * scale).transpose(0, 2, 1)

        amplitude_at = self._mapped(amplitude_at, orders_k, history)
        return _Lines(orders, keep, history, grid, amplitude_at, qs, None, step)

    def _tooth_fault_lines(self, case: Case, unit: Unit):
        """``extra(q_max) -> (q, amplitudes)`` of the case's tooth faults on the unit's comb (None
        without): each gear's lines at orders of its shaft, ``q = k Z_other`` (the planetary gears'
        faults have lines of their own: :meth:`_planetary_faults`)."""
        faults = tuple(f for f in case.gear_faults if not f.is_planetary)
        if not faults:
            return None
        z_p, z_g = self.model.meshes[unit.mesh].teeth

        def extra(q_max):
            q, amp = [], []
            for gear, other in (("pinion", z_g), ("gear", z_p)):
                if any(f.component == gear for f in faults):
                    k, a = tooth_fault_lines(self.model, faults, gear, case.input_torque_nm,
                                             int(q_max // other))
                    q.append(k * other)
                    amp.append(a)
            return np.concatenate(q), np.concatenate(amp)

        return extra

    @staticmethod
    def _refuse_fast(qs: float, history, rate: float) -> None:
        if qs > QUASI_STATIC_LIMIT:
            raise InputError(
                "profile",
                f"the speed changes too fast for the quasi-static response (first-order "
                f"term {qs:.3g} > {QUASI_STATIC_LIMIT:g}: a line sweeps more than "
                f"{QUASI_STATIC_LIMIT:g} of a mode's half-power bandwidth within its decay "
                f"time); slow the ramp or the fluctuation",
                f"{history.w0 * 60 / (2 * np.pi):g} -> {history.w1 * 60 / (2 * np.pi):g} rpm, "
                f"max {rate * 60 / (2 * np.pi):.4g} rpm/s",
            )

    def bearing_signals(self, case: Case) -> np.ndarray:
        """The vibration (n_ch, n) m/s^2 of the case's bearing faults through the dynamics of its
        unit (or the nominal design): :mod:`~cbmsynth.signals.bearing_response`.

        Parameters
        ----------
        case : Case
            The case; only its bearing faults contribute.

        Returns
        -------
        ndarray, shape (n_channels, n_samples)
            Acceleration, m/s^2 (zeros without bearing faults).

        Raises
        ------
        InputError
            If a bearing fault names a bearing the model does not have.
        """
        dyn = self.unit_dynamics(NOMINAL if case.unit is None else case.unit)
        grid = dyn.grid(case.signal.fs_hz)
        out = np.zeros((len(self.channels), case.signal.n_samples))
        for i, fault in enumerate(case.faults):
            if fault.is_gear:
                continue
            if fault.planet_bearing is not None:
                planet_bearing_of(self.model, fault, f"faults.{i}")
                n = fault.planet_bearing
                paths = (dyn.loads[("planet_bearing", n, 0)], dyn.loads[("planet_bearing", n, 1)])
                out += planet_bearing_signal(
                    self.model, fault, i, case, grid, paths, dyn.sensor_gain,
                    None if self.casing is None else self._outputs, self._ring_windows())
                continue
            name = bearing_of(self.model, fault, f"faults.{i}").name
            paths = (dyn.loads[("bearing", name, 0)], dyn.loads[("bearing", name, 1)])
            out += bearing_fault_signal(self.model, fault, i, case, grid, paths,
                                        dyn.sensor_gain, self._bearing_outputs(name))
        return out

    def _ring_windows(self):
        """``ring(rows, freqs, ok, theta_c, fs) -> (n_ch, n)``: what the ring-gear channels hear of
        the planets' ring-mesh forces through their planet-pass windows, for a broadband source
        (the rows' spectra (rows, n_ok) at the record's bins ``freqs[ok]``, the carrier angle
        ``theta_c`` (n,) rad): each planet's force in time, times the window at its position
        ``psi_n + theta_c - theta_s`` (McFadden & Smith 1985), through the ring accelerance. None
        without a ring-gear channel."""
        if self.casing is None or not self.casing.windowed:
            return None
        n_shaft = len(self._shaft_index)

        def ring(rows, freqs, ok, theta_c, fs):
            forces = self.casing.planet_forces(rows[None, n_shaft:], freqs[ok][None], None)[0]
            spectra = np.zeros((forces.shape[0], freqs.size), complex)
            spectra[:, ok] = forces
            return self._ring_heard(np.fft.irfft(spectra, theta_c.size, axis=-1), theta_c, fs)

        return ring

    def _ring_heard(self, forces, theta_c, fs: float) -> np.ndarray:
        """(n_ch, n) what the ring-gear channels hear of the planets' ring-mesh forces ``forces``
        (N, n), N, in time: each planet's force times its planet-pass window at
        ``psi_n + theta_c - theta_s`` (``theta_c`` (n,) the carrier angle, rad; McFadden & Smith
        1985), summed, through the ring accelerance by FFT (the record taken as periodic: the
        response's tail, ~10 ms, wraps to its start). Zero on every other channel."""
        meshes, n = self._meshes, forces.shape[-1]
        freqs = np.fft.rfftfreq(n, 1.0 / fs)
        ok = freqs > 0
        out = np.zeros((len(self.channels), n))
        for k, i in enumerate(self._casing_index):
            if not self.casing.is_ring(k):
                continue
            sensor = self.casing.casing.sensors[self.casing.sensors[k]]
            at = meshes.angles[:, None] + theta_c[None, :] - meshes.sense * np.radians(
                sensor.angle_deg)
            heard = np.fft.rfft((window(at, np.radians(sensor.window_deg)) * forces).sum(0))
            line = np.zeros(freqs.size, complex)
            line[ok] = heard[ok] * self.casing.ring_accelerance(freqs[ok])[..., k]
            out[i] = np.fft.irfft(line, n)
        return out

    def _bearing_outputs(self, name: str):
        """``outputs(amp, freqs, forces)``: a bearing defect's response (rows, n_f) and its two
        radial force spectra (2, n_f) -> the channels (:meth:`_outputs`; the defect's reaction on
        its housing reaches the casing directly)."""
        if self.casing is None:
            return None

        def outputs(amp, freqs, forces):
            direct = sum(self.casing.direct(("bearing", name, d))[:, None] * forces[d]
                         for d in range(2))
            return self._outputs(amp, freqs, direct)

        return outputs

    def _planetary_excitations(self, case: Case) -> list:
        return [e for f in self.planetary for e in f.excitations(self.model, case, None)]

    def _planetary(self, case: Case) -> _Lines | None:
        """The planetary stage's lines (the last case's kept), or None without planetary loads."""
        if not self.planetary:
            return None
        # the stage's lines do not depend on the bevel pair's wear or on a local fault: a case,
        # its healthy twin and their other parts share them
        key = case.healthy()
        last = self._last_planetary
        if last is not None and last[0] == key:
            return last[1]
        self.check(case)
        lines = self._planetary_lines(case)
        self._last_planetary = (key, lines)
        return lines

    def _planetary_rows(self, case: Case, dyn=None, keep=None) -> np.ndarray:
        """The routes' rows (rows, n_h) at the mesh harmonics ``keep`` (all by default) at the
        case's mean speed: the shaft channels' accelerations and the casing's source rows."""
        dyn = self.unit_dynamics(NOMINAL if case.unit is None else case.unit) if dyn is None else dyn
        response = dyn.grid(case.signal.fs_hz)
        exc = self._planetary_excitations(case)
        keep = slice(None) if keep is None else keep
        weights = _path_weights(dyn, exc, keep)
        ext = response.combined(weights, exc[0].input_orders[keep], [case.speed_history().mean])
        return ext[0].T * dyn.sensor_gain[:, None]  # (rows, n_h)

    def planet_mesh_forces(self, case: Case) -> tuple[np.ndarray, np.ndarray]:
        """Each planet's ring-mesh force at the case's mean speed: the mesh harmonics ``h``
        (n_h,) and the complex forces (N, n_h), N (compression positive; needs a ring-gear
        channel, whose window reads them).

        Parameters
        ----------
        case : Case
            Operating point.

        Returns
        -------
        harmonics : ndarray of int, shape (n_h,)
            Mesh harmonics ``h``.
        forces : ndarray of complex, shape (n_planets, n_h)
            Each planet's ring-mesh force, N.

        Raises
        ------
        InputError
            Without a ring-gear casing channel or planetary forcing.
        """
        if self.casing is None or not self.casing.windowed or not self.planetary:
            raise InputError("channels", "the ring-mesh forces need a ring-gear casing channel")
        exc = self._planetary_excitations(case)
        rows = self._planetary_rows(case)[len(self._shaft_index):]
        direct = sum(self.casing.direct(e.load)[:, None] * e.amplitudes for e in exc)
        freqs = exc[0].input_orders * case.speed_history().mean / (2 * np.pi)
        return exc[0].orders, self.casing.planet_forces(rows, freqs, direct)

    def _planetary_lines(self, case: Case) -> _Lines:
        """The planetary meshes' lines on the comb of carrier orders, through the dynamics of the
        case's unit (or the nominal design; its response at any speed serves the ``2 N`` mesh load
        paths at once).

        Shaft channels and the casing's fixed paths read the mesh harmonics ``h Z_r``; a ring-gear
        channel also reads each planet's ring-mesh force through its planet-pass window
        (:meth:`~cbmsynth.signals.casing_channels.CasingChannels.window_map`), at the carrier
        orders ``h Z_r + p``."""
        sig: SignalSettings = case.signal
        fs = sig.fs_hz
        dyn = self.unit_dynamics(NOMINAL if case.unit is None else case.unit)
        response = dyn.grid(fs)
        history, grid, w_lo, w_hi = _record_span(case)
        exc = self._planetary_excitations(case)
        meshes = self._meshes
        step, z_r = meshes.carrier_order, meshes.teeth[2]
        keep_h = exc[0].input_orders * w_hi < np.pi * fs
        harmonics = exc[0].orders[keep_h]
        orders_h = exc[0].input_orders[keep_h]
        loads = np.stack([e.amplitudes[keep_h] for e in exc])  # (2N, n_h)
        weights = _path_weights(dyn, exc, keep_h)
        gain = dyn.sensor_gain[:, None]
        direct = None
        if self.casing is not None:
            direct = sum(self.casing.direct(e.load)[:, None] * a
                         for e, a in zip(exc, loads, strict=True))
        q_in = harmonics * z_r
        windows = []
        if self.casing is not None and self.casing.windowed:
            for k, i in enumerate(self._casing_index):
                if self.casing.is_ring(k):
                    windows.append((k, i) + self.casing.window_map(k, harmonics))
        q = np.unique(np.concatenate([q_in] + [m for _, _, m, _ in windows]))
        q = q[q * step * w_hi < np.pi * fs]
        at_q = np.searchsorted(q, q_in)
        windows = [(k, i, m[m <= q[-1]], t[m <= q[-1]]) for k, i, m, t in windows]
        n_shaft = len(self._shaft_index)

        def outputs(ext, speeds):  # (M, rows, n_h) at speeds (M,) -> (M, ch, lines)
            f_h = orders_h[None, :] * speeds[:, None] / (2 * np.pi)
            out = np.zeros((ext.shape[0], len(self.channels), q.size), complex)
            out[:, :, at_q] = self._outputs(ext, f_h, direct)
            if windows:  # each planet's ring-mesh force, through each ring channel's window
                forces = self.casing.planet_forces(ext[:, n_shaft:], f_h, direct)
                forces = forces.reshape(forces.shape[0], -1)
            for k, i, m, t in windows:
                lines = forces @ t.reshape(t.shape[0], -1).T
                f_m = m[None, :] * step * speeds[:, None] / (2 * np.pi)
                out[:, i, np.searchsorted(q, m)] += lines * self.casing.ring_accelerance(f_m)[..., k]
            return out

        # the response on speed nodes over the record's span, cubic between them
        key = ("planetary", dyn.unit.unit_id, fs, tuple(orders_h))
        steady_rows = self._planetary_rows(case, dyn, keep_h) if history.constant else None
        # the loads are the mean mesh load times a pattern the stage fixes (the meshes' phasing
        # and ripple): its response on the speed lattice serves every record of the unit
        pattern = None if history.constant else _path_weights(dyn, self._planetary_excitations(
            case.model_copy(update={"input_torque_nm": PATTERN_TORQUE_NM})), keep_h)
        return self._through_response(response, weights, orders_h, gain, key,
                                      (history, grid, w_lo, w_hi), outputs, q, step, steady_rows,
                                      pattern)

    def _planetary_faults(self, case: Case) -> _Lines | None:
        """The lines of the case's planetary tooth faults (the last case's kept), or None."""
        if not any(f.is_planetary for f in case.faults):
            return None
        last = self._last_planetary_faults
        if last is not None and last[0] == case:
            return last[1]
        self.check(case)
        lines = self._planetary_fault_lines(case)
        self._last_planetary_faults = (case, lines)
        return lines

    def _planetary_fault_lines(self, case: Case) -> _Lines:
        """The planetary tooth faults' lines (:mod:`~cbmsynth.signals.planetary_fault`) on the comb
        of ``1 / D`` carrier orders, through the same route as the healthy planetary lines: each
        mesh path's response (the unit's, or the nominal design's), the casing's fixed paths with
        the ring meshes' direct forces, and each ring-gear channel's planet-pass window, which
        modulates the fault by the planets passing the sensor (carrier orders ``q / D + p``)."""
        fs = case.signal.fs_hz
        faults = tuple(f for f in case.faults if f.is_planetary)
        dyn = self.unit_dynamics(NOMINAL if case.unit is None else case.unit)
        response = dyn.grid(fs)
        history, grid, w_lo, w_hi = _record_span(case)
        meshes = self._meshes
        d = comb_denominator(self.model, faults)
        step = meshes.carrier_order / d  # input orders per comb unit
        q_in, loads = planetary_fault_loads(self.model, meshes, faults, case.input_torque_nm,
                                            np.pi * fs / (w_hi * meshes.carrier_order), d)
        orders_in = q_in * step
        weights = np.zeros((q_in.size, len(dyn.loads)), complex)
        for j, name in enumerate(meshes.names):
            weights[:, dyn.loads[name]] = loads[j]
        direct = None
        if self.casing is not None:
            direct = sum(self.casing.direct(name)[:, None] * loads[j]
                         for j, name in enumerate(meshes.names))
        q_max = int(np.floor(np.pi * fs / (w_hi * step) - 1e-9))
        # at a varying speed a ring channel's window is applied in time (below), not as lines
        in_time = self.casing is not None and self.casing.windowed and not history.constant
        windows = []
        if self.casing is not None and self.casing.windowed and not in_time:
            for k, i in enumerate(self._casing_index):
                if self.casing.is_ring(k):
                    windows.append((k, i) + _fault_window(self.casing, k, tuple(q_in.tolist()),
                                                          d, q_max))
        q = np.unique(np.concatenate([q_in] + [w[2] for w in windows]))
        at_in = np.searchsorted(q, q_in)
        windows = [(k, i, np.searchsorted(q, m), c, s_pos, s_neg)
                   for k, i, m, c, s_pos, s_neg in windows]
        n_shaft = len(self._shaft_index)
        gain = dyn.sensor_gain[:, None]

        def outputs(ext, speeds):  # (M, rows, L) at speeds (M,) -> (M, ch, lines)
            f_in = orders_in[None, :] * speeds[:, None] / (2 * np.pi)
            out = np.zeros((ext.shape[0], len(self.channels), q.size), complex)
            out[:, :, at_in] = self._outputs(ext, f_in, direct)
            if windows:
                forces = self.casing.planet_forces(ext[:, n_shaft:], f_in, direct)  # (M, N, L)
            for k, i, at_m, c, s_pos, s_neg in windows:
                g = (c @ forces).reshape(forces.shape[0], -1)  # (M, P L)
                lines = (s_pos @ g.T + s_neg @ np.conj(g).T).T  # (M, n_out)
                f_m = q[at_m][None, :] * step * speeds[:, None] / (2 * np.pi)
                out[:, i, at_m] += lines * self.casing.ring_accelerance(f_m)[..., k]
            return out

        key = ("planetary_faults", dyn.unit.unit_id, fs, format_faults(faults))
        span = (history, grid, w_lo, w_hi)
        steady_rows = None
        if history.constant:
            steady_rows = response.combined(weights, orders_in, [history.w0])[0].T * gain
        if not in_time:
            return self._through_response(response, weights, orders_in, gain, key, span, outputs,
                                          q, step, steady_rows)
        # At a varying speed every line needs its envelope at each point of the coarse time grid,
        # and a ring channel's window spreads the fault over ~77,000 lines (0.1 s of record took
        # ~4 GB): there, each planet's ring-mesh force (the fault's own lines) is synthesised in
        # time and multiplied by its window, and the ring accelerance applied by FFT.
        def fixed(ext, speeds):
            return self._outputs(ext, orders_in[None, :] * speeds[:, None] / (2 * np.pi), direct)

        def forces(ext, speeds):  # (M, N, L): each planet's ring-mesh force, N
            f_in = orders_in[None, :] * speeds[:, None] / (2 * np.pi)
            return self.casing.planet_forces(ext[:, n_shaft:], f_in, direct)

        lines = self._through_response(response, weights, orders_in, gain, key, span, fixed,
                                       q_in, step)
        planet = self._through_response(response, weights, orders_in, gain, key, span, forces,
                                        q_in, step)

        def ring(fs, n):
            theta_c = meshes.carrier_order * history.angle_samples(fs, n)
            return self._ring_heard(self._synthesise(planet, fs, n), theta_c, fs)

        return replace(lines, ring=ring)

    def _sweep_nodes(self, response: SpeedGrid, weights, orders, key, w_lo, w_hi, pattern=None):
        """The speed nodes (:func:`~cbmsynth.signals.speed_lattice.span_nodes`) of lines loading
        the paths with ``weights`` (L, n_loads). Where the weights are each line's level times a
        ``pattern`` fixed by ``key`` (the planetary meshes' loads: the mean mesh load times the
        stage's phasing), the pattern's response comes from the shared speed lattice and is
        scaled by the levels; otherwise the record's own nodes (kept for its other parts)."""
        if pattern is not None:
            line = np.arange(orders.size)
            ref = np.abs(pattern).argmax(axis=1)
            levels = weights[line, ref] / pattern[line, ref]
            if np.allclose(weights, levels[:, None] * pattern, rtol=1e-12, atol=0.0):
                nodes, step, w_first = self._lattice.nodes(
                    key, lambda w: response.combined(pattern, orders, w, sweep=True), w_lo, w_hi)
                return nodes * levels[None, None, :, None], step, w_first
        own = (key, weights.tobytes(), w_lo, w_hi)
        if own not in self._node_cache:
            _bounded_put(self._node_cache, own, span_nodes(
                lambda w: response.combined(weights, orders, w, sweep=True), w_lo, w_hi), 4)
        return self._node_cache[own]

    def _through_response(self, response: SpeedGrid, weights, orders, gain, key, span, outputs,
                          q, step, steady_rows=None, pattern=None) -> _Lines:
        """A comb's lines through the unit's ``response``, on comb units ``q`` (lines,) of ``step``
        input orders: ``weights`` (L, n_loads) the loads' complex amplitudes on the load paths at
        input orders ``orders`` (L,), ``gain`` (rows, 1) the sensor gains, ``span`` the record's
        ``(history, grid, w_lo, w_hi)`` (:func:`_record_span`, rad/s), ``outputs(ext, speeds)``
        the rows (M, rows, L) at speeds (M,) rad/s -> (M, ch, lines), m/s^2. At constant speed
        the rows are ``steady_rows`` (rows, L); else the sweep, on speed nodes
        (:meth:`_sweep_nodes`: shared on the lattice when ``weights`` are line levels times the
        fixed ``pattern`` (L, n_loads) of ``key``)."""
        history, grid, w_lo, w_hi = span
        if history.constant:
            steady = outputs(steady_rows[None], np.array([history.w0]))[0]

            def amplitude_at(times):
                return np.broadcast_to(steady, (np.size(times),) + steady.shape)

            return _Lines(q * step, np.ones(q.size, bool), history, grid, amplitude_at, 0.0,
                          steady, step)
        rate = grid.max_rate
        node = response.node(int(np.floor(np.log(w_lo) / np.log1p(SPEED_STEP))))
        qs = _quasi_static_bound(node.poles, orders, w_lo, w_hi, rate)
        self._refuse_fast(qs, history, rate)
        line_rate = 1j * orders[None, :, None]
        nodes, node_step, w_first = self._sweep_nodes(response, weights, orders, key, w_lo, w_hi,
                                                      pattern)

        def amplitude_at(times):
            speeds = history.speed(times)
            accel = history.acceleration(times)[:, None, None]
            h = interpolate_nodes(nodes, (speeds - w_first) / node_step)  # (M, 2, L, rows)
            ext = h[:, 0] + line_rate * accel * h[:, 1]
            return outputs(ext.transpose(0, 2, 1) * gain[None], speeds)

        return _Lines(q * step, np.ones(q.size, bool), history, grid, amplitude_at, qs, None, step)

    def line_amplitudes(self, case: Case, times) -> tuple[np.ndarray, np.ndarray]:
        """The lines' orders of the input shaft (lines,) and their complex acceleration amplitudes
        (m, ch, lines), m/s^2, at ``times`` (m,) s, torque ripple included: the slowly varying
        envelope of :meth:`clean`, ``x_c(t) = Re sum_l A_cl(t) exp(i rho_l phi(t))``, exactly as
        :meth:`clean` synthesises it (so a reference built from it matches the signal). One part
        of :meth:`clean` is not lines: a ring-gear channel's planet-pass modulation of a
        planetary tooth fault at a varying speed, which is synthesised in time.

        Parameters
        ----------
        case : Case
            The case.
        times : array_like, shape (m,)
            Times in the record, s.

        Returns
        -------
        orders : ndarray, shape (n_lines,)
            Line orders of the input-shaft angle.
        amplitudes : ndarray of complex, shape (m, n_channels, n_lines)
            Complex acceleration amplitudes, m/s^2.
        """
        times = np.asarray(times, float)
        orders, amps = [], []
        for lines in (self._lines(case), self._planetary(case), self._planetary_faults(case)):
            if lines is None:
                continue
            if lines.grid is None:
                amp = lines.amplitude_at(times)
            else:  # as synthesised: linear between the coarse grid's points
                amp = lines.grid.envelope(lines.amplitude_at, times)
            orders.append(lines.orders[lines.keep])
            amps.append(amp)
        amp = np.concatenate(amps, axis=-1)
        if not case.profile.constant_torque:
            gain = torque_gain(case.profile, self.mast_ratio * case.speed_history().angle(times))
            amp = amp * gain[:, None, None]
        return np.concatenate(orders), amp

    def clean(self, case: Case) -> tuple[np.ndarray, dict]:
        """Noise-free acceleration (n_ch, n_samples) float64, m/s^2, and metadata.

        Parameters
        ----------
        case : Case
            The case.

        Returns
        -------
        signal : ndarray, shape (n_channels, n_samples)
            Acceleration, m/s^2, float64.
        meta : dict
            ``harmonics_hz`` and ``dropped_harmonics_hz`` (the lines kept and those at or above
            fs/2, Hz at the mean speed), ``orders`` (kept) and ``quasi_static_error``.

        Raises
        ------
        InputError
            If the model cannot simulate the case (:meth:`check`), the sampling rate is too low
            for any line, or the speed changes too fast for the quasi-static response
            (:data:`QUASI_STATIC_LIMIT`).
        """
        sig: SignalSettings = case.signal
        n, fs = sig.n_samples, sig.fs_hz
        lines = self._lines(case)
        orders, keep, history = lines.orders, lines.keep, lines.history
        clean = self._synthesise(lines, fs, n)
        planetary = self._planetary(case)
        if planetary is not None:
            clean = clean + self._synthesise(planetary, fs, n)
        faulty = self._planetary_faults(case)
        if faulty is not None:
            clean = clean + self._synthesise(faulty, fs, n)
            if faulty.ring is not None:
                clean = clean + faulty.ring(fs, n)
        if not case.profile.constant_torque:
            phi = (history.w0 * time_vector(fs, n) if history.constant
                   else history.angle_samples(fs, n))
            clean = clean * torque_gain(case.profile, self.mast_ratio * phi)
        if case.bearing_faults:
            clean = clean + self.bearing_signals(case)
        f_mean = orders * history.mean / (2 * np.pi)
        meta = {
            "harmonics_hz": f_mean[keep].tolist(),
            "dropped_harmonics_hz": f_mean[~keep].tolist(),
            "orders": orders[keep].tolist(),
            "quasi_static_error": lines.quasi_static_error,
        }
        return clean, meta

    def _synthesise(self, lines: _Lines, fs: float, n: int) -> np.ndarray:
        """``Re sum_l A_l(t) exp(i rho_l phi(t))`` (ch, n) of one set of lines: on their comb
        (chirp-z at constant speed), or line by line."""
        orders, keep, history = lines.orders, lines.keep, lines.history
        comb = None if lines.comb_step is None else np.rint(orders[keep] / lines.comb_step)
        if lines.steady is not None and comb is not None and comb.size > DIRECT_SUM_MAX_LINES:
            return comb_sum(lines.steady, comb, lines.comb_step * history.w0 / fs, n)
        if lines.steady is not None:
            freqs = orders[keep] * history.w0 / (2 * np.pi)
            return harmonic_sum(lines.steady, *self._phasors(freqs, fs, n))
        phi = history.angle_samples(fs, n)
        if comb is not None:
            theta = lines.comb_step * phi
            return lines.grid.synthesise(
                lines.amplitude_at, lambda a, b, out: comb_phasors(comb, theta[a:b], out))
        return lines.grid.synthesise(
            lines.amplitude_at, lambda a, b, out: order_phasors(orders[keep], phi[a:b], out))

    def accelerations(self, case: Case) -> tuple[np.ndarray, dict]:
        """Signals (n_ch, n_samples) float32 in the case's units, and metadata.

        The clean signal plus the white measurement noise, the broadband floor and the other
        sources' lines (:mod:`~cbmsynth.signals.background`; the defaults add neither). Metadata
        beyond :meth:`clean`'s: ``noise_rms_m_s2`` (ch,), ``floor_rms_m_s2``, ``source_lines``,
        ``source_lines_hz``, ``dropped_source_lines_hz`` and ``mesh_line_snr_db`` (ch,): each
        channel's strongest line over the floor plus noise, dB in a 1 Hz band
        (:func:`~cbmsynth.signals.background.mesh_line_snr_db`; None without either).

        Parameters
        ----------
        case : Case
            The case.

        Returns
        -------
        signal : ndarray of float32, shape (n_channels, n_samples)
            Acceleration in ``case.signal.units`` (m/s^2 or g).
        meta : dict
            :meth:`clean`'s metadata and the keys above.

        Raises
        ------
        InputError
            As :meth:`clean`; also a modulated floor without a mesh load, sources without
            ``[background]`` lines, or a floor band holding no frequency bin of the record.
        """
        sig: SignalSettings = case.signal
        clean, meta = self.clean(case)
        if sig.snr_db is not None:
            rms = np.sqrt(np.mean(clean**2, axis=1)) / 10 ** (sig.snr_db / 20)
        else:
            rms = np.full(len(self.channels), sig.noise_g * STANDARD_GRAVITY)
        signal = clean
        if np.any(rms > 0):
            signal = clean + channel_noise(case.seed, len(self.channels), sig.n_samples, rms)
        history = case.speed_history()
        extra, more = background.background_signals(
            self.model, sig, case.seed, history, len(self.channels), self.mast_ratio,
            STANDARD_GRAVITY,
        )
        if extra is not None:  # the broadband floor and the other sources (default: neither)
            signal = signal + extra
        if sig.units == "g":
            signal = signal / STANDARD_GRAVITY
        meta["noise_rms_m_s2"] = rms.tolist()
        meta.update(more)
        meta["mesh_line_snr_db"] = None  # no broadband background: the lines stand on nothing
        if sig.floor_g > 0 or np.any(rms > 0):
            orders, amp = self.line_amplitudes(
                case, np.linspace(0.0, (sig.n_samples - 1) / sig.fs_hz, background.SNR_TIMES)
            )
            mesh = background.mesh_order(self.model) if sig.floor_modulation > 0 else 0.0
            meta["mesh_line_snr_db"] = background.mesh_line_snr_db(
                orders, amp, history.mean, sig.n_samples, sig.fs_hz, rms,
                sig.floor_g * STANDARD_GRAVITY, sig.floor_shape, sig.floor_band_hz,
                sig.floor_modulation, mesh * history.mean / (2 * np.pi),
            ).tolist()
        return signal.astype(np.float32), meta

    def tachometer_ratio(self, index: int, tach) -> float:
        """Speed of a tachometer's shaft per unit input speed (magnitude).

        Parameters
        ----------
        index : int
            The tachometer's position in ``signal.tachometers`` (for the error's field name).
        tach : Tachometer
            The tachometer.

        Returns
        -------
        float
            ``|shaft speed / input speed|``.

        Raises
        ------
        InputError
            If ``tach.shaft`` is not a rotating shaft of the model.
        """
        ratio = self.model.spin_ratios.get(tach.shaft)
        if ratio is None or ratio == 0:
            known = ", ".join(s.name for s in self.model.config.shafts)
            raise InputError(
                f"signal.tachometers.{index}.shaft", f"not a shaft of the model ({known})",
                tach.shaft,
            )
        return abs(ratio)

    def tachometers(self, case: Case) -> tuple[np.ndarray, list[np.ndarray]]:
        """Tachometer waveforms (n_tach, n_samples) float32, V, and each one's trigger times, s.

        Parameters
        ----------
        case : Case
            The case (its speed history, seed and tachometers).

        Returns
        -------
        waveforms : ndarray of float32, shape (n_tach, n_samples)
            Tachometer voltages, V.
        edges : list of ndarray
            Each tachometer's trigger times, s.

        Raises
        ------
        InputError
            If a tachometer's shaft is not in the model, or its pulses are too short for the
            sampling rate.
        """
        sig = case.signal
        history = case.speed_history()
        n, fs = sig.n_samples, sig.fs_hz
        out = np.zeros((len(sig.tachometers), n), np.float32)
        edges = []
        for i, tach in enumerate(sig.tachometers):
            ratio = self.tachometer_ratio(i, tach)
            w_hi = history.mean * ratio * (
                1 + float(np.abs(history.amplitudes).sum())
            ) + abs(history.w1 - history.w0) * ratio
            samples_per_pulse = 2 * np.pi * fs / (w_hi * tach.pulses_per_rev)
            if samples_per_pulse * (1 - tach.duty) < 2 * tach.rise_samples + 2:
                raise InputError(
                    f"signal.tachometers.{i}.pulses_per_rev",
                    f"too many pulses for fs_hz = {fs:g}: a pulse period of "
                    f"{samples_per_pulse:.3g} samples cannot hold two {tach.rise_samples:g}-sample "
                    "edges",
                    tach.pulses_per_rev,
                )
            e = edge_times(history, ratio, tach, n / fs, case.seed, i)
            edges.append(e)
            out[i] = waveform(e, tach, fs, n)
        return out, edges

    def simulate(self, case: Case) -> xr.Dataset:
        """One case as an xarray Dataset: ``acceleration(channel, time)`` and
        ``tachometer(tacho, time)``.

        Parameters
        ----------
        case : Case
            Operating point, gearbox unit, faults, seed and signal settings.

        Returns
        -------
        xarray.Dataset
            The channels with the case's metadata as coordinates and attributes.

        Raises
        ------
        InputError
            As :meth:`accelerations`; also a tachometer on a shaft the model does not have, or
            with too many pulses per revolution for the sampling rate.
        """
        data, meta = self.accelerations(case)
        tacho, _ = self.tachometers(case)
        sig = case.signal
        t = time_vector(sig.fs_hz, sig.n_samples)
        prof = case.profile
        attrs = {
            "cbmsynth_version": __version__,
            "config": self.model.config.name,
            "input_speed_rpm": case.input_speed_rpm,
            "input_torque_nm": case.input_torque_nm,
            "n_planets": case.n_planets,
            "wear_severity": case.wear_severity,
            "unit_id": -1 if case.unit is None else case.unit,
            "faults": format_faults(case.faults),
            "seed": case.seed,
            "fs_hz": sig.fs_hz,
            "duration_s": sig.duration_s,
            "noise_g": sig.noise_g,
            # numeric attributes stay numeric (netCDF and CF readers need one type): NaN for none
            "snr_db": np.nan if sig.snr_db is None else sig.snr_db,
            "floor_g": sig.floor_g,
            "floor_shape": sig.floor_shape,
            "floor_band_hz": [np.nan, np.nan] if sig.floor_band_hz is None
            else list(sig.floor_band_hz),
            "floor_modulation": sig.floor_modulation,
            "sources": int(sig.sources),
            "source_lines_hz": meta["source_lines_hz"],
            # NaN (not a string) where there is no broadband background: a numeric attribute
            "mesh_line_snr_db": (
                np.full(len(self.channels), np.nan)
                if meta["mesh_line_snr_db"] is None
                else meta["mesh_line_snr_db"]
            ),
            "profile": prof.model_dump_json(),
            "speed_fluctuation_pct": prof.speed_fluctuation_pct,
            "torque_fluctuation_pct": prof.torque_fluctuation_pct,
            "quasi_static_error": meta["quasi_static_error"],
            "harmonics_hz": meta["harmonics_hz"],
            "dropped_harmonics_hz": meta["dropped_harmonics_hz"],
            "note": (
                "excitation lines at or above fs/2 were dropped"
                if meta["dropped_harmonics_hz"]
                else ""
            ),
        }
        tachs = sig.tachometers
        return xr.Dataset(
            {
                "acceleration": (
                    ("channel", "time"),
                    data,
                    {"units": CF_UNITS[sig.units], "long_name": "acceleration"},
                ),
                "tachometer": (
                    ("tacho", "time"),
                    tacho,
                    {"units": "V", "long_name": "tachometer pulse train"},
                ),
            },
            coords={
                "channel": _strings(c.name for c in self.channels),
                "time": ("time", t, {"units": "s"}),
                "node": ("channel", _strings(c.node for c in self.channels)),
                "direction": ("channel", _strings(c.direction for c in self.channels)),
                "kind": ("channel", _strings(c.kind for c in self.channels)),
                **{f"{x}_m": ("channel", np.array([c.position[i] for c in self.channels]),
                              {"units": "m"}) for i, x in enumerate("xyz")},
                **{f"axis_{x}": ("channel", np.array([c.axis[i] for c in self.channels]))
                   for i, x in enumerate("xyz")},
                "tacho": _strings(x.name for x in tachs),
                "tacho_shaft": ("tacho", _strings(x.shaft for x in tachs)),
                "pulses_per_rev": ("tacho", np.array([x.pulses_per_rev for x in tachs], np.int64)),
                "tacho_angle_deg": ("tacho", np.array([x.angle_deg for x in tachs], float)),
            },
            attrs=attrs,
        )


def _record_span(case: Case):
    """The case's speed history, its coarse time grid (None at constant speed) and the lowest and
    highest input speed over the record, rad/s."""
    history = case.speed_history()
    if history.constant:
        return history, None, history.w0, history.w0
    grid = _CoarseGrid(history, case.signal.fs_hz, case.signal.n_samples)
    return (history, grid, *grid.speed_range)


#: the planet-pass window's coefficients left out for the fault lines, relative to its mean (looser
#: than the healthy lines' 1e-6: the fault lines are a small part of the ring signal already)
FAULT_WINDOW_TOLERANCE = 1e-4


@lru_cache(maxsize=8)
def _fault_window(casing, k: int, q_in: tuple, d: int, q_max: int):
    """Ring channel ``k``'s planet-pass window (McFadden & Smith 1985;
    :func:`~cbmsynth.signals.casing_channels.window_lines`) for lines at ``q_in / d`` carrier orders:
    the output comb units ``m`` (> 0, <= ``q_max``), the planet weights ``C`` (P, N),
    ``W_p exp(i p (psi_n - theta_s))``, and the sparse maps ``S+``, ``S-`` (n_out, P L): the line
    at ``m`` is ``S+ g + S- conj(g)``, ``g = C F`` (P, L) of the planets' ring-mesh forces ``F``
    (N, L) (a window order taking a line below zero folds onto ``|m|`` as its conjugate)."""
    from scipy import sparse

    from . import casing as casing_model

    meshes = casing.meshes
    sensor = casing.casing.sensors[casing.sensors[k]]
    width = float(np.radians(sensor.window_deg))
    theta = float(meshes.sense * np.radians(sensor.angle_deg))
    p_max = casing_model.window_order(width, FAULT_WINDOW_TOLERANCE)
    p = np.arange(-p_max, p_max + 1)
    w = casing_model.window_coefficients(width, p_max)
    c = w[:, None] * np.exp(1j * p[:, None] * (meshes.angles[None, :] - theta))  # (P, N)
    m = (np.asarray(q_in)[None, :] + d * p[:, None]).ravel()  # (P L,)
    ok = (m != 0) & (np.abs(m) <= q_max)
    out = np.unique(np.abs(m[ok]))
    c.flags.writeable = out.flags.writeable = False
    cols = np.flatnonzero(ok)
    rows = np.searchsorted(out, np.abs(m[ok]))
    shape = (out.size, m.size)
    pos = m[ok] > 0
    s_pos = sparse.csr_matrix((np.ones(pos.sum()), (rows[pos], cols[pos])), shape=shape)
    s_neg = sparse.csr_matrix((np.ones((~pos).sum()), (rows[~pos], cols[~pos])), shape=shape)
    return out, c, s_pos, s_neg


def _path_weights(dyn: _UnitDynamics, exc, keep) -> np.ndarray:
    """(n_h, n_loads) each line's complex load on every load path of the unit's grid."""
    weights = np.zeros((np.size(exc[0].input_orders[keep]), len(dyn.loads)), complex)
    for e in exc:
        weights[:, dyn.loads[e.load]] = e.amplitudes[keep]
    return weights


def _order_nodes(responses, orders):
    """``at(speeds) -> (n_speeds, 2, lines, ch)``: the steady state and the sweep term of lines of
    ``orders`` with their exact per-order responses."""

    def at(speeds):
        f = [o * speeds / (2 * np.pi) for o in orders]
        return np.stack(
            [
                np.stack([r.acceleration(fk) for r, fk in zip(responses, f, strict=True)], axis=1),
                np.stack([r.sweep_term(fk) for r, fk in zip(responses, f, strict=True)], axis=1),
            ],
            axis=1,
        )

    return at


def _sweep_envelope(node_set, loads, orders, history):
    """``amplitude_at(times) -> (m, ch, lines)``: steady state plus sweep term of each line, cubic
    between the speed nodes ``node_set`` (:meth:`SpeedLattice.nodes
    <cbmsynth.signals.speed_lattice.SpeedLattice.nodes>`), times the line loads."""
    nodes, step, w_first = node_set
    nodes = nodes * loads[:, None]
    line_rate = 1j * orders[None, :, None]

    def amplitude_at(times):
        h = interpolate_nodes(nodes, (history.speed(times) - w_first) / step)
        rate = history.acceleration(times)[:, None, None]
        return (h[:, 0] + line_rate * rate * h[:, 1]).transpose(0, 2, 1)

    return amplitude_at


def _quasi_static_bound(poles, orders, w_lo, w_hi, rate) -> float:
    """:func:`~cbmsynth.solve.response.quasi_static_error` over many lines sharing ``poles``."""
    lo, hi = orders[:, None] * w_lo, orders[:, None] * w_hi
    gap = np.clip(poles.imag[None, :], lo, hi) - poles.imag[None, :]
    d2 = poles.real[None, :] ** 2 + gap**2
    return float((orders * abs(rate) / d2.min(axis=1)).max()) if orders.size else 0.0


class _CoarseGrid:
    """The record's slowly varying quantities (speed, line amplitudes) on a coarse time grid of
    every ``D`` samples; the amplitudes are linear between grid points, with ``D`` halved until the
    interpolation error (a second difference / 8) is below ``TIME_TOLERANCE`` of each line's
    largest amplitude. Only the phases need every sample."""

    def __init__(self, history, fs: float, n: int, block: int = 64):
        self.history, self.fs, self.n, self.block = history, fs, n, block
        self._coarse: dict = {}  # amplitude_at -> (block, amplitudes)
        t = self._times(block)
        w = history.speed(t)
        # speed between grid points: within the grid's range up to the curvature over a block
        slack = np.abs(np.diff(w, 2)).max() if w.size > 2 else 0.0
        self.speed_range = (float(w.min() - slack), float(w.max() + slack))
        rate = np.abs(history.acceleration(t))
        self.max_rate = float(rate.max() + (np.abs(np.diff(rate)).max() if rate.size > 1 else 0))

    def _times(self, block: int) -> np.ndarray:
        m = -(-self.n // block) + 1
        return np.arange(m) * (block / self.fs)

    def coarse(self, amplitude_at) -> tuple[int, np.ndarray]:
        """The block ``D`` and the amplitudes (m, ch, lines) on the grid of every ``D`` samples
        (kept per ``amplitude_at``: a record's synthesis and its envelope ask for the same)."""
        kept = self._coarse.get(amplitude_at)
        if kept is not None:
            return kept
        block = self.block
        while True:
            amp = amplitude_at(self._times(block))
            scale = np.abs(amp).max(axis=0, keepdims=True)
            second = np.abs(np.diff(amp, 2, axis=0)).max(axis=0, keepdims=True) / 8
            if block == 1 or np.all(second <= TIME_TOLERANCE * scale[0]):
                self._coarse[amplitude_at] = (block, amp)
                return block, amp
            block //= 2

    def envelope(self, amplitude_at, times) -> np.ndarray:
        """The amplitudes (m, ch, lines) at ``times`` (s) exactly as :meth:`synthesise` uses them:
        linear between the coarse grid's points."""
        block, amp = self.coarse(amplitude_at)
        pos = np.clip(np.asarray(times, float) * self.fs / block, 0, amp.shape[0] - 1)
        i = np.minimum(pos.astype(np.intp), amp.shape[0] - 2)
        f = (pos - i)[:, None, None]
        return amp[i] * (1 - f) + amp[i + 1] * f

    def synthesise(self, amplitude_at, phasors) -> np.ndarray:
        """``Re sum_l A_l(t) E_l(t)`` (ch, n) with ``A = amplitude_at(times)`` (m, ch, lines) and
        the phasors ``E`` written a slice at a time (bounded memory for many lines) by
        ``phasors(start, stop, out)`` into ``out`` (2, lines, stop - start): real and imaginary
        parts, single precision.

        The sum is one single-precision matrix product per coarse block (its round-off, ~4e-7 of
        the largest line, is -128 dB: below the float32 record's own resolution of its peak
        after a few lines' sum)."""
        block, amp = self.coarse(amplitude_at)
        n = self.n
        m = amp.shape[0] - 1
        n_ch, n_lines = amp.shape[1], amp.shape[2]
        # per block, x = Re(a0 E) + frac Re(da E) = r[:ch] + frac r[ch:] with r = [Re E; Im E]^T w,
        # w = [[Re a0, Re da], [-Im a0, -Im da]] (2 lines, 2 ch): one matrix product per block,
        # time-major so that the phasors are read in place
        w = np.empty((m, 2 * n_lines, 2 * n_ch), np.float32)
        a0, da = amp[:-1].transpose(0, 2, 1), (amp[1:] - amp[:-1]).transpose(0, 2, 1)
        w[:, :n_lines, :n_ch], w[:, n_lines:, :n_ch] = a0.real, -a0.imag
        w[:, :n_lines, n_ch:], w[:, n_lines:, n_ch:] = da.real, -da.imag
        # whole coarse blocks per slice, ~2**22 phasors at a time
        per = max(1, (1 << 22) // max(1, n_lines * block))
        out = np.empty((m * block, n_ch))
        frac = (np.arange(block) / block)[:, None]
        for b0 in range(0, m, per):
            b1 = min(m, b0 + per)
            start, stop = b0 * block, min(n, b1 * block)
            basis = np.zeros((2, n_lines, (b1 - b0) * block), np.float32)
            phasors(start, stop, basis[:, :, : stop - start])
            basis = basis.reshape(2 * n_lines, b1 - b0, block).transpose(1, 2, 0)
            r = basis @ w[b0:b1]  # (blocks, block, 2 ch)
            out[start:stop] = (r[:, :, :n_ch] + frac * r[:, :, n_ch:]).reshape(-1, n_ch)[
                : stop - start]
        return np.ascontiguousarray(out[:n].T)


def simulate_many(model: Model, cases, channels=None) -> xr.Dataset:
    """Many cases of one model as ``acceleration(case, channel, time)``; every case must share the
    signal settings. The model's factorisations and response bases are reused across cases.

    Parameters
    ----------
    model : Model
        The assembled transmission model.
    cases : iterable of Case
        The cases, all with the same ``signal`` settings.
    channels : sequence of str, optional
        Channel names (default: the first case's ``signal.channels``, else every sensor).

    Returns
    -------
    xarray.Dataset
        ``acceleration(case, channel, time)`` and ``tachometer(case, tacho, time)``, the case
        parameters (``input_speed_rpm``, ``input_torque_nm``, ``n_planets``, ``wear_severity``,
        ``seed``, ``unit_id``, ``faults``) as ``case`` coordinates.

    Raises
    ------
    InputError
        If ``cases`` is empty, the cases' signal settings differ, or a case cannot be simulated.
    """
    cases = list(cases)
    if not cases:
        raise InputError("cases", "at least one case is needed")
    settings = {c.signal for c in cases}
    if len(settings) != 1:
        raise InputError("cases", "all cases need the same signal settings")
    sim = Simulator(model, channels if channels is not None else cases[0].signal.channels)
    single = [sim.simulate(c) for c in cases]
    out = xr.concat([d.drop_attrs() for d in single], dim="case")
    for key in ("input_speed_rpm", "input_torque_nm", "n_planets", "wear_severity", "seed"):
        out.coords[key] = ("case", [getattr(c, key) for c in cases])
    out.coords["unit_id"] = ("case", [-1 if c.unit is None else c.unit for c in cases])
    out.coords["faults"] = ("case", _strings(format_faults(c.faults) for c in cases))
    out.acceleration.attrs = single[0].acceleration.attrs
    out.attrs = {k: v for k, v in single[0].attrs.items()
                 if k in ("cbmsynth_version", "config", "fs_hz", "duration_s", "noise_g", "snr_db")}
    return out


def _bounded_put(cache: dict, key, value, size: int) -> None:
    """Insert into a dict used as a FIFO cache of at most ``size`` entries (bounded memory in
    sweeps where every case has its own speed)."""
    while len(cache) >= size:
        cache.pop(next(iter(cache)))
    cache[key] = value


def _strings(values) -> np.ndarray:
    """Variable-length strings (object dtype): the portable string type in Zarr v3 and netCDF."""
    return np.array(list(values), dtype=object)


def simulate(model: Model, case: Case, channels=None) -> xr.Dataset:
    """Simulate one case of ``model`` (see :class:`Simulator` for many cases).

    Parameters
    ----------
    model : Model
    case : Case
        Operating point, gearbox unit, faults, seed and signal settings.
    channels : sequence of str, optional
        Channel names (default: ``case.signal.channels``, else every sensor of the config).

    Returns
    -------
    xarray.Dataset
        ``acceleration(channel, time)`` and ``tachometer(tacho, time)`` with the channels' and
        the case's metadata as coordinates and attributes.

    Raises
    ------
    InputError
        If the model cannot simulate the case (another planet count, a fault it cannot carry, a
        sampling rate too low for any line, a speed changing too fast).

    Examples
    --------
    >>> import cbmsynth
    >>> model = cbmsynth.build_model(cbmsynth.load_config("oh58c"))
    >>> case = cbmsynth.Case(wear_severity=1.0, signal=cbmsynth.SignalSettings(duration_s=0.1))
    >>> ds = cbmsynth.simulate(model, case)
    >>> ds.acceleration.dims, ds.sizes["time"]  # 0.1 s at 25.6 kHz
    (('channel', 'time'), 2560)
    """
    return Simulator(model, channels if channels is not None else case.signal.channels).simulate(
        case
    )
