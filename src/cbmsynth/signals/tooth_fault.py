"""Local tooth faults (crack, spall, chip) as mesh-load lines at orders of the faulty gear's shaft.

**From a stiffness loss to a load.** A faulty tooth ``j`` keeps a fraction ``1 - delta(x)`` of its
tooth-pair stiffness at roll position ``x`` (:func:`cbmsynth.model.tooth_stiffness.stiffness_loss`,
the potential energy method on the mesh's equivalent spur pair). The mesh stiffness is shared among
the teeth in contact by the load-sharing window ``s`` of :mod:`cbmsynth.signals.unit` (a partition
of unity over the teeth), so the mesh loses the fraction ``l(u) = sum_f s(u - j_f) delta_f(u - j_f)``
of its stiffness at the gear's angle ``u`` (pitches). Under the static mesh load ``W`` the
transmission error grows by ``W / (k (1 - l)) - W / k``; the load of the mesh spring with its ends
held is ``k`` times that:

    F(u) = W l(u) / (1 - l(u)),

applied along the mesh's load path like the tooth errors and Eq. 3's loads (a transmission error
times the mesh stiffness: the parametric term to first order in the *response*, exact in the
stiffness; Smith, *Gear Noise and Vibration*, 2nd ed., 2003, ch. 2 and 5). It repeats once per
revolution of the faulty gear: lines at every integer order of that gear's shaft, up to Nyquist.

Limits, stated: (1) the model's own mesh spring keeps the average stiffness: the dynamic coupling of
the stiffness change with the vibration (parametric resonance, second order) is left out, valid
while ``l`` is small against 1 and away from parametric instability; (2) a broken tooth's loss of
contact is the ``delta = 1`` limit of the same formula (the load passes to its neighbours), not a
contact-loss simulation; (3) faults on both gears of a mesh combine linearly (their cross term,
second order in ``l``, at the hunting-tooth period, is left out); several faults of one gear combine
exactly through ``l``; (4) the spiral bevel is treated as its equivalent spur pair at the mean point:
the tooth's transverse roll position ``[0, 1]`` of the PEM is spread linearly over its load-sharing
window (the whole contact, face contact included) — an ASSUMPTION, since the contact line of a
spiral bevel crosses the face obliquely.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..config.schema import TransmissionConfig
from ..errors import InputError
from ..model import tooth_stiffness as ts
from ..model.build import Model
from .faults import Fault
from .unit import load_sharing_window

#: samples of each tooth pitch on which the load over one revolution is built (its lines are kept
#: up to the order of Nyquist, < 8 cycles per pitch for oh58c at 25.6 kHz: the samples resolve 128)
POINTS_PER_PITCH = 256


def forced_mesh(model: Model) -> str:
    """The mesh the config forces (whose gears can carry tooth faults).

    Parameters
    ----------
    model : Model
        The assembled model.

    Returns
    -------
    str
        The first ``config.forcing`` entry's mesh name.

    Raises
    ------
    InputError
        If the config forces no mesh.
    """
    if not model.config.forcing:
        raise InputError("faults", "the configuration forces no mesh whose gears could be faulty")
    return model.config.forcing[0].mesh


def _mesh_config(model: Model, mesh: str):
    return next(m for m in model.config.meshes if m.name == mesh)


@lru_cache(maxsize=8)
def _spur_pair_cached(config_json: str, mesh: str):
    config = TransmissionConfig.model_validate_json(config_json)
    m = next(x for x in config.meshes if x.name == mesh)
    mat = config.material
    if m.face_width is None:
        raise InputError(f"meshes.{mesh}.face_width",
                         "needed by the tooth-fault stiffness model, and not in the config")
    if m.type not in ("spiral_bevel", "straight_bevel"):
        pair = ts.SpurGear(m.teeth[0], m.diameters[0] / m.teeth[0], np.radians(m.pressure_angle),
                           m.face_width, mat.youngs_modulus, mat.poisson)
        return pair, ts.SpurGear(m.teeth[1], m.diameters[0] / m.teeth[0],
                                 np.radians(m.pressure_angle), m.face_width,
                                 mat.youngs_modulus, mat.poisson)
    if m.pitch_angles is None:
        raise InputError(f"meshes.{mesh}.pitch_angles",
                         "needed by the tooth-fault stiffness model (the virtual spur pair)")
    pair = ts.equivalent_spur_gears(
        m.teeth, m.diameters, m.pitch_angles, m.pressure_angle, m.spiral_angle,
        m.face_width, mat.youngs_modulus, mat.poisson,
    )
    return pair.pinion, pair.gear


_PAIRS: dict[tuple, tuple] = {}


def spur_pair(model: Model, mesh: str):
    """The equivalent spur pair (pinion, gear) of ``mesh``: the virtual spur gears of a bevel
    pair at its mean point (:func:`~cbmsynth.model.tooth_stiffness.equivalent_spur_gears`), the
    gears themselves for a spur pair (a helical pair as spur: its helix is ignored).

    Parameters
    ----------
    model : Model
        The assembled model.
    mesh : str
        The mesh's name.

    Returns
    -------
    tuple of (SpurGear, SpurGear)
        ``(pinion, gear)``, SI.

    Raises
    ------
    InputError
        If the mesh's config lacks ``face_width`` (or, for a bevel pair, ``pitch_angles``).
    """
    key = (id(model.config), mesh)
    have = _PAIRS.get(key)
    if have is None or have[0] is not model.config:  # an id reused by another config
        if len(_PAIRS) >= 16:
            _PAIRS.pop(next(iter(_PAIRS)))
        have = _PAIRS[key] = (model.config,
                              _spur_pair_cached(model.config.model_dump_json(), mesh))
    return have[1]


def mesh_normal_load(model: Model, mesh: str, input_torque_nm: float) -> float:
    """The static normal load of the mesh, N: the pinion torque over its mean pitch radius, over
    the normal pressure and spiral angles (the normal of the contact: Stadtfeld / ISO 10300).

    Parameters
    ----------
    model : Model
        The assembled model.
    mesh : str
        The mesh's name.
    input_torque_nm : float
        Input torque, N m.

    Returns
    -------
    float
        Normal load, N.
    """
    m = _mesh_config(model, mesh)
    element = model.meshes[mesh]
    ratio = abs(model.spin_ratios[element.nodes[0].split(":")[0]])
    torque = input_torque_nm / ratio  # power is conserved: pinion torque
    tangential = torque / (m.diameters[0] / 2)
    return tangential / (np.cos(np.radians(m.pressure_angle)) * np.cos(np.radians(m.spiral_angle)))


def check_fault(model: Model, fault: Fault, field: str = "faults") -> None:
    """Refuse a tooth fault the gear cannot carry: a tooth beyond its teeth, a crack deeper than the
    model allows, a spall longer than the active profile or wider than the face.

    Parameters
    ----------
    model : Model
        The assembled model.
    fault : Fault
        A tooth fault of the forced mesh's pinion or gear.
    field : str, default "faults"
        The field the error names.

    Raises
    ------
    InputError
        Naming the field, for each refusal above (or no forced mesh).
    """
    mesh = forced_mesh(model)
    teeth = model.meshes[mesh].teeth[0 if fault.component == "pinion" else 1]
    if fault.tooth >= teeth:
        raise InputError(f"{field}.tooth", f"the {fault.component} has teeth 0..{teeth - 1}",
                         fault.tooth)
    pinion, gear = spur_pair(model, mesh)
    try:  # the size checks without the PEM integrals: a sweep's client checks every fault
        ts.check_fault_size(pinion, gear, fault.type, fault.component, _size(fault))
    except InputError as err:
        raise InputError(f"{field}.{fault.type}", err.message, err.value) from None


def stiffness_loss(model: Model, fault: Fault, positions, field: str = "faults") -> np.ndarray:
    """The fraction ``delta`` of the faulty tooth pair's stiffness lost at roll ``positions`` in
    [0, 1] (engagement to release).

    Parameters
    ----------
    model : Model
        The assembled model.
    fault : Fault
        A tooth fault of the forced mesh.
    positions : array_like
        Roll positions, in [0, 1].
    field : str, default "faults"
        The field the error names.

    Returns
    -------
    ndarray, shape of ``positions``
        Stiffness loss, dimensionless.

    Raises
    ------
    InputError
        If the stiffness model cannot carry the fault (``<field>.<type>``).
    """
    pinion, gear = spur_pair(model, forced_mesh(model))
    try:
        nodes = _loss(pinion, gear, fault)
    except InputError as err:
        raise InputError(f"{field}.{fault.type}", err.message, err.value) from None
    return np.interp(np.asarray(positions, float), np.linspace(0.0, 1.0, nodes.size), nodes)


#: roll positions at which the PEM stiffness loss is computed (linear between them: a spall's
#: edges are spread over 1/128 of the contact, about the width of its Hertzian contact band)
LOSS_NODES = 129


def _size(fault: Fault) -> dict:
    """The fault's size keys of :func:`cbmsynth.model.tooth_stiffness.stiffness_loss`, SI."""
    if fault.type == "crack":
        return {"depth": fault.size * 1e-3}
    if fault.type == "spall":
        return {"length": fault.size * 1e-3, "width": fault.spall_width * 1e-3}
    return {"fraction": fault.size}


@lru_cache(maxsize=256)
def _loss(pinion, gear, fault: Fault) -> np.ndarray:
    """The stiffness loss of one fault at ``LOSS_NODES`` uniform roll positions (cached: the PEM
    integrals cost milliseconds, and a sweep asks for the same fault at every condition)."""
    x = np.linspace(0.0, 1.0, LOSS_NODES)
    out = ts.stiffness_loss(pinion, gear, fault.type, fault.component, _size(fault), x)
    out.setflags(write=False)
    return out


def _window(length: float, ramp: float, points: int) -> tuple[np.ndarray, np.ndarray]:
    """A tooth's share ``s`` of the mesh over its contact, sampled at the midpoints of ``points``
    per pitch (normalised to a partition of unity), and the roll positions in [0, 1]."""
    n = int(np.ceil(length * points))
    x = (np.arange(n) + 0.5) / points
    reach = int(np.ceil(length)) + 1
    cover = sum(load_sharing_window(x - j, length, ramp) for j in range(-reach, reach + 1))
    return load_sharing_window(x, length, ramp) / cover, np.clip(x / length, 0.0, 1.0)


def loss_over_revolution(model: Model, faults, gear: str) -> np.ndarray:
    """``l(u)``: the fraction of mesh stiffness lost over one revolution of ``gear`` (``"pinion"``
    or ``"gear"``), at ``POINTS_PER_PITCH`` per pitch from tooth 0's engagement, (teeth * P,).

    Parameters
    ----------
    model : Model
        The assembled model.
    faults : iterable of Fault
        Tooth faults (those of other gears are skipped).
    gear : {"pinion", "gear"}
        The gear.

    Returns
    -------
    ndarray, shape (teeth * POINTS_PER_PITCH,)
        Fraction of the mesh stiffness lost, in [0, 1).

    Raises
    ------
    InputError
        If the faults take away all of the mesh stiffness at once.
    """
    mesh = forced_mesh(model)
    teeth = model.meshes[mesh].teeth[0 if gear == "pinion" else 1]
    units = model.config.units
    share, pos = _window(units.load_sharing_pitches, units.load_transfer_pitches, POINTS_PER_PITCH)
    n = teeth * POINTS_PER_PITCH
    loss = np.zeros(n)
    for f in faults:
        if f.component != gear:
            continue
        contribution = share * stiffness_loss(model, f, pos)
        idx = (f.tooth * POINTS_PER_PITCH + np.arange(share.size)) % n
        np.add.at(loss, idx, contribution)
    if loss.max(initial=0.0) >= 1.0:
        raise InputError(
            "faults", f"the {gear}'s faults take away all of the mesh stiffness at once "
            "(neighbouring broken teeth): the linear model cannot carry that", len(faults),
        )
    return loss


def tooth_fault_lines(model: Model, faults, gear: str, input_torque_nm: float, max_order: int):
    """The load lines of ``gear``'s tooth faults at the integer orders ``k = 1..max_order`` of its
    shaft: ``F(theta) = mean + Re sum_k A_k exp(i k theta)``, N.

    Parameters
    ----------
    model : Model
        The assembled model.
    faults : iterable of Fault
        Tooth faults.
    gear : {"pinion", "gear"}
        The gear whose faults are taken.
    input_torque_nm : float
        Input torque, N m.
    max_order : int
        Highest order ``k`` of the gear's shaft.

    Returns
    -------
    orders : ndarray of int, shape (K,)
        Orders ``k`` of the gear's shaft.
    amplitudes : ndarray of complex, shape (K,)
        ``A_k``, N (zeros without a fault on ``gear``).

    Raises
    ------
    InputError
        If the faults take away all of the mesh stiffness, or ``max_order`` is too high for the
        sampling of a revolution.
    """
    loss = loss_over_revolution(model, faults, gear)
    k = np.arange(1, max(int(max_order), 0) + 1)
    if not loss.any():
        return k, np.zeros(k.size, complex)
    w = mesh_normal_load(model, forced_mesh(model), input_torque_nm)
    load = w * loss / (1.0 - loss)
    # the samples are at the midpoints (u + 1/2) / P; A_k = 2 conj-free DFT / N, phase referred to
    # the gear's angle origin
    n = load.size
    spectrum = np.fft.rfft(load)
    if k.size and k[-1] >= n // 2:
        raise InputError("signal.fs_hz", "too high for the fault's sampling of a revolution", k[-1])
    shift = np.exp(-1j * np.pi * k / n)  # midpoint samples: theta_m = 2 pi (m + 1/2) / n
    return k, 2 * spectrum[k] * shift / n
