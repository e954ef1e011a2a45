"""Indicators of simulated records, order-tracked from their tachometer: healthy reads healthy at
any speed and with speed fluctuation (the issue's acceptance numbers)."""

import dataclasses
import functools

import numpy as np
import pytest

from cbmsynth.indicators import gear, tsa
from cbmsynth.indicators.fe2 import amplitude_spectrum, fe2_spectrum
from cbmsynth.indicators.indicator_set import (
    angle_indicators,
    angle_record,
    fe2_reference_from_angle,
    gear_set_tsa,
    near_synchronous_orders,
    record_regime,
)
from cbmsynth.indicators.order_tracking import (
    pulse_times,
    regime_synchronous_average,
    synchronous_average,
    synchronous_weights,
)
from cbmsynth.signals.case import Case
from cbmsynth.signals.monitoring import (
    dataset_indicators,
    gear_setup,
    gear_side_record,
    healthy_fe2_reference,
    twin_fe2_reference,
)
from cbmsynth.signals.simulate import TIME_TOLERANCE, Simulator
from helpers import SHAFT_CHANNELS

FS = 25600.0
pytestmark = pytest.mark.usefixtures("one_blas_thread")
GRID_RPM = np.arange(4800.0, 6600.0 + 1, 50.0)
RANDOM_RPM = np.random.default_rng(20261215).uniform(4800.0, 6600.0, 20)
JITTER = {"speed_fluctuation_pct": 0.5, "speed_fluctuation_hz": 2.0}


@pytest.fixture(scope="module")
def sim(model4, one_blas_thread):
    """The order-tracking and TSA machinery on the shaft channels, with the lines synchronous with
    the monitored shafts (the spiral-bevel source): what it must reproduce exactly. The planetary
    stage's lines, at orders of the carrier, are the subject of the tests at the end."""
    return Simulator(model4, SHAFT_CHANNELS, planetary=[])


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


def _regime_tsa(sim, case, clean=True):
    """(x, y, setup, regime, tsa): the record order-tracked and averaged at its mean regime."""
    x, y, setup = _tracked(sim, case, clean)
    wave, _ = sim.tachometers(case)
    regime = record_regime(x.shape[-1], FS, setup, pulse_times(wave[0].astype(float), FS),
                           y.shape[-2])
    return x, y, setup, regime, regime_synchronous_average(y, *regime)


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
    the resampling: the jittered TSA's change from the constant-speed one is the change those means
    predict (to 1e-4 of itself, measured; asserted to 2 %). At 6,060 rpm it is 0.49 % of the TSA's
    rms at A, 1.6 % at B and 0.84 % at C (the issue expected 1 %), carried mostly by the 1st mesh
    harmonic (1,919 Hz, whose mean moves by 1.0 / 1.6 / 0.84 %: it lies between a lateral mode pair
    at 1,878 Hz and a lateral-torsional mode at 1,968 Hz, within about one 2 %-damped bandwidth),
    which holds nearly all of B's and C's TSA. (In the overhung layout, `oh58c_overhung`, the 2nd
    harmonic sat between two shaft-A modes at 3,792 / 3,877 Hz and moved by 2.8 %: 2.7 % at A.)"""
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
    bins0 = np.fft.rfft(a0, axis=-1) * 2 / p
    moved, held = 0.0, 0.0
    for k, (rho, load) in enumerate(zip(exc.input_orders, exc.amplitudes, strict=True)):
        if rho >= p / 2:
            continue
        resp = sim.response(exc.load, exc.load_vector, rho)
        f = rho * w / (2 * np.pi)
        amp = (resp.acceleration(f) + 1j * rho * dw[:, None] * resp.sweep_term(f)) * load
        mean = np.trapezoid(amp * w[:, None], t, axis=0) / np.trapezoid(w, t)
        got = bins[:, int(round(rho))]
        assert np.all(np.abs(got - mean) <= 1e-3 * np.abs(mean).max()), (k, got, mean)
        const = bins0[:, int(round(rho))]
        moved, held = moved + np.abs(mean - const) ** 2, held + np.abs(const) ** 2
    # and the difference to constant speed is the curvature's, of the size stated above
    change = _rms(a1 - a0) / _rms(a0)
    np.testing.assert_allclose(change, np.sqrt(moved / held), rtol=0.02)
    assert change[0] <= 0.01 and change[2] <= 0.01 and 0.01 <= change[1] <= 0.025, change


def test_jittered_regime_average_keeps_the_lines_and_drops_the_seam(sim):
    """The regime-aware average (revolutions regressed on their speed deviation u, u^2 - <u^2> and
    the rate terms v, u v, u^2 v, evaluated at v = 0) keeps the mesh orders of the same tapered
    mean without the regression (the revolutions' mean amplitude, to 1.1e-3 of the line: measured
    <= 1.02e-3, at B at 6,060 rpm; with the plain mean both sides were <= 1e-3 apart, but the taper
    weights the jitter's rate terms unevenly, and the unregressed tapered mean keeps a little of
    them, which the regression removes) and
    removes the rate-induced seam at the other orders (noise-free difference signal below 0.1 of
    that mean's).
    It is not the constant-speed TSA: the lines' mean amplitude
    differs from it by the response's curvature in speed, 0.49 % at A and 1.6 % at B at 6,060 rpm
    (the issue expected 1 %). Evaluating at u = 0 instead (a u^2 regressor) would give the
    constant-speed TSA to 0.06 %, at the price of 1.77x the TSA's noise (a sine's u^2 is never 0 on
    average): not worth 5 dB of a HUMS's signal-to-noise ratio."""
    for speed in (4800.0, 5600.0, 6060.0, 6600.0):
        case = Case.from_dict({"input_speed_rpm": speed, "profile": JITTER})
        _, y, setup, _, avg = _regime_tsa(sim, case)
        plain = synchronous_average(y)  # the same taper, without the regime regression
        p = plain.shape[-1]
        mesh = 19 * np.arange(1, 6)
        mesh = mesh[mesh < p // 2]
        f_avg, f_plain = np.fft.rfft(avg, axis=-1), np.fft.rfft(plain, axis=-1)
        scale = np.abs(f_plain[:, mesh]).max(axis=-1, keepdims=True)
        assert np.all(np.abs(f_avg[:, mesh] - f_plain[:, mesh]) <= 1.1e-3 * scale), speed
        d_avg = _rms(tsa.difference_signal(avg, setup.n_teeth))
        d_plain = _rms(tsa.difference_signal(plain, setup.n_teeth))
        assert np.all(d_avg <= 0.1 * d_plain), (speed, d_avg, d_plain)


@functools.lru_cache(maxsize=8)
def _gaussian_fm4(p: int, n_draws: int = 20000) -> np.ndarray:
    """FM4 of ``n_draws`` difference signals of Gaussian white TSAs of ``p`` points (seeded): the
    healthy spread when the difference signal is averaged noise. The sample kurtosis of a few
    hundred values is right-skewed (its sd is sqrt(24 / p) only in the limit), so the bounds come
    from this distribution, not from a normal approximation."""
    rng = np.random.default_rng(p)
    noise = rng.standard_normal((n_draws, p))
    return gear.fm4(tsa.difference_signal(noise, 19))


@pytest.mark.parametrize("profile", [{}, JITTER], ids=["constant", "jitter"])
def test_healthy_fm4_reads_gaussian_at_every_speed(sim, profile):
    """Healthy records with 0.02 g noise at 57 speeds (4,800-6,600 rpm every 50 rpm and 20 random
    ones), 3 channels, constant speed and +-0.5 % / 2 Hz jitter: FM4 is the Gaussian value. Every
    record lies within the range of 20,000 Gaussian draws (a tail of 5e-5 each, 171 records) and
    the mean of their percentiles is 0.5 within 4 standard errors. With jitter this needs the
    regime-aware average (plain mean: FM4 up to 4.7, the seam)."""
    speeds = np.concatenate([GRID_RPM, RANDOM_RPM])
    pct = []
    for k, speed in enumerate(speeds):
        case = Case.from_dict({"input_speed_rpm": float(speed), "profile": profile, "seed": k,
                               "signal": {"noise_g": 0.02}})
        x, y, setup, regime, _ = _regime_tsa(sim, case, clean=False)
        fm4 = angle_indicators(x, y, setup, regime=regime)["fm4"]
        ref = _gaussian_fm4(y.shape[-1])  # 288-320 points per revolution below 6,000 rpm
        assert np.all((fm4 >= ref.min()) & (fm4 <= ref.max())), (speed, fm4)
        pct.append(np.searchsorted(np.sort(ref), fm4) / ref.size)
    pct = np.concatenate(pct)
    assert abs(pct.mean() - 0.5) <= 4 * np.sqrt(1 / 12 / pct.size), pct.mean()


def test_jittered_tsa_residue_stays_below_the_averaged_noise(sim):
    """Under +-0.5 % / 2 Hz jitter the noise-free healthy TSA keeps a deterministic difference
    signal. With the plain mean it is a seam: a line whose amplitude drifts with speed averages to a
    ramp across the revolution with a step at the pulse (net drift over the span / R), up to 0.37 of
    the averaged 0.02 g noise (B, 5,200 rpm; 0.82 at A in the overhung layout) and impulsive
    (healthy FM4 up to 4.7 with noise). The regime-aware average removes the rate-induced part: what
    is left is below 0.05 of the averaged noise at every speed and channel (measured 0.012), and
    below a fifth of what the plain mean leaves in every record where the seam matters (above the
    same 0.05 of the averaged noise: measured 16-110x less; 29.5x for the worst records, 0.37
    against 0.012).
    With the 4 planets at their assembled positions one record's seam is small to begin with (B at
    6,400 rpm: 0.024 of the averaged noise, 4.6x the regime average's 0.005)."""
    worst_plain, worst = 0.0, 0.0
    for speed in (4800.0, 5200.0, 5600.0, 5800.0, 6060.0, 6400.0, 6600.0):
        case = Case.from_dict({"input_speed_rpm": speed, "profile": JITTER})
        _, y, setup, _, avg = _regime_tsa(sim, case)
        averaged_noise = 0.02 * 9.80665 / np.sqrt(y.shape[-2])
        d_plain = tsa.difference_signal(y.mean(axis=-2), setup.n_teeth)
        d = tsa.difference_signal(avg, setup.n_teeth)
        worst_plain = max(worst_plain, float((_rms(d_plain) / averaged_noise).max()))
        worst = max(worst, float((_rms(d) / averaged_noise).max()))
        # what the plain mean leaves, record by record: the seam the regime average removes
        matters = _rms(d_plain) > 0.05 * averaged_noise
        assert np.all(_rms(d_plain)[matters] >= 5 * _rms(d)[matters]), (
            speed, _rms(d_plain), _rms(d))
    assert worst <= 0.05, worst
    assert worst_plain >= 5 * worst, (worst_plain, worst)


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
    At C, whose weak harmonics sit near the noise, the jittered distribution is wider (median 0.50
    against 0.36, 90th percentile 1.3 against 1.1; 0 of 30 exceed; in the overhung layout 1.0
    against 0.72 and 4 of 30): the jittered lines' broader main lobes put more bins above the band
    floor, and fe2_max is a maximum over them. Asserted as measured: the median within 1.5 x.
    (Against the constant-speed reference a jittered record reads fe2_max ~0.9 at A and C, 0.1 at
    B, median of 10 seeds (2.7 at A in the overhung layout): the response's curvature in speed
    moves its lines, so a reference must share the profile.)"""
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
    ref = _gaussian_fm4(256)
    assert np.all((np.array(fm4) >= ref.min()) & (np.array(fm4) <= ref.max())), fm4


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


# ------------------------------------------------------------ with the planetary stage as a source
@pytest.fixture(scope="module")
def full_sim(model4, one_blas_thread):
    """Every source and channel: the spiral bevel, the planetary meshes, shaft and casing channels."""
    return Simulator(model4)


@pytest.mark.parametrize(
    ("profile", "unit"),
    [(JITTER, None), ({"torque_fluctuation_pct": 5.0}, 3)],
    ids=["jitter", "torque-ripple-unit"],
)
def test_closed_form_twin_reference_holds_with_the_planetary_stage_and_units(full_sim, profile,
                                                                             unit):
    """With the planetary stage's carrier orders beside every pinion order and a unit's
    hunting-tooth comb, many lines share each bin of the record: their complex spectra add, each
    with its own phase at the first pulse. Every channel, shaft, casing and ring sensor, within
    TIME_TOLERANCE of its own largest band line (measured <= 2e-6; taking one line per bin left
    the bevel mesh harmonics out of B and C, and dropping the lines' phases put the ring sensor's
    third harmonic 9 % off)."""
    case = Case.from_dict({"profile": profile, "seed": 5, "wear_severity": 0.5, "unit": unit,
                           "input_speed_rpm": 5400.0})
    _, y, setup = _tracked(full_sim, case)
    wave, _ = full_sim.tachometers(case)
    pulses = pulse_times(wave[0].astype(float), FS)
    got = healthy_fe2_reference(full_sim, case, setup, pulses, *y.shape[-2:])
    want = twin_fe2_reference(full_sim, case, setup, pulses, *y.shape[-2:])
    np.testing.assert_array_equal(got.bins, want.bins)
    scale = want.amplitude.max(axis=-1, keepdims=True)
    assert np.all(np.abs(got.amplitude - want.amplitude) <= TIME_TOLERANCE * scale), (
        (np.abs(got.amplitude - want.amplitude) / scale).max(axis=-1))


def _comb_gain(weights, o):
    """|sum_r w_r exp(2 pi i o r)|: the synchronous average's gain for a line of shaft order o."""
    r = np.arange(weights.size)
    return np.abs(np.exp(2j * np.pi * np.outer(o, r)) @ weights)


def test_planetary_lines_leak_into_the_tsa_as_the_comb_predicts(full_sim):
    """The planetary meshes' lines are orders of the carrier, not of the pinion: the average over
    N revolutions passes a line of pinion order ``o`` with its comb's gain ``|sum_r w_r exp(2 pi i
    o r)|`` (the plain mean: ``|sin(pi N o) / (N sin(pi o))|``) and the difference signal keeps
    what it passes. Noise-free, at 4,800 and 6,060 rpm, the difference signal's energy on every
    shaft and casing channel lies between the comb's prediction for the lines added incoherently
    and its coherent bound (within 25 %), for the plain mean and for the tapered average; the taper
    passes >= 15 dB less of it on every channel but the ring sensor (measured 17-66 dB: what is
    left are the lines within its main lobe of a pinion order, e.g. carrier order 296 = 3 x 99 - 1
    at pinion order 16.974), where the carrier comb puts a line within the main lobe of every
    pinion order (it passes more: +8 dB at 4,800 rpm); without the stage it vanishes."""
    channels = np.array([c.name != "ring_gear" for c in full_sim.channels])
    for speed in (4800.0, 6060.0):
        case = Case(input_speed_rpm=speed)
        _, y, setup = _tracked(full_sim, case)
        n_revs = y.shape[-2]
        orders, amp = full_sim.line_amplitudes(case, np.zeros(1))
        o = orders / (setup.shaft_hz / (speed / 60.0))
        planetary = np.abs(o - np.rint(o)) > 1e-6
        got = {}
        for name, weights, avg in (
            ("plain", np.full(n_revs, 1 / n_revs), y.mean(axis=-2)),
            ("tapered", synchronous_weights(n_revs), synchronous_average(y)),
        ):
            passed = np.abs(amp[0][:, planetary]) * _comb_gain(weights, o[planetary])
            incoherent = np.sqrt(np.sum(passed**2, axis=1) / 2)
            coherent = passed.sum(axis=1) / np.sqrt(2)
            got[name] = _rms(tsa.difference_signal(avg, setup.n_teeth))
            ok = (got[name] >= 0.75 * incoherent) & (got[name] <= 1.25 * coherent)
            assert np.all(ok[channels]), (speed, name, got[name] / incoherent)
        assert np.all(got["tapered"][channels] <= 10 ** (-15 / 20) * got["plain"][channels]), (
            speed, got)
    _, y, setup = _tracked(Simulator(full_sim.model, planetary=[]), Case(input_speed_rpm=4800.0))
    d = tsa.difference_signal(synchronous_average(y), setup.n_teeth)
    assert _rms(d).max() <= 1e-4 * _rms(synchronous_average(y)).max()


def test_healthy_fm4_with_the_planetary_source_reads_gaussian(full_sim):
    """Healthy records with every source, 0.02 g noise, all 7 channels, at 4,800-6,600 rpm every
    150 rpm at constant speed and at 4,800 and 6,600 rpm with +-0.5 % / 2 Hz jitter. Through the
    tapered average the planetary lines no longer reach the difference signal, so on the shaft
    and casing channels FM4 is the Gaussian value: every record within the range of 20,000
    Gaussian draws and each channel's mean within 0.25 of theirs (3.3 standard errors of the 15
    records; through the plain mean the leakage gave 1.6-3.3, most below 2.8). The ring sensor's
    FM4 stays below the Gaussian mean (a healthy reading): its difference signal is the carrier
    comb's near-synchronous lines, sinusoids, which no average over 1 s of the pinion removes.
    The ``gear_`` FM4 (the TSA of shaft B, with the planetary mesh's near-synchronous lines fitted
    and removed) stays below 4 on every channel and record, each channel's mean within 0.4 of 3.
    At constant speed on B, C and the casing it is the Gaussian value: every record within the
    range of 20,000 Gaussian TSAs put through the same gear-side processing (removing only the
    lines' nearest orders left their leakage: single records 1.97-3.88). Channel A too, now that
    the gear-side TSA stops at the resampler's accurate band (0.41 fs): the planetary harmonics
    at 0.44-0.49 fs that A hears most passed its transition band imperfectly (10 mg in the
    noise-free gear-side difference signal at 6,000 rpm), and read 2.0-2.1 at 4,950 and
    6,000 rpm."""
    ring = np.array([c.name == "ring_gear" for c in full_sim.channels])
    gaussian_gear = ~ring
    values, gear_values = [], []
    for profile, speeds in (({}, GRID_RPM[::3]), (JITTER, GRID_RPM[::36])):
        for k, speed in enumerate(speeds):
            case = Case.from_dict({"input_speed_rpm": float(speed), "profile": profile,
                                   "seed": k, "signal": {"noise_g": 0.02}})
            x, y, setup, regime, _ = _regime_tsa(full_sim, case, clean=False)
            wave, _ = full_sim.tachometers(case)
            side = gear_side_record(full_sim.model, case, x, case.signal.tachometers[0],
                                    pulse_times(wave[0].astype(float), FS))
            out = angle_indicators(x, y, setup, regime=regime, gear=side)
            values.append(out["fm4"])
            gear_values.append(out["gear_fm4"])
            if not profile:
                y_gear, setup_gear, _ = side
                noise = np.random.default_rng(y_gear.shape[-1]).standard_normal(
                    (20000, y_gear.shape[-1]))
                ref_gear = gear_set_tsa(noise, setup_gear, y_gear.shape[-2])["fm4"]
                g = out["gear_fm4"][gaussian_gear]
                assert np.all((g >= ref_gear.min()) & (g <= ref_gear.max())), (speed, g)
            ref = _gaussian_fm4(y.shape[-1])
            fm4 = values[-1]
            assert np.all((fm4[~ring] >= ref.min()) & (fm4[~ring] <= ref.max())), (
                speed, profile, fm4)
            assert np.all(fm4[ring] < ref.mean()), (speed, profile, fm4)
    means = np.mean(values, axis=0)[~ring]
    assert np.all(np.abs(means - ref.mean()) <= 0.25), means
    # the TSA of the gear's shaft (B, 23-27 revolutions) with the planetary mesh's near-synchronous
    # harmonics removed: the plain mean left it at 1.6-2.5 on every channel; without its own
    # regime regression the jittered records read 4.5-5.9
    gear_values = np.array(gear_values)
    assert np.all(gear_values < 4.0), gear_values.max(axis=0)
    assert np.all(np.abs(gear_values.mean(axis=0) - 3.0) <= 0.4), gear_values.mean(axis=0)


def test_the_other_meshes_near_synchronous_orders_follow_the_tooth_counts(model4):
    """The planetary mesh is 99 x 27/126 = 21.214 orders of shaft B (the sun's) and 99 x 27/126 x
    19/71 = 5.677 of the pinion's: within the tapered 1 s average's main lobe (4/R orders) of an
    integer order fall harmonics 4, 5, 9, 10, 14, 18 of B below its top order (the resampler's
    accurate band, 0.41 fs: 388 at 6,060 rpm; harmonic 19, 403, lies above it) (14 exactly, 297),
    and harmonic 3 of the pinion (17.03) below its Nyquist order; a longer average keeps only the
    exact one."""
    pinion = gear_setup(model4, 6060.0, FS)
    gear = gear_setup(model4, 6060.0, FS, side="gear")

    def bins(setup, n_revs):
        return np.rint(near_synchronous_orders(setup, n_revs)).astype(int).tolist()

    assert bins(pinion, 88) == [17]
    assert bins(gear, 23) == [85, 106, 191, 212, 297, 382]
    assert 382 < gear.max_order < 403 and np.isclose(gear.max_order * gear.shaft_hz, 0.41 * FS)
    assert bins(gear, 230) == [297]
    # the exact orders, as the kinematics give them: 3 x 99 x 27/126 x 19/71 and 5 x 99 x 27/126
    assert np.isclose(near_synchronous_orders(pinion, 88)[0], 3 * 99 * 27 / 126 * 19 / 71)
    assert np.isclose(near_synchronous_orders(gear, 23)[1], 5 * 99 * 27 / 126)
    assert all(o < gear.max_order for o in gear.other_orders)
