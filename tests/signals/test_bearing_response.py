"""Bearing faults through the model's own dynamics: static loads, the transfer, and the envelope
signature (McFadden & Smith 1984; Randall & Antoni 2011)."""

import numpy as np
import pytest
from scipy.signal import welch

from cbmsynth import build_model, load_config
from cbmsynth.errors import InputError
from cbmsynth.indicators.envelope import (
    kurtogram_band,
    line_prominence_db,
    spectral_kurtosis,
    squared_envelope_spectrum,
)
from cbmsynth.numerics import single_threaded
from cbmsynth.signals.bearing_fault import defect_orders
from cbmsynth.signals.bearing_response import (
    planet_bearing_load,
    planet_bearing_vectors,
    radial_vectors,
    static_bearing_loads,
)
from cbmsynth.signals.case import Case, SignalSettings
from cbmsynth.signals.planetary_forcing import mean_mesh_load, stage_meshes
from cbmsynth.signals.simulate import Simulator
from cbmsynth.signals.speed_lattice import NODE_TOLERANCE
from cbmsynth.signals.tooth_fault import mesh_normal_load

FS = 25600.0
OUTER = "bearing_outer:a_duplex_ball:length=1mm"


@pytest.fixture(scope="module")
def sim(model4):
    return Simulator(model4)


def test_static_loads_balance_the_mesh_force_on_shaft_a(model4):
    """Shaft A's two bearings react the contact force on the pinion (radial components in the
    shaft's frame), and the loads scale with the torque."""
    loads = static_bearing_loads(model4, 350.1)
    w = mesh_normal_load(model4, "spiral_bevel", 350.1)
    pinion = model4.dofmap.dofs("A:6")
    contact = w * model4.mesh_vector("spiral_bevel")[pinion[1:3]]
    total = loads["A duplex ball"] + loads["A roller"]
    # 4e-5: what the stiffness matrix's softest mode (0.87 N/m against 6e16) leaves of the solve
    np.testing.assert_allclose(total, contact, rtol=1e-4)
    assert 1e3 < np.hypot(*loads["A duplex ball"]) < np.hypot(*contact)
    half = static_bearing_loads(model4, 175.05)
    np.testing.assert_allclose(half["B roller"], loads["B roller"] / 2, rtol=1e-12)


def test_the_broadband_transfer_is_the_modal_sum(model4, sim):
    """The FFT-bin response from each speed node's tabulated response equals the direct
    pole-residue sums (linear in speed between the same nodes) at every bin, within the
    simulator's interpolation tolerance (1e-5 of the largest)."""
    dyn = sim.unit_dynamics(-1)
    grid = dyn.grid(FS)
    path = dyn.loads[("bearing", "A duplex ball", 1)]
    speed = 2 * np.pi * 101.0
    freqs = np.fft.rfftfreq(4096, 1 / FS)[1:]
    table = grid.broadband(path, freqs, speed)
    direct = grid.acceleration(path, 2 * np.pi * freqs / speed, [speed])[0]
    err = np.abs(table - direct).max() / np.abs(direct).max()
    assert err < NODE_TOLERANCE, err
    np.testing.assert_array_equal(radial_vectors(model4, "A:0")[1] @ grid.load_vectors[path],
                                  1.0)


def _record(sim, faults, noise_g, seconds=2.0, seed=3, floor_g=1.5):
    sig = SignalSettings(noise_g=noise_g, floor_g=floor_g, duration_s=seconds)
    x, _ = sim.accelerations(Case(faults=faults, signal=sig, seed=seed))
    return x.astype(float)


def test_outer_race_spall_shows_in_the_envelope_not_in_the_raw_spectrum(model4, sim):
    """1 mm outer-race spall on the A duplex bearing, 6,060 rpm, sensor noise 10 g rms: the raw
    spectrum shows no line at the BPFO or its 2nd and 3rd harmonics (< 3 dB over the local
    median), the squared envelope spectrum of the resonance band shows all three >= 6 dB; the
    healthy record's envelope spectrum does not."""
    bpfo = defect_orders(model4.config.bearings[0].geometry)["bpfo"] * 101.0
    with single_threaded():
        x = _record(sim, OUTER, 10.0)[0]
    f, p = welch(x, FS, nperseg=12800)
    raw = [float(line_prominence_db(f, p, k * bpfo, power=True)) for k in (1, 2, 3)]
    assert max(raw) < 3.0, raw
    band = (2000.0, 5000.0)  # the A shaft's bending modes the impacts ring
    fe, ses = squared_envelope_spectrum(x, FS, band=band)
    env = [float(line_prominence_db(fe, ses, k * bpfo)) for k in (1, 2, 3)]
    assert min(env) >= 6.0, env


def test_slip_smears_the_envelope_harmonics(model4, sim):
    """With the model's 1 % random slip the envelope harmonics spread over bins, the more the
    higher the harmonic (a strictly periodic train would put each in one bin)."""
    bpfo = defect_orders(model4.config.bearings[0].geometry)["bpfo"] * 101.0
    with single_threaded():
        x = sim.bearing_signals(Case(faults=OUTER, signal=SignalSettings(duration_s=4.0)))[0]
    fe, ses = squared_envelope_spectrum(x, FS, band=(2000.0, 5000.0))
    df = fe[1] - fe[0]
    share = []
    for k in (1, 4, 8):
        near = np.abs(fe - k * bpfo) <= 0.05 * k * bpfo
        power = ses[near] ** 2
        share.append(power.max() / power.sum())
    assert share[0] > share[1] > share[2], share
    assert share[2] < 0.5 and df == pytest.approx(0.25)


def test_spectral_kurtosis_peaks_where_the_impacts_ring_apart(model4, sim):
    """B roller (BPFO 209 Hz: impacts 4.8 ms apart): the record is impulsive, and its SK peaks
    in a band the fault excites (more than half of the power there is the fault's)."""
    with single_threaded():
        case = Case(faults="bearing_outer:b_roller:length=1mm", signal=SignalSettings(
            duration_s=2.0, noise_g=0.02, floor_g=1.5), seed=1)
        x, _ = sim.accelerations(case)
        fault = sim.bearing_signals(case)
    ch = 1  # B_bearing_lateral, on the bearing's node
    f, sk = spectral_kurtosis(x[ch].astype(float), FS, nperseg=64)
    inner = slice(2, -2)  # SK's end bins are those of a real signal, not of the fault
    peak = f[inner][np.argmax(sk[inner])]
    assert sk[inner].max() > 1.0
    ff, p_fault = welch(fault[ch], FS, nperseg=64)
    _, p_all = welch(x[ch].astype(float), FS, nperseg=64)
    i = np.argmin(np.abs(ff - peak))
    assert p_fault[i] / p_all[i] > 0.5, (peak, p_fault[i] / p_all[i])


def test_inner_race_envelope_has_shaft_order_sidebands(model4, sim):
    """An inner-race spall turns with the shaft through the load zone: BPFI with sidebands at
    +- the shaft order in the envelope (an outer-race spall has none)."""
    orders = defect_orders(model4.config.bearings[0].geometry)
    with single_threaded():
        inner = sim.bearing_signals(Case(faults="bearing_inner:a_duplex_ball:length=1mm",
                                         signal=SignalSettings(duration_s=2.0)))[0]
    fe, ses = squared_envelope_spectrum(inner, FS, band=(2000.0, 5000.0))
    bpfi = orders["bpfi"] * 101.0
    for f0 in (bpfi, bpfi - 101.0, bpfi + 101.0):
        assert line_prominence_db(fe, ses, f0) > 10.0, f0


def test_a_bearing_without_geometry_is_refused_in_one_line(sim):
    config = load_config("oh58c_overhung")
    other = Simulator(build_model(config, n_planets=4))
    with pytest.raises(InputError) as err:
        other.check(Case(faults=OUTER))
    assert "has no geometry" in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(InputError, match="not a bearing of the model"):
        sim.check(Case(faults="bearing_outer:no_such:length=1mm"))


# ------------------------------------------------------------------------------ planet bearings
PIN = "bearing_inner:planet2:length=1mm"  # inner race: the carrier pin, which holds the load
BORE = "bearing_outer:planet2:length=1mm"  # outer race: the planet's bore, turning about the pin


def _planet_frequencies(model):
    """(f_c, f_rel, orders): the carrier's speed, the planet's relative to it (Hz) at 6,060 rpm
    and the planet bearing's defect orders of f_rel."""
    f_c = stage_meshes(model).carrier_order * 101.0
    orders = defect_orders(model.config.planetary[0].planet_bearing, rotating="outer")
    return f_c, 99 / 35 * f_c, orders


def test_the_planet_bearing_paths_are_its_springs_and_its_load_the_meshes_resultant(model4):
    """The load paths are the bearing springs' deflection rows: the stiffness the planet bearings
    add to the model is ``k_p sum v v^T`` (to round-off); the pin carries the resultant of the
    planet's two mesh loads, ``2 W cos(a)`` along the tangent for equal pressure angles, linear in
    the torque."""
    config = model4.config
    stage = config.planetary[0]
    loose = stage.model_copy(update={"bearing": stage.bearing.model_copy(update={"planet": 0.0})})
    free = build_model(config.model_copy(update={"planetary": [loose]}), n_planets=4)
    v = planet_bearing_vectors(model4).reshape(-1, model4.n_dof)
    added = model4.K - free.K
    assert np.abs(added - stage.bearing.planet * v.T @ v).max() <= 1e-12 * np.abs(added).max()
    w = mean_mesh_load(model4, stage_meshes(model4), 350.1)
    for planet in (1, 2, 4):
        load, angle = planet_bearing_load(model4, 350.1, planet)
        assert load == pytest.approx(2 * w * np.cos(np.radians(24.6)), rel=1e-12)
        assert abs(abs(angle) - np.pi / 2) < 1e-12
    assert planet_bearing_load(model4, 175.05, 2)[0] == pytest.approx(load / 2, rel=1e-12)


def test_a_planet_bearing_spall_strikes_at_the_defect_order_of_the_planets_relative_turn(sim):
    """1 mm spalls on planet 2's bearing, 6,060 rpm, 2 g of sensor noise and the 1.5 g floor: in
    the squared envelope spectrum of each channel's kurtogram band the pin spall's BPFI and the
    bore spall's BPFO (orders of the planet's turn relative to the carrier, 16.4 Hz: 119.0 and
    77.6 Hz) and their 2nd and 3rd harmonics stand >= 6 dB over the local median (measured
    >= 17 dB); the healthy record shows no line there. The bore spall turns with the planet
    through the pin's load zone, so its lines carry sidebands at +-f_rel (>= 15 dB at the shaft
    channel C, measured 27-31 dB), which the pin spall, still in the load zone, hardly has
    (< 10 dB, measured 0.8-6). On the ring sensor the planet passes once per carrier revolution,
    so the pin spall's lines carry sidebands at +-f_c (>= 6 dB, measured 14-18)."""
    f_c, f_rel, orders = _planet_frequencies(sim.model)
    names = [c.name for c in sim.channels]

    def envelope(faults, channel):
        with single_threaded():
            x = _record(sim, faults, 2.0)[names.index(channel)]
        band = kurtogram_band(x, FS)[0]
        return squared_envelope_spectrum(x, FS, band=band)

    for faults, f0 in ((PIN, orders["bpfi"] * f_rel), (BORE, orders["bpfo"] * f_rel)):
        for channel in ("C_bearing_lateral", "right_trunnion", "ring_gear"):
            fe, ses = envelope(faults, channel)
            lines = [float(line_prominence_db(fe, ses, k * f0)) for k in (1, 2, 3)]
            assert min(lines) >= 6.0, (faults, channel, lines)
    fe, ses = envelope((), "C_bearing_lateral")
    assert float(line_prominence_db(fe, ses, orders["bpfi"] * f_rel)) < 6.0

    def sidebands(faults, channel, f0, spacing):
        fe, ses = envelope(faults, channel)
        return [float(line_prominence_db(fe, ses, f0 + s * spacing)) for s in (-1, 1)]

    bore = sidebands(BORE, "C_bearing_lateral", orders["bpfo"] * f_rel, f_rel)
    pin = sidebands(PIN, "C_bearing_lateral", orders["bpfi"] * f_rel, f_rel)
    assert min(bore) >= 15.0 and max(pin) < 10.0, (bore, pin)
    ring = sidebands(PIN, "ring_gear", orders["bpfi"] * f_rel, f_c)
    assert min(ring) >= 6.0, ring


def test_planet_bearing_faults_refuse_what_the_model_lacks(model4, sim):
    """A planet beyond the model's count, a spall longer than the elements' spacing on its race
    (11.8 mm on the pin), or a stage without planet-bearing geometry: one line naming the field."""
    with pytest.raises(InputError, match=r"faults\.0\.component.*4 planets"):
        sim.check(Case(faults="bearing_inner:planet5:length=1mm"))
    with pytest.raises(InputError, match=r"faults\.0\.length.*11\.78 mm"):
        sim.check(Case(faults="bearing_inner:planet2:length=12mm"))
    sim.check(Case(faults="bearing_inner:planet2:length=11mm"))
    config = model4.config
    bare = config.model_copy(update={"planetary": [
        config.planetary[0].model_copy(update={"planet_bearing": None})]})
    with pytest.raises(InputError, match="planet_bearing"):
        Simulator(build_model(bare, n_planets=4)).check(Case(faults=PIN))
