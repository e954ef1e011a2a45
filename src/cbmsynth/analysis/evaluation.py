"""Condition-indicator evaluation: thresholds at a false-alarm rate, detection by fault type and
severity, ROC and AUC, probability of detection against fault size, and transfer across conditions.

Everything is a pure function of a case table (:meth:`cbmsynth.catalog.reader.Catalog.cases`: the
label columns and the ``<indicator>__<channel>`` columns), so a catalog, a filtered part of one or a
table built by hand evaluate the same way.

Methods (each stated where it is used):

* **Direction.** An indicator alarms when it is *above* its threshold if its faulty cases' median
  exceeds the healthy median, else *below* (FM0 and the energy ratio can fall with damage); the
  direction is recorded and every rate uses it.
* **Threshold at a false-alarm rate** ``far``: the healthy distribution's ``1 - far`` quantile.
  Empirical (the order statistic, interval from the binomial distribution of the ranks: a
  distribution-free interval, Hahn & Meeker, *Statistical Intervals*, 1991, ch. 5) when there are
  enough healthy cases for it (``n far >= 10``); otherwise a Gaussian fit of the healthy values (of
  their logarithm when every value is positive: indicators are ratios and powers), with a
  percentile-bootstrap interval (seeded). With a ``group`` (the gearbox unit, by default) the fit
  is a one-way random-effects normal (between plus within units: what a new gearbox reads), since
  the cases of one gearbox are not independent; its interval is the generalized confidence
  interval of that quantile (Krishnamoorthy & Mathew, *Technometrics* 46, 2004: generalized pivotal
  quantities, seeded), which holds its level with as few as two or three units where a bootstrap
  over units does not. The method is recorded per row.
* **Held-out check** by ``group``: the groups are dealt into folds (one per group up to
  ``HOLDOUT_FOLDS``); each fold's healthy cases are scored against the threshold set without
  them, and the alarms are pooled. The check is consistent when the pooled false-alarm rates at
  the two ends of the thresholds' intervals bracket ``far`` within their Clopper-Pearson
  intervals: it tests the interval the evaluation states, not only its point.
* **Detection rates** with Clopper-Pearson intervals.
* **AUC** by the Mann-Whitney statistic (ties counted half), its interval by Hanley & McNeil (1982).
* **Probability of detection** against fault size (MIL-HDBK-1823A, 2009): hit/miss, a logistic model
  in log size fitted by maximum likelihood, ``a90`` where the fit reaches 0.9 and ``a90/95`` where
  the one-sided 95 % Wald bound of the linear predictor does; and signal response ("a-hat vs a"):
  least squares of the log indicator on log size, ``POD(a) = Phi((b0 + b1 log a - log th) / s)``,
  ``a90/95`` from the 95 % bound of the fitted line (the delta method on ``b0, b1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
from scipy import stats

from ..config.validation import Fraction, check
from ..errors import InputError

#: healthy cases per false alarm needed for the empirical quantile (else the parametric fit)
MIN_EMPIRICAL = 10
#: bootstrap resamples of a parametric threshold's interval
BOOTSTRAP = 400
#: draws of the generalized pivotal quantity of a threshold by group
PIVOT_DRAWS = 4000
#: most folds of the held-out check (one per group below it)
HOLDOUT_FOLDS = 5
#: distinct fault sizes a POD fit needs (two sizes always separate: no slope to speak of)
MIN_SIZES = 3
#: the columns of the case table that are not indicators
NOT_INDICATORS = {"fault_size", "fault_tooth", "severity", "wear_severity"}


@dataclass(frozen=True)
class Threshold:
    """A threshold of one indicator column at one false-alarm rate.

    Attributes
    ----------
    column : str
        The indicator column (``<indicator>__<channel>``), or empty.
    direction : {"above", "below"}
        The side that alarms.
    value : float
        The threshold, in the indicator's unit.
    low, high : float
        Its interval at the evaluation's confidence (may be infinite for an empirical threshold
        near the sample's end).
    method : str
        ``"empirical"``, or ``"gaussian"`` / ``"lognormal"`` (with ``", by group"`` for the
        random-effects fit).
    n_healthy : int
        The finite healthy values it was set from.
    """

    column: str
    direction: str  # "above" or "below": the side that alarms
    value: float
    low: float
    high: float
    method: str  # "empirical" or "gaussian" / "lognormal"
    n_healthy: int

    def alarms(self, values) -> np.ndarray:
        """Which values alarm: beyond the threshold on its ``direction`` side (strictly).

        Parameters
        ----------
        values : array_like
            Indicator values.

        Returns
        -------
        numpy.ndarray of bool
            Same shape as ``values``; NaN never alarms.
        """
        v = np.asarray(values, float)
        return v > self.value if self.direction == "above" else v < self.value


@dataclass
class Evaluation:
    """What :func:`evaluate` returns: one row per indicator column (``summary``), the detection
    rates per fault type and severity class (``detection``), POD fits (``pod``), ROC curves
    (``roc``: column -> (false-alarm rates, detection rates)), the held-out check (in
    ``summary``), and the settings.

    Attributes
    ----------
    summary : pandas.DataFrame
        One row per indicator column: ``column``, ``indicator``, ``channel``, ``direction``,
        ``n_healthy``, ``n_faulty``, ``threshold`` (with ``threshold_low``, ``threshold_high``),
        ``method``, ``auc`` (with ``auc_low``, ``auc_high``), ``detection``; with a held-out check
        also ``holdout_n``, ``holdout_false_alarms``, ``holdout_far`` (with ``holdout_far_low``,
        ``holdout_far_high``: pooled over the folds at their point thresholds),
        ``holdout_false_alarms_strict`` and ``holdout_false_alarms_lenient`` (at the ends of the
        thresholds' intervals) and ``holdout_consistent``.
    detection : pandas.DataFrame
        One row per (column, fault type, severity class or ``all``): ``n``, ``detected``,
        ``rate`` (with ``rate_low``, ``rate_high``) and ``auc`` (``all`` rows only).
    pod : pandas.DataFrame
        One row per (column, fault type, model) of the types with sizes: the keys of
        :func:`pod_hit_miss` and :func:`pod_signal_response`.
    roc : dict
        Column -> (false-alarm rates, detection rates), arrays of the same shape.
    settings : dict
        ``far``, ``group``, ``confidence``, ``seed``, ``n_cases``, ``n_healthy`` and
        ``fault_types``.
    """

    summary: pd.DataFrame
    detection: pd.DataFrame
    pod: pd.DataFrame
    roc: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    def ranking(self, fault_type: str | None = None) -> pd.DataFrame:
        """Indicator columns ranked by AUC against all faulty cases, or against one fault type's
        cases (its detection rows), best first.

        Parameters
        ----------
        fault_type : str, optional
            A fault type of ``settings["fault_types"]``; None for all faulty cases.

        Returns
        -------
        pandas.DataFrame
            Rows of ``summary`` (None) or of ``detection`` (severity class ``all``), by AUC
            descending (ties keep their order).
        """
        if fault_type is None:
            return self.summary.sort_values("auc", ascending=False, kind="stable")
        d = self.detection[(self.detection["fault_type"] == fault_type)
                           & (self.detection["severity_class"] == "all")]
        return d.sort_values("auc", ascending=False, kind="stable")


def indicator_columns(frame: pd.DataFrame) -> list[str]:
    """The ``<indicator>__<channel>`` columns of a case table.

    Parameters
    ----------
    frame : pandas.DataFrame
        A case table (``Catalog.cases()``).

    Returns
    -------
    list of str
        The numeric columns whose names hold ``__``, in the table's order.
    """
    return [c for c in frame.columns if "__" in c and c not in NOT_INDICATORS
            and pd.api.types.is_numeric_dtype(frame[c])]


def primary_fault(fault_type) -> np.ndarray:
    """A case's fault type for the evaluation: its local fault when it has one (``crack+wear`` is a
    crack), ``wear``, or ``none``.

    Parameters
    ----------
    fault_type : array_like of str, shape (n,)
        The ``fault_type`` column (``"+"``-joined combinations).

    Returns
    -------
    numpy.ndarray of object, shape (n,)
        The evaluation's fault type per case (several local faults stay ``"+"``-joined).
    """
    out = []
    for t in np.asarray(fault_type, dtype=object):
        parts = [p for p in str(t).split("+") if p not in ("wear", "none")]
        out.append(parts[0] if len(parts) == 1 else ("+".join(parts) if parts else
                                                      ("wear" if "wear" in str(t) else "none")))
    return np.array(out, dtype=object)


# ------------------------------------------------------------------------------ statistics
def clopper_pearson(k, n, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray]:
    """Exact binomial interval of ``k`` successes in ``n`` (arrays), two-sided ``confidence``.

    Parameters
    ----------
    k, n : array_like of int
        Successes and trials (broadcast together).
    confidence : float
        Two-sided confidence level, in (0, 1).

    Returns
    -------
    low, high : numpy.ndarray
        The interval's bounds on the success rate (``low`` is 0 when ``k = 0``, ``high`` is 1
        when ``k = n``; both NaN where ``n = 0``).
    """
    k, n = np.asarray(k, float), np.asarray(n, float)
    a = (1 - confidence) / 2
    with np.errstate(invalid="ignore", divide="ignore"):
        lo = np.where(k > 0, stats.beta.ppf(a, k, n - k + 1), 0.0)
        hi = np.where(k < n, stats.beta.ppf(1 - a, k + 1, n - k), 1.0)
    return np.where(n > 0, lo, np.nan), np.where(n > 0, hi, np.nan)


def auc(healthy, faulty) -> tuple[float, float, float]:
    """Area under the ROC curve (faulty above healthy), by Mann-Whitney with ties half, and its
    95 % interval (Hanley & McNeil 1982).

    Parameters
    ----------
    healthy, faulty : array_like
        Indicator values of the healthy and faulty cases (non-finite values are dropped).

    Returns
    -------
    tuple of float
        ``(auc, low, high)``, each in [0, 1]; NaN when either set is empty.
    """
    h, f = np.asarray(healthy, float), np.asarray(faulty, float)
    h, f = h[np.isfinite(h)], f[np.isfinite(f)]
    if not h.size or not f.size:
        return (np.nan,) * 3
    ranks = stats.rankdata(np.concatenate([h, f]))
    u = ranks[h.size:].sum() - f.size * (f.size + 1) / 2
    a = u / (h.size * f.size)
    q1, q2 = a / (2 - a), 2 * a * a / (1 + a)
    var = (a * (1 - a) + (f.size - 1) * (q1 - a * a) + (h.size - 1) * (q2 - a * a)) / (
        h.size * f.size)
    se = math.sqrt(max(var, 0.0))
    return float(a), float(max(0.0, a - 1.96 * se)), float(min(1.0, a + 1.96 * se))


def roc_curve(healthy, faulty) -> tuple[np.ndarray, np.ndarray]:
    """False-alarm and detection rates of every threshold between the values (faulty above).

    Parameters
    ----------
    healthy, faulty : array_like
        Indicator values of the healthy and faulty cases.

    Returns
    -------
    far, detection : numpy.ndarray, shape (n_distinct + 2,)
        The rates: (0, 0) first, then one point per threshold, infinity and each distinct value
        of either set in descending order (a value alarms when it is above the threshold).
    """
    h, f = np.sort(np.asarray(healthy, float)), np.sort(np.asarray(faulty, float))
    t = np.unique(np.concatenate([h, f, [np.inf]]))[::-1]
    far = 1 - np.searchsorted(h, t, side="right") / max(h.size, 1)
    pd_ = 1 - np.searchsorted(f, t, side="right") / max(f.size, 1)
    return np.concatenate([[0.0], far]), np.concatenate([[0.0], pd_])


def _order_statistic_interval(n: int, p: float, confidence: float) -> tuple[int, int]:
    """Ranks (0-based, inclusive; -1 or n when open) bracketing the p-quantile with at least
    ``confidence`` (the binomial distribution of the number of values below it)."""
    a = (1 - confidence) / 2
    lo = int(stats.binom.ppf(a, n, p)) - 1
    hi = int(stats.binom.ppf(1 - a, n, p))
    return lo, hi


def _tail_quantile(y, groups, z: float) -> float:
    """``mu + z sigma`` of a normal fitted to ``y``; with ``groups``, a one-way random-effects
    normal (the spread between groups plus the spread within them: a new group's value)."""
    if groups is None:
        return y.mean() + z * y.std(ddof=1)
    keys, inverse, counts = np.unique(groups, return_inverse=True, return_counts=True)
    means = np.bincount(inverse, y) / counts
    within = ((y - means[inverse]) ** 2).sum() / max(y.size - keys.size, 1)
    between = max(means.var(ddof=1) - within * np.mean(1.0 / counts), 0.0)
    return means.mean() + z * math.sqrt(between + within)


def _grouped_quantile_interval(y, groups, z: float, confidence: float,
                               rng: np.random.Generator) -> tuple[float, float]:
    """Generalized confidence interval of ``mu + z sqrt(sb^2 + sw^2)`` in the one-way
    random-effects normal ``y_ij = mu + b_i + e_ij`` (Krishnamoorthy & Mathew, Technometrics 46,
    2004, unbalanced groups through the harmonic-mean group size of Thomas & Hultquist, 1978).

    The pivots: ``SSE / sw^2 ~ chi2(N - a)`` (within groups) and ``SSM / (sb^2 + sw^2 / n~) ~
    chi2(a - 1)`` (between the ``a`` group means), the mean of the means ``~ N(mu, (sb^2 + sw^2 /
    n~) / a)``. With two groups the between pivot has one degree of freedom and the interval is as
    wide as the evidence about a new gearbox deserves.
    """
    keys, inverse, counts = np.unique(groups, return_inverse=True, return_counts=True)
    a = keys.size
    means = np.bincount(inverse, y) / counts
    sse, dfe = float(((y - means[inverse]) ** 2).sum()), y.size - a
    ssm = float(((means - means.mean()) ** 2).sum())
    n_tilde = a / np.sum(1.0 / counts)
    r_within = sse / rng.chisquare(dfe, PIVOT_DRAWS) if dfe > 0 else np.zeros(PIVOT_DRAWS)
    r_means = ssm / rng.chisquare(a - 1, PIVOT_DRAWS)
    r_between = np.maximum(r_means - r_within / n_tilde, 0.0)
    r_mu = means.mean() - rng.standard_normal(PIVOT_DRAWS) * np.sqrt(r_means / a)
    q = r_mu + z * np.sqrt(r_between + r_within)
    lo, hi = np.quantile(q, [(1 - confidence) / 2, (1 + confidence) / 2])
    return float(lo), float(hi)


def threshold_at(values, far: float, direction: str = "above", confidence: float = 0.95,
                 seed: int = 0, column: str = "", groups=None) -> Threshold:
    """The threshold of healthy ``values`` at false-alarm rate ``far`` (module docstring).

    ``groups`` (same shape): the independent unit each value comes from (a gearbox). The
    parametric tail is then that of a one-way random-effects normal and its interval the
    generalized confidence interval of :func:`_grouped_quantile_interval`: cases of one gearbox
    are not independent evidence about the next one. It covers at about its nominal level from
    two groups up (92.5 to 97 % for 95 %, ``tests/analysis/test_evaluation.py``), where a
    bootstrap over eight groups covered ~80 % and one over the cases 35 %.

    Parameters
    ----------
    values : array_like
        The healthy cases' indicator values (non-finite values are dropped).
    far : float
        False-alarm rate, in (0, 1).
    direction : {"above", "below"}
        The side that alarms.
    confidence : float
        Level of the threshold's interval.
    seed : int
        Seed of the bootstrap (parametric thresholds).
    column : str
        The column's name, for the result and the error message.
    groups : array_like, optional
        The unit each value comes from (same shape as ``values``); None, or fewer than two
        groups, for independent values.

    Returns
    -------
    Threshold
        The threshold, its interval and method.

    Raises
    ------
    InputError
        If fewer than 3 finite values are given.
    """
    v = np.asarray(values, float)
    finite = np.isfinite(v)
    v = v[finite]
    g = None if groups is None else np.asarray(groups, dtype=object)[finite].astype(str)
    if g is not None and np.unique(g).size < 2:
        g = None
    if v.size < 3:
        raise InputError("healthy", f"{column or 'the indicator'} has {v.size} healthy values; "
                         "a threshold needs at least 3", v.size)
    sign = 1.0 if direction == "above" else -1.0
    positive = bool(np.all(v > 0))
    # a positive indicator's tail is fitted in its logarithm (either side)
    y = sign * (np.log(v) if positive else v)
    x = np.sort(y)
    p = 1 - far
    if v.size * far >= MIN_EMPIRICAL:
        k = min(int(math.ceil(p * v.size)) - 1, v.size - 1)
        lo_r, hi_r = _order_statistic_interval(v.size, p, confidence)
        lo = x[lo_r] if lo_r >= 0 else -np.inf
        hi = x[hi_r] if hi_r < v.size else np.inf
        value, method = x[k], "empirical"
    else:
        z = stats.norm.ppf(p)
        rng = np.random.default_rng(seed)
        if g is None:
            boot = [_tail_quantile(rng.choice(y, y.size), None, z) for _ in range(BOOTSTRAP)]
            lo, hi = np.quantile(np.asarray(boot), [(1 - confidence) / 2, (1 + confidence) / 2])
        else:
            lo, hi = _grouped_quantile_interval(y, g, z, confidence, rng)
        value = _tail_quantile(y, g, z)
        method = ("lognormal" if positive else "gaussian") + ("" if g is None else ", by group")
    if sign < 0:
        value, lo, hi = -value, -hi, -lo
    if positive:
        value, lo, hi = np.exp(value), np.exp(lo), np.exp(hi)
    return Threshold(column, direction, float(value), float(lo), float(hi), method, int(v.size))


# ------------------------------------------------------------------------------------ POD
def _logistic_fit(x, hit):
    """Maximum-likelihood logistic regression ``P = 1 / (1 + exp(-(b0 + b1 x)))``: coefficients
    and their covariance (Newton-Raphson; None when the data separate perfectly)."""
    X = np.column_stack([np.ones_like(x), x])
    b = np.zeros(2)
    for _ in range(100):
        p = 1 / (1 + np.exp(-(X @ b)))
        w = p * (1 - p)
        hess = X.T @ (X * w[:, None])
        try:
            step = np.linalg.solve(hess, X.T @ (hit - p))
        except np.linalg.LinAlgError:
            return None
        b = b + step
        if np.abs(step).max() < 1e-10:
            break
        if np.abs(b).max() > 1e3:
            return None  # perfect separation: no finite maximum
    p = 1 / (1 + np.exp(-(X @ b)))
    hess = X.T @ (X * (p * (1 - p))[:, None])
    try:
        return b, np.linalg.inv(hess)
    except np.linalg.LinAlgError:
        return None


def pod_hit_miss(size, hit, grid=None) -> dict:
    """Hit/miss POD (MIL-HDBK-1823A): logistic in log size; ``a50``, ``a90``, ``a90_95`` (the size
    where the 95 % one-sided lower bound reaches 0.9), NaN where the data do not determine them.

    Sizes beyond four times the tested range are NaN too (an extrapolation).

    Parameters
    ----------
    size : array_like, shape (n,)
        Fault sizes (the type's unit: mm, or wear severity); non-finite or non-positive sizes are
        dropped.
    hit : array_like of bool, shape (n,)
        Whether each case was detected.
    grid : array_like, optional
        Sizes at which the lower bound is searched for ``a90_95``, ascending; None for 2001
        log-spaced sizes from a quarter of the smallest to four times the largest.

    Returns
    -------
    dict
        ``model`` (``"hit_miss"``), ``n`` (cases used), ``a50``, ``a90``, ``a90_95`` (sizes) and
        the logistic coefficients ``b0``, ``b1`` (of log size).
    """
    a = np.asarray(size, float)
    h = np.asarray(hit, float)
    ok = np.isfinite(a) & (a > 0)
    a, h = a[ok], h[ok]
    out = {"model": "hit_miss", "n": int(a.size), "a50": np.nan, "a90": np.nan,
           "a90_95": np.nan, "b0": np.nan, "b1": np.nan}
    if a.size < 4 or np.unique(a).size < MIN_SIZES or h.min() == h.max():
        return out
    fit = _logistic_fit(np.log(a), h)
    if fit is None or fit[0][1] <= 0:
        return out
    (b0, b1), cov = fit
    grid = np.geomspace(a.min() / 4, a.max() * 4, 2001) if grid is None else grid
    x = np.log(grid)
    eta = b0 + b1 * x
    with np.errstate(over="ignore", invalid="ignore"):
        se = np.sqrt(np.clip(cov[0, 0] + 2 * x * cov[0, 1] + x * x * cov[1, 1], 0, None))
        lower = 1 / (1 + np.exp(-(eta - 1.645 * se)))
    logit90 = math.log(9.0)
    out.update(b0=float(b0), b1=float(b1), a50=float(math.exp(-b0 / b1)),
               a90=float(math.exp((logit90 - b0) / b1)))
    reach = np.flatnonzero(lower >= 0.9)
    if reach.size:
        out["a90_95"] = float(grid[reach[0]])
    return _within_range(out, a)


def pod_signal_response(size, response, threshold: float, direction: str = "above") -> dict:
    """"a-hat vs a" POD: least squares of log response on log size; POD(a) = Phi((mu(a) - log
    th) / s); ``a90`` and ``a90_95`` (from the one-sided 95 % bound of the fitted mean).

    NaN where the data do not determine a size, or beyond four times the tested range.

    Parameters
    ----------
    size : array_like, shape (n,)
        Fault sizes; non-finite or non-positive sizes (and responses) are dropped.
    response : array_like, shape (n,)
        The indicator's value per case (> 0).
    threshold : float
        The detection threshold, in the indicator's unit.
    direction : {"above", "below"}
        The side that alarms; ``"below"`` fits the reciprocals.

    Returns
    -------
    dict
        ``model`` (``"signal_response"``), ``n``, ``a50``, ``a90``, ``a90_95`` (sizes) and the
        line's ``b0``, ``b1`` (log response on log size).
    """
    a = np.asarray(size, float)
    r = np.asarray(response, float)
    if direction == "below":  # an indicator that falls with damage: its reciprocal rises
        r, threshold = 1 / r, 1 / threshold
    ok = np.isfinite(a) & (a > 0) & np.isfinite(r) & (r > 0)
    a, r = a[ok], r[ok]
    out = {"model": "signal_response", "n": int(a.size), "a50": np.nan, "a90": np.nan,
           "a90_95": np.nan, "b0": np.nan, "b1": np.nan}
    if a.size < 4 or np.unique(a).size < MIN_SIZES or threshold <= 0:
        return out
    x, y = np.log(a), np.log(r)
    X = np.column_stack([np.ones_like(x), x])
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    resid = y - X @ beta
    s = math.sqrt(resid @ resid / max(a.size - 2, 1))
    b0, b1 = beta
    out.update(b0=float(b0), b1=float(b1))
    if b1 <= 0 or s == 0:
        return out
    cov = s * s * np.linalg.inv(X.T @ X)
    lt = math.log(threshold)
    z90 = stats.norm.ppf(0.9)
    out["a50"] = float(math.exp((lt - b0) / b1))
    out["a90"] = float(math.exp((lt + z90 * s - b0) / b1))
    grid = np.log(np.geomspace(a.min() / 4, a.max() * 4, 2001))
    se = np.sqrt(cov[0, 0] + 2 * grid * cov[0, 1] + grid * grid * cov[1, 1])
    lower = b0 + b1 * grid - 1.645 * se
    reach = np.flatnonzero(stats.norm.cdf((lower - lt) / s) >= 0.9)
    if reach.size:
        out["a90_95"] = float(np.exp(grid[reach[0]]))
    return _within_range(out, a)


def _within_range(out: dict, sizes) -> dict:
    """A POD size outside four times the tested range is an extrapolation the data do not
    support: NaN (MIL-HDBK-1823A reports a90/95 only within the data)."""
    lo, hi = np.min(sizes) / 4, np.max(sizes) * 4
    for key in ("a50", "a90", "a90_95"):
        if np.isfinite(out[key]) and not lo <= out[key] <= hi:
            out[key] = np.nan
    return out


# ------------------------------------------------------------------------------- evaluate
def _check_inputs(frame: pd.DataFrame, far: float, group: str | None, columns) -> list[str]:
    check("far", far, Fraction)  # a false-alarm rate
    for need in ("healthy", "fault_type"):
        if need not in frame:
            raise InputError("catalog", f"the case table has no {need!r} column", need)
    if group is not None and group not in frame:
        raise InputError("group", "not a column of the case table", group)
    available = indicator_columns(frame)
    if columns is None:
        columns = available
    else:
        columns = list(columns)
        for c in columns:
            if c not in available:
                names = sorted({a.split("__")[0] for a in available})
                raise InputError("indicator", f"not an indicator column ({', '.join(names)}, "
                                 "as <indicator>__<channel>)", c)
    if not frame["healthy"].astype(bool).any():
        raise InputError("catalog", "holds no healthy case: no threshold can be set",
                         int(len(frame)))
    return columns


def _holdout_folds(frame: pd.DataFrame, group: str, seed: int) -> np.ndarray:
    """The held-out fold of every case: its group's place in a seeded hash order, dealt into
    ``min(groups, HOLDOUT_FOLDS)`` folds (one group per fold when there are few)."""
    import hashlib

    keys = pd.unique(frame[group].astype(str))
    order = sorted(keys, key=lambda v: hashlib.sha256(f"{seed}:{v}".encode()).digest())
    folds = max(min(len(keys), HOLDOUT_FOLDS), 1)
    fold_of = {k: i % folds for i, k in enumerate(order)}
    return frame[group].astype(str).map(fold_of).to_numpy(int)


def _holdout_check(frame: pd.DataFrame, v: np.ndarray, healthy: np.ndarray, folds: np.ndarray,
                   group: str, far: float, direction: str, confidence: float, seed: int,
                   col: str) -> dict:
    """The held-out check of one column (module docstring): each fold's healthy cases against
    the threshold set on the others; alarms pooled at the thresholds and at their intervals'
    ends."""
    n = alarms = at_strict = at_lenient = 0
    for k in np.unique(folds[healthy]):
        cal = healthy & (folds != k) & np.isfinite(v)
        test = healthy & (folds == k) & np.isfinite(v)
        if cal.sum() < 3 or not test.any():
            continue
        th = threshold_at(v[cal], far, direction, confidence, seed, col,
                          frame[group].to_numpy()[cal])
        strict, lenient = (th.high, th.low) if direction == "above" else (th.low, th.high)
        n += int(test.sum())
        alarms += int(th.alarms(v[test]).sum())
        at_strict += int(replace(th, value=strict).alarms(v[test]).sum())
        at_lenient += int(replace(th, value=lenient).alarms(v[test]).sum())
    if not n:
        return {}
    lo, hi = clopper_pearson(alarms, n, confidence)
    consistent = (clopper_pearson(at_strict, n, confidence)[0] <= far
                  <= clopper_pearson(at_lenient, n, confidence)[1])
    return {"holdout_n": n, "holdout_false_alarms": alarms, "holdout_far": alarms / n,
            "holdout_far_low": float(lo), "holdout_far_high": float(hi),
            "holdout_false_alarms_strict": at_strict, "holdout_false_alarms_lenient": at_lenient,
            "holdout_consistent": bool(consistent)}


def evaluate(frame: pd.DataFrame, far: float = 1e-3, group: str | None = "unit_id",
             columns=None, confidence: float = 0.95, seed: int = 0) -> Evaluation:
    """Evaluate every indicator column of a case table.

    Parameters
    ----------
    frame : DataFrame
        A case table (``Catalog.cases()``).
    far : float
        False-alarm rate of the thresholds, in (0, 1).
    group : str, optional
        Column whose values are independent units of evidence (default ``unit_id``: gearboxes).
        Its values are dealt into folds (seeded hash); the healthy cases of each fold are
        scored against a threshold set without them: the held-out check (module docstring).
        None: no check.
    columns : list of str, optional
        Indicator columns (default: every ``<indicator>__<channel>`` column).
    confidence : float
        Level of every interval (thresholds, rates, held-out false-alarm rate).
    seed : int
        Seed of the bootstrap intervals and of the held-out split.

    Returns
    -------
    Evaluation

    Raises
    ------
    InputError
        If ``far`` is not in (0, 1), the table lacks the ``healthy`` or ``fault_type`` column or
        ``group``, a column is not an indicator column, or no case is healthy.
    """
    columns = _check_inputs(frame, far, group, columns)
    healthy = frame["healthy"].astype(bool).to_numpy()
    kind = primary_fault(frame["fault_type"])
    sev = frame["severity_class"].astype(str).to_numpy() if "severity_class" in frame else None
    folds = None
    if group is not None and frame.loc[healthy, group].nunique() >= 2:
        folds = _holdout_folds(frame, group, seed)
    rows, det, pods, roc = [], [], [], {}
    types = [t for t in pd.unique(kind) if t != "none"]
    for col in columns:
        v = frame[col].to_numpy(float)
        h, f = v[healthy], v[~healthy]
        h, f_ok = h[np.isfinite(h)], f[np.isfinite(f)]
        if h.size < 3:
            continue
        direction = "above" if (not f_ok.size or np.median(f_ok) >= np.median(h)) else "below"
        sign = 1.0 if direction == "above" else -1.0
        groups = frame[group].to_numpy()[healthy] if group is not None else None
        th = threshold_at(v[healthy], far, direction, confidence, seed, col, groups)
        a, a_lo, a_hi = auc(sign * h, sign * f_ok)
        roc[col] = roc_curve(sign * h, sign * f_ok)
        row = {"column": col, "indicator": col.split("__")[0], "channel": col.split("__", 1)[1],
               "direction": direction, "n_healthy": th.n_healthy, "n_faulty": int(f_ok.size),
               "threshold": th.value, "threshold_low": th.low, "threshold_high": th.high,
               "method": th.method, "auc": a, "auc_low": a_lo, "auc_high": a_hi,
               "detection": float(th.alarms(f_ok).mean()) if f_ok.size else np.nan}
        if folds is not None:
            row.update(_holdout_check(frame, v, healthy, folds, group, far, direction,
                                      confidence, seed, col))
        rows.append(row)
        for t in types:
            sel_t = (kind == t) & np.isfinite(v)
            classes = ["all"] + ([c for c in ("light", "intermediate", "severe")
                                  if sev is not None and (sev[sel_t] == c).any()])
            for c in classes:
                sel = sel_t if c == "all" else sel_t & (sev == c)
                n = int(sel.sum())
                k = int(th.alarms(v[sel]).sum())
                lo, hi = clopper_pearson(k, n, confidence)
                ta, _, _ = auc(sign * h, sign * v[sel]) if c == "all" else (np.nan,) * 3
                det.append({"column": col, "fault_type": t, "severity_class": c, "n": n,
                            "detected": k, "rate": k / n if n else np.nan, "rate_low": float(lo),
                            "rate_high": float(hi), "auc": ta})
            size = _size_of(frame, kind == t, t)
            if size is not None:
                sel = (kind == t) & np.isfinite(v)
                hm = pod_hit_miss(size[sel], th.alarms(v[sel]))
                sr = pod_signal_response(size[sel], v[sel], th.value, direction)
                for p in (hm, sr):
                    pods.append({"column": col, "fault_type": t, **p})
    summary = pd.DataFrame(rows)
    settings = {"far": far, "group": group, "confidence": confidence, "seed": seed,
                "n_cases": int(len(frame)), "n_healthy": int(healthy.sum()),
                "fault_types": types}
    return Evaluation(summary, pd.DataFrame(det), pd.DataFrame(pods), roc, settings)


def _size_of(frame: pd.DataFrame, mask, fault_type: str):
    """The physical size of a fault type's cases (``fault_size``; the wear severity for wear),
    None when the type has fewer than ``MIN_SIZES`` distinct sizes."""
    if fault_type == "wear":
        size = frame["wear_severity"].to_numpy(float) if "wear_severity" in frame else None
    elif "fault_size" in frame:
        size = frame["fault_size"].to_numpy(float)
    else:
        size = None
    if size is None or np.unique(size[mask][np.isfinite(size[mask])]).size < MIN_SIZES:
        return None
    return size


def transfer(frame: pd.DataFrame, by: str, far: float = 1e-3, columns=None,
             confidence: float = 0.95) -> pd.DataFrame:
    """Cross-condition transfer: thresholds set on the healthy cases of each value of ``by`` (a
    speed, torque, planet count, sensor set...) scored on every value: the false-alarm rate (with
    its interval) and the detection rate there. One row per (column, source, target).

    Sources with fewer than 3 finite healthy values are skipped.

    Parameters
    ----------
    frame : pandas.DataFrame
        A case table (``Catalog.cases()``).
    by : str
        The column whose values are the conditions.
    far : float
        False-alarm rate of the thresholds, in (0, 1).
    columns : list of str, optional
        Indicator columns (default: every ``<indicator>__<channel>`` column).
    confidence : float
        Level of the false-alarm rate intervals.

    Returns
    -------
    pandas.DataFrame
        Columns ``column``, ``<by>_source``, ``<by>_target``, ``threshold``, ``n_healthy``,
        ``far`` (with ``far_low``, ``far_high``) and ``detection``.

    Raises
    ------
    InputError
        If ``by`` is not a column, or for the reasons of :func:`evaluate`.
    """
    if by not in frame:
        raise InputError("by", "not a column of the case table", by)
    columns = _check_inputs(frame, far, None, columns)
    healthy = frame["healthy"].astype(bool).to_numpy()
    values = sorted(pd.unique(frame[by]))
    out = []
    for col in columns:
        v = frame[col].to_numpy(float)
        direction = "above"
        f_all, h_all = v[~healthy], v[healthy]
        if np.isfinite(f_all).any() and np.nanmedian(f_all) < np.nanmedian(h_all):
            direction = "below"
        for src in values:
            s = healthy & (frame[by] == src).to_numpy() & np.isfinite(v)
            if s.sum() < 3:
                continue
            th = threshold_at(v[s], far, direction, confidence, 0, col)
            for dst in values:
                d = (frame[by] == dst).to_numpy() & np.isfinite(v)
                dh, df = d & healthy, d & ~healthy
                fa = int(th.alarms(v[dh]).sum())
                lo, hi = clopper_pearson(fa, int(dh.sum()), confidence)
                out.append({"column": col, by + "_source": src, by + "_target": dst,
                            "threshold": th.value, "n_healthy": int(dh.sum()),
                            "far": fa / dh.sum() if dh.sum() else np.nan,
                            "far_low": float(lo), "far_high": float(hi),
                            "detection": float(th.alarms(v[df]).mean()) if df.any() else np.nan})
    return pd.DataFrame(out)
