"""What a sweep's results say: fault probability with its interval, by factor, and which factors matter.

Pure functions over a store's DataFrame (:func:`dathc.sweep.load`), every value SI. A *fault* is an
overspeed descent; its probability is estimated among the runs that can show one: ``status == "ok"``
and ``erected`` (a run that never reached the upright stop never retracted under load). The 95 %
interval is Wilson's score interval, which stays inside [0, 1] and is sound for few runs and for
probabilities near 0 or 1.

Which factors matter is told by Spearman's rank correlation of each factor with the fault indicator
(over the same runs) and with the peak retraction speed (over every ok run with a speed): a
rank correlation needs no model and is unaffected by the factors' units or monotone transforms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

Z95 = 1.959963984540054
"""The 97.5 % quantile of the standard normal distribution (a two-sided 95 % interval)."""
FAULT = "overspeed_descent"
SPEED = "peak_retraction_speed"


@dataclass(frozen=True)
class Estimate:
    """A fault probability: ``faults`` of ``runs``, the estimate and its 95 % Wilson interval.

    Attributes
    ----------
    faults, runs : int
        Runs with an overspeed descent, runs that could show one (ok and erected).
    p, low, high : float
        ``faults / runs`` and the interval's bounds (NaN when ``runs`` is 0).
    """

    faults: int
    runs: int
    p: float
    low: float
    high: float


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson's score interval for a binomial proportion ``k / n`` (SciPy's
    ``binomtest(k, n).proportion_ci(method="wilson")``).

    Parameters
    ----------
    k, n : int
        Successes and trials (``0 <= k <= n``).
    z : float
        The normal quantile of the confidence level (default: 95 %, two-sided).

    Returns
    -------
    (float, float)
        The lower and upper bound; ``(nan, nan)`` for ``n == 0``.
    """
    from scipy.stats import binomtest, norm

    if not 0 <= k <= n:
        raise ValueError(f"wilson: need 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return math.nan, math.nan
    level = float(2.0 * norm.cdf(z) - 1.0)
    ci = binomtest(k, n).proportion_ci(confidence_level=level, method="wilson")
    return max(0.0, float(ci.low)), min(1.0, float(ci.high))


def at_risk(frame: Any) -> Any:
    """The runs that can show an overspeed descent: ``status == "ok"`` and erected."""
    if len(frame) == 0:
        return frame
    return frame[(frame["status"] == "ok") & frame["erected"].fillna(False).astype(bool)]


def estimate(frame: Any) -> Estimate:
    """The fault probability among the runs of ``frame`` that can show one (:func:`at_risk`)."""
    risk = at_risk(frame)
    n = len(risk)
    k = int(risk[FAULT].fillna(False).astype(bool).sum()) if n else 0
    low, high = wilson(k, n)
    return Estimate(k, n, k / n if n else math.nan, low, high)


def runs_text(runs: int, planned: int | None, store: str) -> str:
    """How many runs a store holds of those its sweep plans: ``"120 of 240 planned runs (unfinished:
    resume with ...)"``, so that a count over a part of the plan never passes for the whole sweep."""
    if planned is None:
        return f"{runs} runs"
    text = f"{runs} of {planned} planned runs"
    if runs < planned:
        text += (
            f" (unfinished: resume with `dathc sweep SWEEP.toml --out {store}`, SWEEP.toml the sweep that "
            f"made it, as in {store}/sweep.toml)"
        )
    return text


def factor_keys(frame: Any) -> list[str]:
    """The factor columns of a store's frame: those between ``run_id`` and ``status``."""
    cols = list(frame.columns)
    if "run_id" not in cols or "status" not in cols:
        return []
    return cols[cols.index("run_id") + 1 : cols.index("status")]


def bin_edges(values: Any, bins: int) -> np.ndarray:
    """``bins`` equal-width bins over the values' range: ``bins + 1`` edges (one bin for a constant)."""
    if bins < 1:
        raise ValueError(f"--bins: {bins} must be at least 1")
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return np.array([0.0, 1.0])
    lo, hi = float(v.min()), float(v.max())
    if hi <= lo:
        return np.array([lo, lo])
    return np.linspace(lo, hi, bins + 1)


def bin_index(values: Any, edges: np.ndarray) -> np.ndarray:
    """The bin of each value (0 .. len(edges) - 2; the last bin holds its upper edge; -1 for NaN)."""
    v = np.asarray(values, dtype=float)
    nbins = max(1, len(edges) - 1)
    idx = np.clip(np.searchsorted(edges, v, side="right") - 1, 0, nbins - 1)
    return np.where(np.isfinite(v), idx, -1)


@dataclass(frozen=True)
class Group:
    """One group of runs: its factor range ``[low, high]`` (equal for a discrete value) and its estimate."""

    low: float
    high: float
    estimate: Estimate


def by_factor(frame: Any, key: str, bins: int = 5, discrete: bool = False) -> list[Group]:
    """The fault probability in groups of one factor.

    Parameters
    ----------
    frame : DataFrame
        A store's results.
    key : str
        The factor's column.
    bins : int
        Equal-width bins over the factor's range (a continuous factor).
    discrete : bool
        Group by each of the factor's values instead of bins.

    Returns
    -------
    list of Group
        In increasing order of the factor; every bin, also an empty one.
    """
    if bins < 1:
        raise ValueError(f"--bins: {bins} must be at least 1")
    values = np.asarray(frame[key], dtype=float)
    if discrete:
        levels = np.unique(values[np.isfinite(values)])
        return [Group(float(v), float(v), estimate(frame[values == v])) for v in levels]
    edges = bin_edges(values, bins)
    idx = bin_index(values, edges)
    return [Group(float(edges[i]), float(edges[i + 1]), estimate(frame[idx == i])) for i in range(len(edges) - 1)]


def _spearman(x: Any, y: Any) -> tuple[float, float]:
    """Spearman's rho and its p-value; NaN where either is constant or there are fewer than 3 pairs."""
    from scipy.stats import spearmanr

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan, math.nan
    res = spearmanr(x, y)  # constant input, the one case scipy warns of, is answered above
    return float(res.statistic), float(res.pvalue)


@dataclass(frozen=True)
class Influence:
    """How one factor goes with the outcomes: Spearman's rho (and p-value) with the fault and the peak speed."""

    key: str
    rho_fault: float
    p_fault: float
    rho_speed: float
    p_speed: float

    @property
    def strength(self) -> tuple[float, float]:
        """The sort key: |rho| with the fault, then with the speed (NaN counts as -1)."""
        return (_abs(self.rho_fault), _abs(self.rho_speed))


def _abs(v: float) -> float:
    return -1.0 if math.isnan(v) else abs(v)


def influences(frame: Any, keys: list[str] | None = None) -> list[Influence]:
    """Each factor's rank correlation with the fault indicator and with the peak retraction speed.

    Parameters
    ----------
    frame : DataFrame
        A store's results.
    keys : list of str, optional
        The factors (default: :func:`factor_keys`).

    Returns
    -------
    list of Influence
        Strongest first (|rho| with the fault, then with the speed; NaN last).
    """
    keys = factor_keys(frame) if keys is None else keys
    risk = at_risk(frame)
    ok = frame[frame["status"] == "ok"] if len(frame) else frame
    out = []
    for k in keys:
        fault = risk[FAULT].fillna(False).astype(float) if len(risk) else []
        rf, pf = _spearman(risk[k] if len(risk) else [], fault)
        rs, ps = _spearman(ok[k] if len(ok) else [], ok[SPEED] if len(ok) else [])
        out.append(Influence(k, rf, pf, rs, ps))
    return sorted(out, key=lambda i: i.strength, reverse=True)


@dataclass(frozen=True)
class FaultMap:
    """The fault probability on a grid of two factors.

    Attributes
    ----------
    x_key, y_key : str
        The factors.
    x_edges, y_edges : ndarray
        The bins' edges [SI] (a discrete factor: its values, each its own bin, edges at midpoints).
    faults, runs : ndarray of int
        Shape ``(len(y bins), len(x bins))``.
    """

    x_key: str
    y_key: str
    x_edges: np.ndarray
    y_edges: np.ndarray
    faults: np.ndarray
    runs: np.ndarray

    @property
    def probability(self) -> np.ndarray:
        """``faults / runs`` per cell, NaN where a cell holds no run."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.runs > 0, self.faults / np.maximum(self.runs, 1), np.nan)


def _axis(values: np.ndarray, bins: int) -> tuple[np.ndarray, np.ndarray]:
    """Edges and each value's bin: the distinct values when there are at most ``bins``, else equal widths."""
    levels = np.unique(values[np.isfinite(values)])
    if 0 < levels.size <= bins:
        if levels.size == 1:
            edges = (
                np.array([levels[0] - 0.5, levels[0] + 0.5]) if levels[0] == 0 else levels[0] * np.array([0.95, 1.05])
            )
            return np.sort(edges), np.where(np.isfinite(values), 0, -1)
        mids = (levels[1:] + levels[:-1]) / 2
        edges = np.concatenate([[2 * levels[0] - mids[0]], mids, [2 * levels[-1] - mids[-1]]])
        return edges, bin_index(values, edges)
    edges = bin_edges(values, bins)
    if edges[0] == edges[-1]:
        edges = np.array([edges[0], edges[0] + 1.0])
    return edges, bin_index(values, edges)


def fault_map(frame: Any, x_key: str, y_key: str, bins: int = 5) -> FaultMap:
    """Faults and runs (:func:`at_risk`) on a grid of ``x_key`` by ``y_key`` (``bins`` per continuous axis)."""
    if bins < 1:
        raise ValueError(f"--bins: {bins} must be at least 1")
    risk = at_risk(frame)
    x = np.asarray(risk[x_key], dtype=float) if len(risk) else np.array([])
    y = np.asarray(risk[y_key], dtype=float) if len(risk) else np.array([])
    fault = np.asarray(risk[FAULT].fillna(False).astype(bool)) if len(risk) else np.array([], dtype=bool)
    xe, xi = _axis(x, bins)
    ye, yi = _axis(y, bins)
    runs = np.zeros((len(ye) - 1, len(xe) - 1), dtype=int)
    faults = np.zeros_like(runs)
    keep = (xi >= 0) & (yi >= 0)
    np.add.at(runs, (yi[keep], xi[keep]), 1)
    np.add.at(faults, (yi[keep], xi[keep]), fault[keep].astype(int))
    return FaultMap(x_key, y_key, xe, ye, faults, runs)


def top_two(frame: Any, keys: list[str] | None = None) -> list[str]:
    """The two factors with the largest |rank correlation| (:func:`influences`); fewer if there are fewer."""
    return [i.key for i in influences(frame, keys)[:2]]


def display(key: str, value: float, digits: int = 3) -> str:
    """A factor's SI value in its engineering unit (``"58.4 kN"``), for what a user reads."""
    from dathc.sweep.keys import parse_key
    from dathc.units import format_value

    if not math.isfinite(value):
        return "-"
    try:
        return format_value(value, parse_key(key).spec, digits=digits)
    except Exception:  # a column that is not a system-file key
        return f"{value:.{digits}g}"
