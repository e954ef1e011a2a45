import numpy as np
import pytest

from cbmsynth.errors import InputError
from cbmsynth.signals.case import Case, SignalSettings
from cbmsynth.signals.profile import OperatingProfile, speed_history
from cbmsynth.signals.tachometer import Tachometer, edge_times, waveform

FS = 25600.0


def _crossings(x, fs, level):
    """Rising half-level crossings by linear interpolation (what a comparator-triggered counter
    gives); an independent few lines, not the library's detector."""
    x = np.asarray(x, float)
    i = np.nonzero((x[:-1] < level) & (x[1:] >= level))[0]
    frac = (level - x[i]) / (x[i + 1] - x[i])
    return (i + frac) / fs


@pytest.mark.parametrize("ppr, ratio", [(1, 1.0), (3, 1.0), (1, 0.2676056338028169)])
def test_edges_sit_on_the_shaft_angle(ppr, ratio):
    prof = OperatingProfile(speed_fluctuation_pct=0.5, speed_fluctuation_hz=2.0)
    h = speed_history(6060.0, prof, 1.0, seed=0)
    tach = Tachometer(pulses_per_rev=ppr, angle_deg=30.0)
    t = edge_times(h, ratio, tach, 1.0, seed=0)
    k = np.arange(t.size)
    want = 2 * np.pi * (k + 30.0 / 360.0) / ppr
    np.testing.assert_allclose(h.angle(t) * ratio, want, rtol=0, atol=1e-9)
    expected = h.angle(np.array([1.0]))[0] * ratio / (2 * np.pi) * ppr - 30 / 360
    assert t.size == int(np.floor(expected)) + 1


def test_waveform_edges_are_recovered_exactly_by_interpolation():
    h = speed_history(5800.0, OperatingProfile(ramp_to_rpm=6200.0), 1.0, seed=0)
    tach = Tachometer(angle_deg=90.0, rise_samples=3.0, level_v=5.0)
    t = edge_times(h, 1.0, tach, 1.0, seed=0)
    x = waveform(t, tach, FS, 25600)
    assert x.dtype == np.float32
    assert x.min() == 0.0 and x.max() == pytest.approx(5.0)
    got = _crossings(x, FS, 2.5)
    inner = t[(t > 2 / FS) & (t < 1.0 - 2 / FS)]
    np.testing.assert_allclose(got, inner, rtol=0, atol=1e-9)  # float32 levels: ~1e-10 s
    # high for duty of the period
    high = np.mean(x > 2.5)
    assert high == pytest.approx(0.25, abs=0.01)


def test_jitter_has_the_configured_rms_and_is_seeded():
    h = speed_history(6000.0, OperatingProfile(), 10.0, seed=0)
    clean = edge_times(h, 1.0, Tachometer(), 10.0, seed=1)
    jit = Tachometer(jitter_s=2e-6)
    a = edge_times(h, 1.0, jit, 10.0, seed=1)
    b = edge_times(h, 1.0, jit, 10.0, seed=1)
    c = edge_times(h, 1.0, jit, 10.0, seed=2)
    np.testing.assert_array_equal(a, b)
    n = min(a.size, clean.size)
    d = (a[1:n - 1] - clean[1:n - 1])
    assert np.std(d) == pytest.approx(2e-6, rel=4 / np.sqrt(d.size))  # ~1000 edges
    assert not np.allclose(a[1:n - 1], c[1:n - 1])


@pytest.mark.parametrize(
    "tach, field",
    [
        ({"pulses_per_rev": 0}, "case.signal.tachometers.0.pulses_per_rev"),
        ({"rise_samples": 1}, "case.signal.tachometers.0.rise_samples"),
        ({"level_v": -1}, "case.signal.tachometers.0.level_v"),
        ({"jitter_s": -1e-6}, "case.signal.tachometers.0.jitter_s"),
        ({"pulses_per_rev": "one"}, "case.signal.tachometers.0.pulses_per_rev"),
    ],
)
def test_bad_tachometers_are_one_line_errors(tach, field):
    with pytest.raises(InputError) as err:
        Case.from_dict({"signal": {"tachometers": [tach]}})
    assert str(err.value).startswith(field)


def test_duplicate_tachometer_names_are_refused():
    with pytest.raises(InputError, match="tachometer names"):
        Case.from_dict({"signal": {"tachometers": [{}, {}]}})
    assert SignalSettings(tachometers=()).tachometers == ()
