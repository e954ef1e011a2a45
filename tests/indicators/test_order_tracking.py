"""Tests of computed order tracking: tach pulses, band-limited resampling, order-tracked TSA.

Every signal is built from an analytic shaft angle theta(t) (revolutions): the record is
``sum_k A_k cos(2 pi m_k theta(t) + phase_k)`` and the tachometer a trapezoid pulse train whose
rising edge is linear over 3 samples and crosses mid-level exactly at theta = integer.
"""

import numpy as np
import pytest

from cbmsynth.errors import InputError
from cbmsynth.indicators.order_tracking import (
    EDGE_SAMPLES,
    angle_domain,
    bandlimited_resample,
    order_spectrum,
    order_tracked_tsa,
    pulse_times,
    regime_synchronous_average,
    synchronous_average,
    synchronous_weights,
    without_lines,
)
from cbmsynth.indicators.tsa import difference_signal

FS = 25_600.0  # Hz
N_TIME = 25_600  # 1 s records
N_TEETH = 19


def _trapezoid_tach(t_pulses, n=N_TIME, fs=FS, rise=3.0, high=0.3):
    """0/1 tach: linear rise over ``rise`` samples centred on each pulse time (so the 0.5
    crossing is exactly at the pulse), high for ``high`` of the spacing, linear fall."""
    t = np.arange(n) / fs
    t_pulses = np.asarray(t_pulses, float)
    k = np.searchsorted(t_pulses, t + 0.5 * rise / fs, side="right") - 1
    valid = k >= 0
    kk = np.clip(k, 0, t_pulses.size - 1)
    spacing = np.median(np.diff(t_pulses)) if t_pulses.size > 1 else 0.01
    since = (t - t_pulses[kk]) * fs  # samples since the last pulse
    up = np.clip(since / rise + 0.5, 0.0, 1.0)
    down = np.clip((high * spacing * fs - since) / rise + 0.5, 0.0, 1.0)
    return np.where(valid, np.minimum(up, down), 0.0)


def _constant_speed_angle(shaft_hz, offset):
    return lambda t: shaft_hz * t + offset


def _pulses_of(theta, theta_dot, t_max, per_rev=1):
    """Times where theta(t) = k / per_rev (Newton on the analytic angle), inside [0, t_max]."""
    k = np.arange(np.ceil(theta(0.0) * per_rev), np.floor(theta(t_max) * per_rev) + 1)
    target = k / per_rev
    t = (target - theta(0.0)) / theta_dot(0.0)
    for _ in range(50):
        t = t - (theta(t) - target) / theta_dot(t)
    return t[(t > 0) & (t < t_max)], target[(t > 0) & (t < t_max)]


def _orders_signal(theta_t, orders, amps, phases):
    return sum(
        a * np.cos(2 * np.pi * m * theta_t + ph)
        for m, a, ph in zip(orders, amps, phases, strict=True)
    )


def _mesh_case(rng, shaft_hz, max_speed_factor=1.0):
    """Orders 19k (k = 1..5) below 0.41 fs, random amplitudes and phases."""
    orders = np.array([N_TEETH * k for k in range(1, 6)])
    orders = orders[orders * shaft_hz * max_speed_factor < 0.41 * FS]
    return orders, rng.uniform(0.5, 3.0, orders.size), rng.uniform(0, 2 * np.pi, orders.size)


def _tsa_reference(orders, amps, phases, p):
    theta = np.arange(p) / p
    return _orders_signal(theta, orders, amps, phases)


def _rms(a):
    return np.sqrt(np.mean(np.square(a), axis=-1))


# ---------------------------------------------------------------------------- pulse times
def test_pulse_times_are_exact_for_a_linear_rise():
    rng = np.random.default_rng(1)
    t_true = np.sort(rng.uniform(0.01, 0.99, 40))
    t_true = t_true[np.concatenate([[True], np.diff(t_true) > 2e-3])]  # pulses >= 51 samples apart
    tach = 0.2 + 4.8 * _trapezoid_tach(t_true, high=0.01)  # levels 0.2 V / 5 V
    got = pulse_times(tach, FS)
    np.testing.assert_allclose(got, t_true, rtol=0, atol=1e-12)
    # an explicit threshold gives the crossing of that level, exactly while both bracketing
    # samples are on the ramp (the middle third of a 3-sample ramp)
    got_low = pulse_times(tach, FS, threshold=0.2 + 4.8 * 0.4)  # 0.4 of the way up
    np.testing.assert_allclose(got_low, t_true - 0.3 / FS, rtol=0, atol=1e-12)


def test_pulse_times_ignores_a_pulse_high_at_sample_zero_and_pads_records():
    t_a = np.array([-0.5e-3, 0.2, 0.4, 0.6])  # the first pulse started before the record
    t_b = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    tach = np.stack([_trapezoid_tach(t_a, high=0.2), _trapezoid_tach(t_b, high=0.2)])
    assert tach[0, 0] == 1.0  # high at sample 0
    got = pulse_times(tach, FS)
    assert got.shape == (2, 5)
    np.testing.assert_allclose(got[0, :3], t_a[1:], atol=1e-12)
    assert np.all(np.isnan(got[0, 3:]))
    np.testing.assert_allclose(got[1], t_b, atol=1e-12)


def test_pulse_times_errors():
    with pytest.raises(InputError, match="flat") as err:
        pulse_times(np.ones(1000), FS)
    assert err.value.field == "tach"
    one = _trapezoid_tach([0.02], n=2000)
    with pytest.raises(InputError, match="fewer than 2 pulses") as err:
        pulse_times(one, FS)
    assert err.value.field == "tach" and err.value.value == 1
    two = _trapezoid_tach([0.02, 0.05], n=2000)
    with pytest.raises(InputError, match="fewer than 3 pulses"):
        pulse_times(two, FS, pulses_per_rev=2)  # one tach revolution needs 3 pulses
    bad = two.copy()
    bad[7] = np.nan
    with pytest.raises(InputError) as err:
        pulse_times(bad, FS)
    assert err.value.field == "tach"
    with pytest.raises(InputError) as err:
        pulse_times(two, FS, threshold=2.0)
    assert err.value.field == "threshold"
    with pytest.raises(InputError) as err:
        pulse_times(two, 0.0)
    assert err.value.field == "fs"


# ---------------------------------------------------------------------------- resampling
def test_bandlimited_resample_frequency_response():
    """Sinusoids 0.05..0.41 fs evaluated at random non-grid times: the worst error over every
    time and phase (gain error + all images and aliases) is <= 1e-5 of the amplitude (required:
    1e-4; measured 1.6e-6)."""
    n = 4096
    rng = np.random.default_rng(2)
    t = rng.uniform(EDGE_SAMPLES / FS, (n - 1 - EDGE_SAMPLES) / FS, 4000)
    f = np.linspace(0.05, 0.41, 145) * FS
    phase = rng.uniform(0, 2 * np.pi, f.size)
    tn = np.arange(n) / FS
    x = np.concatenate(
        [
            np.cos(2 * np.pi * f[:, None] * tn + phase[:, None]),
            np.sin(2 * np.pi * f[:, None] * tn + phase[:, None]),
        ]
    )
    exact = np.concatenate(
        [
            np.cos(2 * np.pi * f[:, None] * t + phase[:, None]),
            np.sin(2 * np.pi * f[:, None] * t + phase[:, None]),
        ]
    )
    err = np.max(np.abs(bandlimited_resample(x, FS, t) - exact), axis=-1)
    assert err.max() <= 1e-5
    # on the sample grid the interpolator returns the samples
    k = np.arange(EDGE_SAMPLES, n - EDGE_SAMPLES, 37)
    np.testing.assert_allclose(bandlimited_resample(x[:3], FS, k / FS), x[:3, k], atol=1e-6)


def test_bandlimited_resample_refuses_times_near_the_ends():
    x = np.random.default_rng(0).normal(size=(2, 1000))
    ok = np.array([EDGE_SAMPLES, 999 - EDGE_SAMPLES]) / FS
    assert bandlimited_resample(x, FS, ok).shape == (2, 2)
    for bad in ([(EDGE_SAMPLES - 0.5) / FS], [(999.5 - EDGE_SAMPLES) / FS], [np.nan]):
        with pytest.raises(InputError) as err:
            bandlimited_resample(x, FS, bad)
        assert err.value.field == "t"
    x[1, 5] = np.inf
    with pytest.raises(InputError) as err:
        bandlimited_resample(x, FS, ok)
    assert err.value.field == "x"


# ---------------------------------------------------------------------------- order-tracked TSA
def _constant_speed_difference_ratio(shaft_hz, rng):
    theta = _constant_speed_angle(shaft_hz, rng.uniform(0, 1))
    t = np.arange(N_TIME) / FS
    orders, amps, phases = _mesh_case(rng, shaft_hz)
    x = _orders_signal(theta(t), orders, amps, phases)
    t_p, _ = _pulses_of(theta, lambda _t: shaft_hz, (N_TIME - 1) / FS)
    tach = _trapezoid_tach(t_p)
    avg = order_tracked_tsa(x, FS, pulse_times(tach, FS))
    diff = difference_signal(avg, N_TEETH)
    ref = _tsa_reference(orders, amps, phases, avg.shape[-1])
    return _rms(diff) / _rms(avg), _rms(avg - ref) / _rms(ref)


SPEEDS_RPM = list(np.arange(4800, 6601, 50)) + list(
    np.random.default_rng(20).uniform(4800, 6600, 20).round(3)
)


def test_difference_signal_of_pure_mesh_harmonics_vanishes_at_every_speed():
    """Noise-free orders 19k: the difference signal is <= 1e-5 of the TSA (required: 1e-4) at
    every speed of 4,800-6,600 rpm in 50 rpm steps and at 20 random speeds, and the TSA equals the
    analytic one to 1e-5. Measured: <= 4.2e-7, worst at 4,800 and 6,400 rpm, where fs / f_shaft
    is an integer and every image lands on an integer order (the spline TSA at the nominal speed
    gives 1.0e-2 and 5.1e-2 there)."""
    rng = np.random.default_rng(3)
    worst_diff, worst_tsa = 0.0, 0.0
    for rpm in SPEEDS_RPM:
        d, e = _constant_speed_difference_ratio(rpm / 60.0, rng)
        worst_diff, worst_tsa = max(worst_diff, d), max(worst_tsa, e)
    assert worst_diff <= 1e-5
    assert worst_tsa <= 1e-5


def _fluctuating_angle(shaft_hz, depth, mod_hz, psi, offset):
    w = 2 * np.pi * mod_hz

    def theta(t):
        return shaft_hz * t - shaft_hz * depth / w * (np.cos(w * t + psi) - np.cos(psi)) + offset

    def theta_dot(t):
        return shaft_hz * (1 + depth * np.sin(w * t + psi))

    return theta, theta_dot


@pytest.mark.parametrize("shaft_hz", [80.0, 101.3, 110.0])
def test_tsa_with_fluctuating_speed_equals_the_constant_speed_tsa(shaft_hz):
    """+-0.5 % speed fluctuation at 2 Hz: the TSA matches the constant-speed TSA of the same
    orders (and the analytic one) to <= 1e-5 rms of the TSA (required: 1e-4; measured 2.2e-6 at
    80 Hz, where the spline's angle error between pulses, 2e-7 rev, dominates)."""
    rng = np.random.default_rng(4)
    orders, amps, phases = _mesh_case(rng, shaft_hz, max_speed_factor=1.005)
    orders = np.concatenate([[1, 2, 18], orders])  # shaft orders and a sideband too
    amps = np.concatenate([[0.3, 0.1, 0.2], amps])
    phases = np.concatenate([[0.1, 0.2, 0.3], phases])
    t = np.arange(N_TIME) / FS
    tsas = []
    for depth in (0.0, 0.005):
        theta, theta_dot = _fluctuating_angle(shaft_hz, depth, 2.0, 0.7, 0.37)
        x = _orders_signal(theta(t), orders, amps, phases)
        t_p, _ = _pulses_of(theta, theta_dot, (N_TIME - 1) / FS)
        tsas.append(
            order_tracked_tsa(x, FS, pulse_times(_trapezoid_tach(t_p), FS), n_points_per_rev=512)
        )
    steady, fluct = tsas
    ref = _tsa_reference(orders, amps, phases, 512)
    assert _rms(fluct - steady) <= 1e-5 * _rms(steady)
    assert _rms(fluct - ref) <= 1e-5 * _rms(ref)


def test_ratio_and_pulses_per_rev_track_another_shaft():
    """Tach: 2 pulses per rev on the input shaft; the monitored shaft turns 19/71 times as fast.
    Its orders come out on its own TSA bins, with the speed fluctuating."""
    rng = np.random.default_rng(5)
    ratio = 19.0 / 71.0
    theta_in, theta_in_dot = _fluctuating_angle(101.3, 0.005, 2.0, 0.2, 0.61)
    t = np.arange(N_TIME) / FS
    orders = np.array([1, 3, 71, 142, 143])
    amps, phases = rng.uniform(0.5, 2, orders.size), rng.uniform(0, 2 * np.pi, orders.size)
    # monitored angle is ratio * (theta_in - theta_in at the first pulse)
    t_p, target = _pulses_of(theta_in, theta_in_dot, (N_TIME - 1) / FS, per_rev=2)
    x = _orders_signal(ratio * (theta_in(t) - target[0]), orders, amps, phases)
    tach = _trapezoid_tach(t_p, high=0.2)
    y = angle_domain(x, FS, pulse_times(tach, FS, pulses_per_rev=2), pulses_per_rev=2, ratio=ratio)
    r, p = y.shape
    assert p == 1024  # 25,600 / (101.3 * 19/71) = 944 samples per revolution -> 1024
    # first pulse at theta_in = 1, last at 101.5: 100.5 * 19/71 = 26.9 monitored revolutions
    assert r == 26
    ref = _tsa_reference(orders, amps, phases, p)
    assert _rms(y.mean(axis=0) - ref) <= 1e-5 * _rms(ref)


def test_revolutions_too_close_to_the_record_ends_are_skipped_whole():
    """First pulse 5 samples into the record, last 4.5 samples before its end: revolutions
    0 and K-2 have taps outside the record, so R = K - 3 and the phase stays referenced to the
    first pulse (revolution 1 starts at the second pulse)."""
    shaft_hz = FS / 250.25
    theta = _constant_speed_angle(shaft_hz, -5.0 / 250.25)  # pulse k at sample 5 + 250.25 k
    t_p, _ = _pulses_of(theta, lambda _t: shaft_hz, (N_TIME - 1) / FS)
    n = int(np.ceil(t_p[-1] * FS)) + 5
    t = np.arange(n) / FS
    orders, amps, phases = [1, 19, 38], [0.2, 1.0, 0.5], [0.3, 1.1, -0.4]
    x = _orders_signal(theta(t), orders, amps, phases)
    pulses = pulse_times(_trapezoid_tach(t_p, n=n), FS)
    assert pulses[0] * FS == pytest.approx(5.0)
    assert (n - 1) - pulses[-1] * FS == pytest.approx(4.5)  # both < EDGE_SAMPLES
    y = angle_domain(x, FS, pulses, n_points_per_rev=256)
    assert y.shape == (pulses.size - 3, 256)
    ref = _tsa_reference(orders, amps, phases, 256)
    assert _rms(y.mean(axis=0) - ref) <= 1e-5 * _rms(ref)


def test_tsa_reduces_white_noise_rms_by_sqrt_revolutions():
    """White noise (40 records): rms(TSA) = rms(angle domain) / sqrt(R) within 4 standard
    errors of an rms estimated from 40 x 253 independent values (4 / sqrt(2 * 10,120) = 2.8 %);
    rms(angle domain) / sigma = sqrt(0.973), the interpolator's noise gain (flat to 0.41 fs,
    rolling off to 0.59 fs)."""
    shaft_hz, sigma = 101.3, 1.7
    theta = _constant_speed_angle(shaft_hz, 0.25)
    t_p, _ = _pulses_of(theta, lambda _t: shaft_hz, (N_TIME - 1) / FS)
    pulses = pulse_times(_trapezoid_tach(t_p), FS)
    x = np.random.default_rng(6).normal(0.0, sigma, size=(40, N_TIME))
    y = angle_domain(x, FS, pulses)
    n_revs = y.shape[-2]
    assert n_revs == pulses.size - 1 == 100  # every revolution between first and last pulse
    rms_y = np.sqrt(np.mean(y**2))
    rms_tsa = np.sqrt(np.mean(y.mean(axis=-2) ** 2))
    assert abs(rms_tsa * np.sqrt(n_revs) / rms_y - 1.0) <= 4 / np.sqrt(2 * 40 * 253)
    assert rms_y / sigma == pytest.approx(np.sqrt(0.973), abs=0.004)


def test_vectorised_over_cases_and_channels_equals_loop():
    rng = np.random.default_rng(7)
    t = np.arange(N_TIME) / FS
    speeds = [83.0, 97.0]
    xs, pulses = [], []
    for f in speeds:
        theta = _constant_speed_angle(f, rng.uniform())
        orders, amps, phases = _mesh_case(rng, f)
        xs.append(_orders_signal(theta(t), orders, amps, phases) + rng.normal(size=(3, N_TIME)))
        pulses.append(
            pulse_times(
                _trapezoid_tach(_pulses_of(theta, lambda _t, f=f: f, (N_TIME - 1) / FS)[0]), FS
            )
        )
    k = max(p.size for p in pulses)
    pt = np.full((2, 1, k), np.nan)  # one tach per case, shared by its 3 channels
    for i, p in enumerate(pulses):
        pt[i, 0, : p.size] = p
    x = np.stack(xs)  # (2, 3, n)
    both = order_tracked_tsa(x, FS, pt, n_points_per_rev=512, n_revs=60)
    assert both.shape == (2, 3, 512)
    for i in range(2):
        one = order_tracked_tsa(x[i], FS, pulses[i], n_points_per_rev=512, n_revs=60)
        np.testing.assert_allclose(both[i], one, rtol=0, atol=1e-12)


def test_angle_domain_input_errors():
    theta = _constant_speed_angle(101.3, 0.1)
    t_p, _ = _pulses_of(theta, lambda _t: 101.3, (N_TIME - 1) / FS)
    x = np.zeros(N_TIME)
    with pytest.raises(InputError) as err:
        angle_domain(x, FS, t_p[:1])
    assert err.value.field == "pulse_times" and err.value.value == 1
    with pytest.raises(InputError, match="usable revolutions") as err:
        angle_domain(x, FS, t_p, n_revs=101)  # 100 usable
    assert err.value.field == "n_revs" and err.value.value == 101
    bad = t_p.copy()
    bad[3] = np.inf
    with pytest.raises(InputError) as err:
        angle_domain(x, FS, bad)
    assert err.value.field == "pulse_times"
    with pytest.raises(InputError) as err:
        angle_domain(x, FS, t_p[::-1])
    assert err.value.field == "pulse_times"
    x_bad = x.copy()
    x_bad[10] = np.nan
    with pytest.raises(InputError) as err:
        angle_domain(x_bad, FS, t_p)
    assert err.value.field == "x"
    with pytest.raises(InputError) as err:
        angle_domain(x, FS, t_p, ratio=0.0)
    assert err.value.field == "ratio"
    with pytest.raises(InputError, match="no whole revolution") as err:
        angle_domain(x, FS, t_p[:2], ratio=0.5)  # half a monitored revolution between the pulses
    assert err.value.field == "pulse_times"
    with pytest.raises(InputError) as err:
        angle_domain(np.zeros((2, N_TIME)), FS, np.tile(t_p, (3, 1)))
    assert err.value.field == "pulse_times"


# ---------------------------------------------------------------------------- order spectrum
def test_order_spectrum_is_amplitude_calibrated_with_resolution_one_over_revs():
    r, p = 12, 256
    theta = np.arange(r)[:, None] + np.arange(p) / p  # revolutions
    y = 0.7 + 1.0 * np.cos(2 * np.pi * 19 * theta + 0.4) + 0.25 * np.sin(2 * np.pi * 38 * theta)
    orders, amp = order_spectrum(np.stack([y, 2 * y]))
    assert orders.shape == (r * p // 2 + 1,) and orders[1] == pytest.approx(1 / r)
    assert amp.shape == (2, orders.size)
    assert amp[0, 0] == pytest.approx(0.7)
    assert amp[0, 19 * r] == pytest.approx(1.0)
    assert amp[0, 19 * r + 1] == pytest.approx(0.5)  # the Hann main lobe
    assert amp[0, 38 * r] == pytest.approx(0.25)
    np.testing.assert_allclose(amp[1], 2 * amp[0])
    with pytest.raises(InputError):
        order_spectrum(np.ones(16))


def test_regime_average_is_the_plain_mean_at_a_steady_regime():
    rng = np.random.default_rng(4)
    y = rng.standard_normal((3, 40, 64))
    speed = np.full(40, 101.0) * (1 + 1e-5 * rng.standard_normal(40))  # below the spread floor
    out = regime_synchronous_average(y, speed, np.zeros(40))
    np.testing.assert_array_equal(out, synchronous_average(y))


def test_regime_average_recovers_the_mean_regime_signal():
    """Revolutions whose line amplitude is quadratic in the speed deviation u plus rate terms
    (v, u v, u^2 v): the average is the revolutions' (taper-weighted) mean amplitude at v = 0,
    where the plain mean carries the rate terms."""
    r, p = 90, 128
    theta = np.arange(p) / p
    k = np.arange(r)
    # 2.3 cycles: the rate terms do not average out over the record
    u = 0.005 * np.sin(2 * np.pi * 2.3 * k / r + 0.3)
    u -= u.mean()
    v = 0.005 * 2 * np.pi * 2.3 / r * np.cos(2 * np.pi * 2.3 * k / r + 0.3)
    steady = 1 + 8 * u + 300 * (u**2 - np.mean(u**2))
    amp = steady + 40 * v + 900 * u * v + 3e4 * u * u * v
    line = np.cos(2 * np.pi * 19 * theta)
    y = amp[:, None] * line[None, :]
    out = regime_synchronous_average(y, 101.0 * (1 + u), 101.0**2 * v)
    expected = np.sum(synchronous_weights(r) * steady) * line
    np.testing.assert_allclose(out, expected, atol=1e-9)
    assert abs(np.sum(synchronous_weights(r) * steady) - 1) < 0.05  # the record's mean level
    assert np.abs(y.mean(axis=0) - line).max() > 1e-3  # the plain mean carries the regime
    with pytest.raises(InputError, match="speed"):
        regime_synchronous_average(y, np.ones(3), np.ones(3))


def test_regime_average_keeps_the_noise_gaussian_and_averaged():
    """White noise through the regression: still reduced about as 1/sqrt(R). The intercept's
    weights have sum 1, so norm^2 >= 1/R (the plain mean's); the taper's is ENBW / R = 2.0 / R,
    and the regressors (k = 6, smooth in r) move it by O(k/R)."""
    rng = np.random.default_rng(7)
    r, p = 100, 256
    k = np.arange(r)
    u = 0.005 * np.sin(2 * np.pi * 2 * k / r)
    v = 0.005 * 2 * np.pi * 2 / r * np.cos(2 * np.pi * 2 * k / r)
    y = rng.standard_normal((20, r, p))
    out = regime_synchronous_average(y, 1 + u, v)
    ratio = out.std() * np.sqrt(r)
    assert 1.0 <= ratio <= np.sqrt(2.0) * 1.15, ratio


def test_the_tapered_average_passes_synchronous_lines_and_stops_the_others():
    """Blackman-Harris weights over the revolutions: sum 1, positive, symmetric; a line at an
    integer order passes exactly; one 4.5/R orders from every integer order (outside the main
    lobe) is attenuated by >= 92 dB, where the plain mean passes -25 dB of it; white noise rms
    is sqrt(ENBW / R), ENBW = 2.00 (Harris 1978, Table 1)."""
    r, p = 88, 256
    w = synchronous_weights(r)
    assert w.shape == (r,) and abs(w.sum() - 1) < 1e-15 and w.min() > 0
    np.testing.assert_allclose(w, w[::-1], rtol=1e-12)
    assert not w.flags.writeable
    theta = (np.arange(r)[:, None] + np.arange(p)[None, :] / p)  # revolutions, (R, P)
    line = np.cos(2 * np.pi * 19 * theta + 0.4)
    np.testing.assert_allclose(synchronous_average(line), line[0], atol=1e-12)
    leak = np.cos(2 * np.pi * (23 + 4.5 / r) * theta)  # at the window's highest sidelobe

    def gain_db(avg):
        return 20 * np.log10(np.sqrt(np.mean(avg**2)) / np.sqrt(np.mean(leak**2)))

    assert gain_db(synchronous_average(leak)) <= -91.9
    assert gain_db(leak.mean(axis=0)) >= -26.0
    assert abs(r * np.sum(w * w) - 2.0044) < 0.01
    rng = np.random.default_rng(3)
    noise = synchronous_average(rng.standard_normal((40, r, p)))
    assert abs(noise.std() * np.sqrt(r / 2.0044) - 1) < 4 / np.sqrt(2 * noise.size)
    with pytest.raises(InputError, match="n_revs"):
        synchronous_weights(0)


def _angle_record(r, p, lines, rng):
    """(2, R, P): synchronous content (shaft orders 3 and 71, the second 100x the lines), the
    lines ``{order: amplitude}`` at random phases, channel 1 at other phases."""
    turns = np.arange(r)[:, None] + np.arange(p)[None, :] / p
    periodic = np.stack([a * np.cos(2 * np.pi * (3 * turns) + ph) + 100 * np.cos(
        2 * np.pi * 71 * turns + 2 * ph) for a, ph in ((1.0, 0.3), (0.5, 1.1))])
    moving = sum(a * np.cos(2 * np.pi * o * turns + rng.uniform(0, 2 * np.pi, (2, 1, 1)))
                 for o, a in lines.items())
    return periodic, periodic + moving


def test_without_lines_removes_near_synchronous_lines_and_their_leakage():
    """Two planetary-mesh harmonics 0.071 and 0.143 orders off orders 106 and 85 of shaft B (23
    revolutions, as at 6,060 rpm) pass the tapered average. Zeroing their nearest orders leaves
    their leakage in every other order (2.6 % of the first line's amplitude at order 107, more than
    0.5 % out to order 109); fitted over the revolutions and subtracted, they leave the TSA of the
    synchronous content to 1e-9 of the lines' amplitude, the 100x stronger mesh order untouched."""
    from cbmsynth.indicators.tsa import without_orders

    lines = {5 * 99 * 27 / 126: 1.0, 4 * 99 * 27 / 126: 0.5}
    periodic, y = _angle_record(23, 512, lines, np.random.default_rng(0))
    truth = synchronous_average(periodic)
    cleaned = synchronous_average(without_lines(y, list(lines)))
    assert np.max(np.abs(cleaned - truth)) < 1e-9
    zeroed = without_orders(synchronous_average(y), [85, 106])
    left = np.abs(np.fft.rfft(zeroed - without_orders(truth, [85, 106]), axis=-1)) / 256
    assert left[0, 107] > 0.02 and np.all(left[:, 109] > 0.005), left[:, 104:110]


def test_without_lines_leaves_a_line_it_cannot_tell_from_its_order():
    """A line on an order (297: 14 x 99 x 27/126 exactly) repeats every revolution like the
    synchronous content: nothing identifies it across the revolutions, and the record is returned
    as it was (the caller removes that order from the TSA)."""
    _, y = _angle_record(23, 1024, {297.0: 1.0}, np.random.default_rng(1))
    assert np.array_equal(without_lines(y, [297.0]), y)
    assert np.array_equal(without_lines(y, []), y)
