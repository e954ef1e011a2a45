"""Indicator evaluation against answers known in closed form."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from cbmsynth.analysis.evaluation import (
    auc,
    clopper_pearson,
    evaluate,
    pod_hit_miss,
    pod_signal_response,
    primary_fault,
    threshold_at,
    transfer,
)
from cbmsynth.errors import InputError


def gaussian_table(n_h=20000, n_f=2000, d=2.0, seed=0, units=20):
    """Healthy ~ N(0, 1), faulty (crack) ~ N(d, 1); an indicator that falls with damage too."""
    rng = np.random.default_rng(seed)
    h, f = rng.standard_normal(n_h), d + rng.standard_normal(n_f)
    frame = pd.DataFrame({
        "healthy": np.r_[np.ones(n_h, bool), np.zeros(n_f, bool)],
        "fault_type": ["none"] * n_h + ["crack+wear"] * n_f,
        "severity_class": ["none"] * n_h + ["severe"] * n_f,
        "unit_id": np.r_[rng.integers(0, units, n_h), rng.integers(0, units, n_f)],
        "x__A": np.r_[h, f],
        "y__A": -np.r_[h, f],
    })
    return frame


def test_known_answer_threshold_detection_and_auc():
    d, far = 2.0, 1e-3
    ev = evaluate(gaussian_table(d=d), far=far)
    s = ev.summary.set_index("column")
    z = stats.norm.ppf(1 - far)  # 3.090: the analytic threshold
    for col, sign in (("x__A", 1), ("y__A", -1)):
        r = s.loc[col]
        assert r["direction"] == ("above" if sign > 0 else "below")
        assert r["method"] == "empirical"
        assert r["threshold_low"] <= sign * z <= r["threshold_high"], r
        det = ev.detection.set_index(["column", "fault_type", "severity_class"]).loc[
            (col, "crack", "all")]
        truth = 1 - stats.norm.cdf(z - d)  # 0.138
        assert det["rate_low"] <= truth <= det["rate_high"], det
        assert r["auc_low"] <= stats.norm.cdf(d / np.sqrt(2)) <= r["auc_high"]
        # the held-out units see the false-alarm rate the thresholds were set for
        assert r["holdout_far_low"] <= far <= r["holdout_far_high"]
    # the interval is honest: with fewer cases the threshold's interval is wider
    small = evaluate(gaussian_table(n_h=12000, d=d, seed=1), far=far).summary
    assert (small["threshold_high"] - small["threshold_low"]).iloc[0] > (
        s["threshold_high"] - s["threshold_low"]).iloc[0]


def test_a_small_healthy_set_uses_a_parametric_tail_with_a_bootstrap_interval():
    rng = np.random.default_rng(3)
    v = np.exp(0.1 * rng.standard_normal(300))  # log-normal healthy values (a ratio indicator)
    th = threshold_at(v, 1e-3)
    assert th.method == "lognormal"
    truth = np.exp(0.1 * stats.norm.ppf(1 - 1e-3))
    assert th.low <= truth <= th.high and th.low < th.value < th.high


def test_clopper_pearson_and_auc_by_hand():
    lo, hi = clopper_pearson(0, 10)
    assert lo == 0 and hi == pytest.approx(1 - 0.025 ** (1 / 10))
    a, _, _ = auc([0, 1, 2], [1, 3])  # pairs: (0<1)(0<3)(1=1 half)(1<3)(2>1)(2<3): 4.5 / 6
    assert a == pytest.approx(4.5 / 6)


def test_pod_recovers_a_known_logistic_and_a_known_signal_response():
    rng = np.random.default_rng(5)
    size = np.repeat(np.geomspace(0.2, 5, 12), 60)
    b0, b1 = 0.5, 3.0
    hit = rng.random(size.size) < 1 / (1 + np.exp(-(b0 + b1 * np.log(size))))
    hm = pod_hit_miss(size, hit)
    a90 = np.exp((np.log(9) - b0) / b1)
    assert hm["a90"] == pytest.approx(a90, rel=0.15)
    assert hm["a90_95"] > hm["a90"]
    # a-hat vs a: log response = 1 + 2 log a + N(0, 0.3); threshold e^2 -> a90 analytic
    resp = np.exp(1 + 2 * np.log(size) + 0.3 * rng.standard_normal(size.size))
    sr = pod_signal_response(size, resp, np.exp(2.0))
    truth = np.exp((2.0 + stats.norm.ppf(0.9) * 0.3 - 1.0) / 2.0)
    assert sr["a90"] == pytest.approx(truth, rel=0.05) and sr["a90_95"] > sr["a90"]


def test_transfer_between_conditions():
    frame = gaussian_table(n_h=4000, n_f=400)
    frame["speed"] = np.where(np.arange(len(frame)) % 2, 5454.0, 6060.0)
    frame.loc[frame["speed"] == 6060.0, "x__A"] += 1.0  # the indicator reads higher at 6,060
    t = transfer(frame, "speed", far=0.01, columns=["x__A"]).set_index(
        ["speed_source", "speed_target"])
    assert t.loc[(5454.0, 5454.0), "far"] < 0.03
    assert t.loc[(5454.0, 6060.0), "far"] > 0.05  # a threshold does not transfer up in level


def test_primary_fault_prefers_the_local_fault():
    assert primary_fault(["none", "wear", "crack+wear", "bearing_outer"]).tolist() == [
        "none", "wear", "crack", "bearing_outer"]


@pytest.mark.parametrize(
    "kwargs, field",
    [({"far": 0.0}, "far"), ({"far": 1.5}, "far"), ({"far": "x"}, "far"),
     ({"columns": ["nope__A"]}, "indicator"), ({"group": "no_such_column"}, "group")],
)
def test_bad_input_is_one_line(kwargs, field):
    with pytest.raises(InputError) as err:
        evaluate(gaussian_table(n_h=100, n_f=10), **kwargs)
    assert str(err.value).startswith(field) and "\n" not in str(err.value)


def test_a_table_without_healthy_cases_is_refused():
    frame = gaussian_table(n_h=100, n_f=10)
    with pytest.raises(InputError, match="no healthy case"):
        evaluate(frame[~frame["healthy"]])


@pytest.mark.parametrize("n_units, between, within", [(2, 1.0, 0.2), (3, 1.0, 0.2), (8, 1.0, 0.2),
                                                      (4, 0.3, 1.0), (20, 0.5, 1.0)])
def test_a_threshold_by_group_covers_a_new_gearbox_at_its_level(n_units, between, within):
    """Gearboxes whose levels differ (sd ``between``) besides their cases' spread (sd ``within``):
    cases of one gearbox are not independent, so the threshold's interval must hold the quantile of
    a new gearbox, ``z sqrt(between^2 + within^2)``, at its nominal 95 %. Over 200 seeds the
    generalized interval does (0.925 to 0.97 measured; binomial sd 1.5 %), even with two
    gearboxes; a bootstrap over eight gearboxes covered ~80 %, and the interval treating cases as
    independent covers 14 of 40 with eight."""
    z = stats.norm.ppf(1 - 1e-3)
    truth = z * np.hypot(between, within) - 100
    held = naive_held = 0
    for seed in range(200):
        rng = np.random.default_rng(seed)
        v = np.repeat(between * rng.standard_normal(n_units), 8) + within * rng.standard_normal(
            8 * n_units) - 100  # negative: the Gaussian fit, not the lognormal
        th = threshold_at(v, 1e-3, groups=np.repeat(np.arange(n_units), 8), seed=seed)
        assert th.method == "gaussian, by group" and th.low < th.value < th.high
        held += th.low <= truth <= th.high
        if n_units == 8 and seed < 40:
            plain = threshold_at(v, 1e-3, seed=seed)
            naive_held += plain.low <= truth <= plain.high
    assert held >= 0.92 * 200, held
    if n_units == 8:
        assert naive_held <= 0.5 * 40, naive_held


def test_the_held_out_check_flags_a_gearbox_unlike_the_others():
    """Four gearboxes, one of which reads 12 (60 within-unit sd, 120 of the spread between the
    others) above the rest: a unit built or instrumented differently. Scored against thresholds
    set on the other three (whose intervals are wide: three units say little about a fourth) it
    alarms beyond even the strict end of their intervals, and the check says so; without it the
    column is consistent."""
    rng = np.random.default_rng(5)
    units = np.repeat(np.arange(4), 50)
    level = np.repeat([0.0, 0.1, -0.1, 0.0], 50)
    frame = pd.DataFrame({"healthy": True, "fault_type": "none", "severity_class": "none",
                          "unit_id": units, "x__A": level + 0.2 * rng.standard_normal(200)})
    frame = pd.concat([frame, frame.assign(healthy=False, fault_type="crack",
                                           severity_class="severe", x__A=frame["x__A"] + 5)])
    ok = evaluate(frame).summary.iloc[0]
    assert ok["holdout_consistent"] and ok["holdout_n"] == 200, ok
    odd = frame["unit_id"].eq(3) & frame["healthy"]
    frame.loc[odd, "x__A"] += 12.0
    bad = evaluate(frame).summary.iloc[0]
    assert not bad["holdout_consistent"] and bad["holdout_false_alarms_strict"] >= 40, bad
