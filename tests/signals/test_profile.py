import numpy as np
import pytest
from scipy.integrate import quad

from cbmsynth.errors import InputError
from cbmsynth.signals.case import Case
from cbmsynth.signals.profile import (
    N_RANDOM,
    OperatingProfile,
    min_speed_bound,
    speed_history,
    torque_gain,
)

PROFILES = [
    OperatingProfile(),
    OperatingProfile(speed_fluctuation_pct=0.5, speed_fluctuation_hz=2.0),
    OperatingProfile(speed_fluctuation="random", speed_fluctuation_pct=1.0,
                     speed_fluctuation_hz=8.0),
    OperatingProfile(ramp_to_rpm=6060.0),
    OperatingProfile(ramp_to_rpm=4000.0, speed_fluctuation_pct=0.3, speed_fluctuation_hz=5.0),
]


@pytest.mark.parametrize("profile", PROFILES)
def test_angle_is_the_integral_of_speed_and_acceleration_its_derivative(profile):
    h = speed_history(5400.0, profile, 1.0, seed=7)
    for t in (0.0, 0.137, 0.5, 0.999):
        integral, _ = quad(lambda s: float(h.speed(np.array([s]))[0]), 0.0, t, epsabs=1e-11,
                           limit=200)
        assert h.angle(np.array([t]))[0] == pytest.approx(integral, abs=1e-8)
        dt = 1e-5
        fd = (h.speed(np.array([t + dt])) - h.speed(np.array([t - dt])))[0] / (2 * dt)
        assert h.acceleration(np.array([t]))[0] == pytest.approx(fd, rel=1e-5, abs=1e-4)


@pytest.mark.parametrize("profile", PROFILES)
def test_time_at_angle_inverts_the_angle(profile):
    h = speed_history(6060.0, profile, 1.0, seed=3)
    t = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose(h.time_at_angle(h.angle(t)), t, rtol=0, atol=1e-13)


def test_sine_fluctuation_peak_frequency_and_mean():
    h = speed_history(6000.0, OperatingProfile(speed_fluctuation_pct=0.5,
                                               speed_fluctuation_hz=2.0), 1.0, 0)
    t = np.arange(25600) / 25600
    w = h.speed(t)
    w0 = 2 * np.pi * 100.0
    assert w.max() == pytest.approx(w0 * 1.005, rel=1e-9)
    assert w.min() == pytest.approx(w0 * 0.995, rel=1e-9)
    assert w[0] == pytest.approx(w0)  # starts at the mean
    assert np.mean(w) == pytest.approx(w0, rel=1e-7)  # two whole periods
    # exact bound for a single sine
    assert min_speed_bound(h) == pytest.approx(w0 * 0.995)


def test_random_fluctuation_rms_band_and_seed():
    prof = OperatingProfile(speed_fluctuation="random", speed_fluctuation_pct=0.4,
                            speed_fluctuation_hz=10.0)
    h = speed_history(6000.0, prof, 1.0, seed=11)
    assert h.amplitudes.size == N_RANDOM
    # rms of the multisine = p exactly (equal-amplitude cosines: sqrt(sum a^2 / 2))
    assert np.sqrt(np.sum(h.amplitudes**2) / 2) == pytest.approx(0.004)
    assert np.all((h.freqs_hz > 0) & (h.freqs_hz <= 10.0))
    # over many seconds the time rms approaches p
    t = np.linspace(0, 200, 400001)
    d = h.speed(t) / h.mean - 1
    assert np.sqrt(np.mean(d**2)) == pytest.approx(0.004, rel=0.02)
    same = speed_history(6000.0, prof, 1.0, seed=11)
    other = speed_history(6000.0, prof, 1.0, seed=12)
    np.testing.assert_array_equal(same.phases, h.phases)
    assert not np.allclose(other.phases, h.phases)


def test_ramp_runs_between_the_two_speeds():
    h = speed_history(5400.0, OperatingProfile(ramp_to_rpm=6060.0), 2.0, 0)
    w = h.speed(np.array([0.0, 1.0, 2.0])) * 60 / (2 * np.pi)
    np.testing.assert_allclose(w, [5400.0, 5730.0, 6060.0])
    assert h.acceleration(np.array([0.3]))[0] == pytest.approx(2 * np.pi * 660 / 60 / 2.0)  # 660 rpm in 2 s


def test_torque_gain_ripple_at_mast_orders():
    prof = OperatingProfile(torque_fluctuation_pct=4.0, torque_mast_pct=1.0)
    phi = np.linspace(0, 2 * np.pi, 1001)
    g = torque_gain(prof, phi)
    spec = np.fft.rfft(g[:-1]) / 1000
    assert abs(spec[0]) == pytest.approx(1.0)
    assert 2 * abs(spec[1]) == pytest.approx(0.01)
    assert 2 * abs(spec[2]) == pytest.approx(0.04)
    assert torque_gain(OperatingProfile(), phi) == 1.0


@pytest.mark.parametrize(
    "profile, field",
    [
        ({"speed_fluctuation_pct": -0.1}, "case.profile.speed_fluctuation_pct"),
        ({"speed_fluctuation_pct": 100}, "case.profile.speed_fluctuation_pct"),
        ({"speed_fluctuation_hz": 0}, "case.profile.speed_fluctuation_hz"),
        ({"speed_fluctuation_pct": "x"}, "case.profile.speed_fluctuation_pct"),
        ({"ramp_to_rpm": -5}, "case.profile.ramp_to_rpm"),
        ({"torque_fluctuation_pct": 60, "torque_mast_pct": 40}, "case.profile"),
        ({"kind": "sine"}, "case.profile"),
    ],
)
def test_bad_profiles_are_one_line_errors(profile, field):
    with pytest.raises(InputError) as err:
        Case.from_dict({"profile": profile})
    assert str(err.value).startswith(field)
    assert "\n" not in str(err.value)


def test_a_fluctuation_that_reaches_zero_speed_is_refused():
    with pytest.raises(InputError, match="speed"):
        Case.from_dict({"input_speed_rpm": 100.0, "profile": {
            "speed_fluctuation": "random", "speed_fluctuation_pct": 60}})
    # a large fluctuation that stays positive is accepted (bound fails, exact check passes)
    Case.from_dict({"profile": {"speed_fluctuation": "random", "speed_fluctuation_pct": 15}})
