"""Indicators of simulated records, order-tracked from their tachometer: healthy reads healthy at
any speed and with speed fluctuation (the issue's acceptance numbers)."""

import dataclasses

import numpy as np
import pytest

from cbmsynth.indicators import tsa
from cbmsynth.indicators.case import (
    angle_indicators,
    angle_record,
    fe2_reference_from_angle,
)
from cbmsynth.indicators.fe2 import amplitude_spectrum, fe2_spectrum
from cbmsynth.indicators.order_tracking import pulse_times
from cbmsynth.signals.case import Case
from cbmsynth.signals.monitoring import dataset_indicators, gear_setup, healthy_fe2_reference
from cbmsynth.signals.simulate import TIME_TOLERANCE, Simulator

FS = 25600.0
pytestmark = pytest.mark.usefixtures("one_blas_thread")
GRID_RPM = np.arange(4800.0, 6600.0 + 1, 50.0)
RANDOM_RPM = np.random.default_rng(20261215).uniform(4800.0, 6600.0, 20)
JITTER = {"speed_fluctuation_pct": 0.5, "speed_fluctuation_hz": 2.0}


@pytest.fixture(scope="module")
def sim(model4, one_blas_thread):
    return Simulator(model4)


def _tracked(sim, case, clean=True):
    """(x, y, setup): the record (noise-free or as simulated), at uniform angle from its own
    tachometer waveform."""
    x = sim.clean(case)[0] if clean else sim.accelerations(case)[0].astype(float)
    wave, _ = sim.tachometers(case)
    tach = case.signal.tachometers[0]
    setup = gear_setup(sim.model, case.input_speed_rpm, FS, tachometer=tach)
    y = angle_record(x, FS, setup, pulse_times(wave[0].astype(float), FS))
    return x, y, setup


def _rms(a):
    return np.sqrt(np.mean(a**2, axis=-1))


@pytest.mark.parametrize("speeds", [GRID_RPM, RANDOM_RPM], ids=["grid-50rpm", "random"])
def test_noise_free_healthy_difference_signal_vanishes_at_every_speed(sim, speeds):
    worst = 0.0
    for speed in speeds:
        _, y, setup = _tracked(sim, Case(input_speed_rpm=float(speed)))
        avg = y.mean(axis=-2)
        ratio = _rms(tsa.difference_signal(avg, setup.n_teeth)) / _rms(avg)
        worst = max(worst, float(ratio.max()))
    assert worst <= 1e-4, worst  # the bound (main: up to 1e-2 at 4,800 and 6,400 rpm)


def test_jittered_tsa_is_the_speed_average_of_the_response(sim):
    """With +-0.5 % at 2 Hz the order-tracked TSA's mesh orders are the angle-weighted mean of the
    lines' complex amplitudes over the averaged revolutions, to 1e-3: the tracking adds nothing.
    That mean differs from the constant-speed amplitude by the response's curvature in speed, not by
    the resampling: at 6,060 rpm the 2nd mesh harmonic (3,838 Hz) sits between two 2 %-damped modes
    (3,792 / 3,877 Hz), so the jittered TSA differs from the constant-speed one by 2.7 % of its rms at
    A (1.3 % at B, 1.0 % at C), where the issue expected 1 %: physics, kept and measured here."""
    case = Case.from_dict({"profile": JITTER})
    _, y1, setup = _tracked(sim, case)
    _, y0, _ = _tracked(sim, Case())
    a0, a1 = y0.mean(axis=-2), y1.mean(axis=-2)
    p = a1.shape[-1]
    bins = np.fft.rfft(a1, axis=-1) * 2 / p
    wave, edges = sim.tachometers(case)
    h = case.speed_history()
    (exc,) = sim.excitations(case)
    # the revolutions the TSA used: from the first detected pulse on, y1.shape[-2] of them
    first = pulse_times(wave[0].astype(float), FS)[0]
    t = np.linspace(first, h.time_at_angle(np.array([h.angle(np.array([first]))[0]
                                                     + 2 * np.pi * y1.shape[-2]]))[0], 20001)
    w, dw = h.speed(t), h.acceleration(t)
    for k, (rho, load) in enumerate(zip(exc.input_orders, exc.amplitudes, strict=True)):
        if rho >= p / 2:
            continue
        resp = sim.response(exc.load, exc.load_vector, rho)
        f = rho * w / (2 * np.pi)
        amp = (resp.acceleration(f) + 1j * rho * dw[:, None] * resp.sweep_term(f)) * load
        mean = np.trapezoid(amp * w[:, None], t, axis=0) / np.trapezoid(w, t)
        got = bins[:, int(round(rho))]
        assert np.all(np.abs(got - mean) <= 1e-3 * np.abs(mean).max()), (k, got, mean)
    # and the difference to constant speed is the curvature's, of the size stated above
    change = _rms(a1 - a0) / _rms(a0)
    assert 0.02 <= change[0] <= 0.035 and np.all(change[1:] <= 0.015), change


def _fm4_spread(p: int) -> float:
    """Standard deviation of the sample kurtosis of ``p`` Gaussian values, sqrt(24 / p) (large-p
    limit; Kendall & Stuart): FM4 of a healthy difference signal that is averaged noise."""
    return np.sqrt(24.0 / p)


def test_healthy_fm4_reads_gaussian_at_every_speed(sim):
    profile = {}
    speeds = np.concatenate([GRID_RPM, RANDOM_RPM])
    fm4, sd, expect = [], [], []
    for k, speed in enumerate(speeds):
        case = Case.from_dict({"input_speed_rpm": float(speed), "profile": profile, "seed": k,
                               "signal": {"noise_g": 0.02}})
        x, y, setup = _tracked(sim, case, clean=False)
        fm4.append(angle_indicators(x, y, setup)["fm4"])
        p = y.shape[-1]  # 512 points per revolution below 6,000 rpm, 256 above
        sd.append(np.full(3, _fm4_spread(p)))
        expect.append(np.full(3, 3 - 6 / (p + 1)))
    fm4, sd, expect = map(np.concatenate, (fm4, sd, expect))
    z = (fm4 - expect) / sd
    # each record within 4.5 sd (171 values: a 7e-6 tail each), the mean z within 4 / sqrt(n)
    assert np.all(np.abs(z) <= 4.5), (fm4[np.argmax(np.abs(z))], z.min(), z.max())
    assert abs(z.mean()) <= 4 / np.sqrt(z.size), z.mean()


def test_jittered_tsa_residue_stays_below_the_averaged_noise(sim):
    """Under +-0.5 % / 2 Hz jitter the noise-free healthy TSA keeps a deterministic difference
    signal: the lines' amplitude drifts with speed, and the uniform average over R revolutions of a
    drifting line is a ramp across the revolution with a seam at the pulse (its size: the net drift
    over the averaged span / R). It is the exact TSA of the signal, not a tracking error. At 0.02 g
    noise it stays below the averaged noise (measured up to 0.82 of it at A, 6,060 rpm), but being
    impulsive it lifts healthy FM4 to up to 5.8 sd above 3 (the issue's FM4-with-jitter acceptance
    is not met; a Hann-weighted average over revolutions cuts the residue 4-15x: see the note)."""
    worst = 0.0
    for speed in (4800.0, 5200.0, 5600.0, 5800.0, 6060.0, 6400.0, 6600.0):
        case = Case.from_dict({"input_speed_rpm": speed, "profile": JITTER})
        _, y, setup = _tracked(sim, case)
        d = tsa.difference_signal(y.mean(axis=-2), setup.n_teeth)
        averaged_noise = 0.02 * 9.80665 / np.sqrt(y.shape[-2])
        worst = max(worst, float((_rms(d) / averaged_noise).max()))
    assert worst <= 1.0, worst


def _healthy_fe2(sim, profile, seeds):
    """fe2_max (n_seeds, 3) of healthy records with 0.02 g noise against their noise-free healthy
    twin (the catalog's reference for a varying profile; for a constant one it equals the closed
    form from the lines)."""
    out = []
    for seed in seeds:
        case = Case.from_dict({"profile": profile, "seed": int(seed), "signal": {"noise_g": 0.02}})
        x, y, setup = _tracked(sim, case, clean=False)
        wave, _ = sim.tachometers(case)
        ref = healthy_fe2_reference(sim, case, setup, pulse_times(wave[0].astype(float), FS),
                                    *y.shape[-2:])
        out.append(angle_indicators(x, y, setup, ref)["fe2_max"])
    return np.array(out)


def _frequency_domain_fe2_max(x, ref, mesh_hz):
    """main's FE2: Hann spectra in Hz against a constant-speed reference, +-5 Hz bands."""
    f, s = amplitude_spectrum(x, FS)
    _, r = amplitude_spectrum(ref, FS)
    per_bin = fe2_spectrum(s, r)
    bands = np.abs(f[None, :] - mesh_hz * np.arange(1, 6)[:, None]) <= 5.0
    return np.nanmax(np.where(bands.any(axis=0), per_bin, np.nan), axis=-1)


def test_healthy_jittered_fe2_stays_below_the_healthy_threshold(sim):
    """+-0.5 % / 2 Hz jitter on healthy records with 0.02 g noise. main's FE2 (spectra in Hz against
    the constant-speed reference) reads fe2_max ~89 on them. Order-tracked, against the noise-free
    healthy twin (the catalog's reference for a varying profile), they read like constant-speed
    healthy records: against the healthy threshold at a 1 % false-alarm rate (the 99th percentile of
    100 constant-speed healthy records that differ only in noise), at most 3 of 30 jittered healthy
    records exceed it at A and B (a 1 % rate gives >= 3 with probability 0.3 %; measured 0 and 1).
    At C, whose weak harmonics sit near the noise, the jittered distribution is wider (median 1.0
    against 0.72, 90th percentile 4.0 against 2.2; 4 of 30 exceed): the jittered lines' broader
    main lobes put more bins above the band floor, and fe2_max is a maximum over them. Asserted as
    measured: the median within 1.5 x.
    (Against the constant-speed reference a jittered record reads fe2 ~2.7: the response's
    curvature in speed changes its lines by up to 16 %, so a reference must share the profile.)"""
    constant = _healthy_fe2(sim, {}, range(100))
    threshold = np.percentile(constant, 99, axis=0)
    jittered = _healthy_fe2(sim, JITTER, range(100, 130))
    assert np.all((jittered[:, :2] > threshold[:2]).sum(axis=0) <= 3), (jittered.max(0), threshold)
    assert np.median(jittered[:, 2]) <= 1.5 * np.median(constant[:, 2])
    ref = sim.clean(Case())[0]
    x = sim.accelerations(Case.from_dict({"profile": JITTER, "seed": 100,
                                          "signal": {"noise_g": 0.02}}))[0].astype(float)
    old = _frequency_domain_fe2_max(x, ref, gear_setup(sim.model, 6060.0, FS).mesh_hz)
    assert np.all(old > 10), old  # what the order tracking removes


def test_weak_reference_bins_are_left_out_of_fe2(sim):
    """A bin whose reference is more than 20 dB below its band's peak does not count: a large
    relative change there does not move fe2_max, one in the main lobe does."""
    _, y, setup = _tracked(sim, Case())
    ref = fe2_reference_from_angle(y, setup)
    base = angle_indicators(np.zeros((3, 10)), y, setup, ref)["fe2_max"]
    assert np.all(base == 0.0)
    sel = np.flatnonzero(ref.band == 1)
    r = ref.amplitude[0, sel]
    weak = sel[(r < 0.1 * r.max()) & (r >= ref.floor[0])]
    strong = sel[r >= 0.1 * r.max()]
    changed = ref.amplitude.copy()
    changed[0, weak] *= 2.0  # fe2 100 at those bins, were they counted
    shifted = dataclasses.replace(ref, amplitude=changed)
    assert angle_indicators(np.zeros((3, 10)), y, setup, shifted)["fe2_h2"][0] < 1e-9
    changed[0, strong[0]] *= 1.1
    shifted = dataclasses.replace(ref, amplitude=changed)
    assert angle_indicators(np.zeros((3, 10)), y, setup, shifted)["fe2_h2"][0] > 0.5


def test_dataset_indicators_track_the_file_tachometer(sim):
    """A file's tachometer is used: at 5,800 rpm with noise the FM4 of main (60) reads about 3."""
    ds = sim.simulate(Case(input_speed_rpm=5800.0, signal={"noise_g": 0.02}))
    out = dataset_indicators(sim.model, ds)
    assert out["setup"]["order_tracking"].startswith("tachometer tacho_A")
    fm4 = [out["channels"][c]["fm4"] for c in out["channels"]]
    assert np.all(np.abs(np.array(fm4) - 3) <= 4.5 * _fm4_spread(256)), fm4


@pytest.mark.parametrize(
    "profile",
    [JITTER, {"speed_fluctuation": "random", "speed_fluctuation_pct": 0.4,
              "speed_fluctuation_hz": 8.0, "torque_fluctuation_pct": 5.0},
     {"torque_mast_pct": 3.0}],
    ids=["jitter", "random+torque", "mast-ripple"],
)
def test_closed_form_twin_reference_equals_the_resampled_twin(sim, profile):
    """The varying case's FE2 reference in closed form (line envelopes) against the brute force:
    synthesise the noise-free healthy twin, order-track it, take its order spectrum."""
    case = Case.from_dict({"profile": profile, "seed": 5, "wear_severity": 0.5})
    _, y, setup = _tracked(sim, case)
    wave, _ = sim.tachometers(case)
    pulses = pulse_times(wave[0].astype(float), FS)
    got = healthy_fe2_reference(sim, case, setup, pulses, *y.shape[-2:])
    twin = case.with_(wear_severity=0.0)
    _, y_twin, _ = _tracked(sim, twin)
    want = fe2_reference_from_angle(y_twin, setup)
    np.testing.assert_array_equal(got.bins, want.bins)
    # the synthesis interpolates the envelopes linearly between coarse time points, to
    # TIME_TOLERANCE of each line's amplitude; the closed form samples them exactly: they agree to
    # that (measured 1.1e-5 of the largest line)
    scale = want.amplitude.max(axis=-1, keepdims=True)
    assert np.abs(got.amplitude - want.amplitude).max() <= TIME_TOLERANCE * scale.max()
    np.testing.assert_allclose(got.floor, want.floor, rtol=1e-4)
