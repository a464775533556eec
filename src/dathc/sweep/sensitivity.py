"""Sobol' sensitivity indices of a ``saltelli`` sweep: first order and total, with 95 % intervals (SALib).

The first-order index of a factor, ``S1 = V[E(Y | X_i)] / V(Y)``, is the share of an outcome's
variance that the factor explains alone; the total index, ``ST = E[V(Y | X_~i)] / V(Y)``, its share
with every interaction it takes part in (``ST - S1`` is what it does only together with others).
Both are estimated by ``SALib.analyze.sobol`` (Saltelli's 2010 estimators) from the runs of the
sweep's own Saltelli design (:func:`dathc.sweep.sampling.saltelli_points`), in the plan's order, with
bootstrap confidence intervals (:data:`RESAMPLES` resamples, 95 %). The indices are of the factors'
distributions as the sweep file gives them (a range: uniform; a discrete choice: each value equally
likely; a normal: normal).

The estimators need the outcome of every run of the design: a store that is not finished, a run
that was rejected or failed, and, for the fault indicator, a run that did not erect (the fault is
counted among erected runs only, :func:`dathc.sweep.summary.at_risk`) leave the indices out, with
the reason in one line; indices of the remaining runs alone would not be Sobol' indices.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dathc.sweep.summary import FAULT, SPEED

RESAMPLES = 100
"""Bootstrap resamples of each index's confidence interval."""
CONFIDENCE = 0.95
"""Confidence level of the intervals."""


@dataclass(frozen=True)
class Index:
    """One factor's Sobol' indices of one outcome, each with the half-width of its 95 % interval.

    Attributes
    ----------
    key : str
        The factor.
    first, first_conf : float
        The first-order index ``S1`` and its interval's half-width.
    total, total_conf : float
        The total index ``ST`` and its interval's half-width.
    """

    key: str
    first: float
    first_conf: float
    total: float
    total_conf: float


@dataclass(frozen=True)
class Sensitivity:
    """The Sobol' indices of one outcome, or why there are none.

    Attributes
    ----------
    outcome : str
        The store's column: ``overspeed_descent`` (the fault indicator, 0 or 1) or
        ``peak_retraction_speed`` [m/s].
    indices : tuple of Index
        Strongest total index first; empty when not computed.
    reason : str
        Why the indices were not computed (one line); empty when they were.
    """

    outcome: str
    indices: tuple[Index, ...] = ()
    reason: str = ""


def sobol_indices(y: Any, keys: Sequence[str], seed: int = 0) -> tuple[Index, ...] | str:
    """First-order and total Sobol' indices of the outcomes ``y`` of a Saltelli design.

    Parameters
    ----------
    y : array_like
        One outcome per run, in the design's order: ``N (d + 2)`` values for ``d`` factors.
    keys : sequence of str
        The factors, in the design's column order.
    seed : int
        Seed of the bootstrap's own generator (the same seed gives the same intervals).

    Returns
    -------
    tuple of Index or str
        The indices in the order of ``keys``; or, for an outcome without variance over the design's
        A and B runs (no fault at all, say), the reason in words.

    Raises
    ------
    ValueError
        ``y`` of a length that is not a multiple of ``d + 2``, or holding NaN.
    """
    from SALib.analyze import sobol

    y = np.asarray(y, dtype=float).ravel()
    d = len(keys)
    if d == 0 or y.size == 0 or y.size % (d + 2):
        raise ValueError(f"sobol_indices: {y.size} outcomes are not a Saltelli design over {d} factors")
    if not np.all(np.isfinite(y)):
        raise ValueError("sobol_indices: the outcomes hold NaN or infinity")
    step = d + 2
    ab = np.r_[y[0::step], y[step - 1 :: step]]  # the A and B runs: the variance the indices share out
    if np.ptp(ab) <= np.finfo(float).eps:
        return "the same in every run: no variance to share out"
    problem = {"num_vars": d, "names": list(keys), "bounds": [[0.0, 1.0]] * d}
    # SALib draws from numpy's global generator for a seed of 0: give it one of its own always
    res = sobol.analyze(
        problem, y, calc_second_order=False, num_resamples=RESAMPLES, conf_level=CONFIDENCE, seed=seed + 1
    )
    return tuple(
        Index(k, float(res["S1"][j]), float(res["S1_conf"][j]), float(res["ST"][j]), float(res["ST_conf"][j]))
        for j, k in enumerate(keys)
    )


def _missing(frame: Any, planned: int) -> str:
    """Why the store's rows are not the whole design (empty when they are)."""
    held = len(frame)
    if held < planned:
        return (
            f"the store holds {held} of {planned} planned runs; the Saltelli design needs every run "
            "(resume the sweep to finish it)"
        )
    counts = frame["status"].value_counts().to_dict()
    bad = held - counts.get("ok", 0)
    if bad:
        return (
            f"{counts.get('rejected', 0)} rejected and {counts.get('failed', 0)} failed of {planned} runs; the "
            "Saltelli design needs every run's outcome (narrow the factors so that every design is valid)"
        )
    return ""


def sensitivities(frame: Any, settings: dict[str, Any]) -> list[Sensitivity] | None:
    """The Sobol' indices of the fault indicator and of the peak retraction speed of a ``saltelli`` store.

    Parameters
    ----------
    frame : DataFrame
        The store's results, ordered by ``sample`` (:func:`dathc.sweep.store.read_checked`).
    settings : dict
        The store's resolved sweep (:func:`dathc.sweep.store.settings`): method, samples (the
        planned runs), seed, factors.

    Returns
    -------
    list of Sensitivity or None
        One per outcome (the fault, then the speed), each with its indices or the reason there are
        none; None for a sweep of another method (its runs are no Saltelli design).
    """
    if settings.get("method") != "saltelli":
        return None
    keys = list(settings.get("factors") or {})
    planned = int(settings.get("samples", 0))
    seed = int(settings.get("seed", 0))
    missing = _missing(frame, planned)
    if not missing and not np.array_equal(np.asarray(frame["sample"]), np.arange(planned)):
        missing = "the store's runs are not its plan's samples 0 to N - 1 in order (an edited store?)"
    out = []
    for column in (FAULT, SPEED):
        reason = missing
        if not reason and column == FAULT:
            unerected = int((~frame["erected"].fillna(False).astype(bool)).sum())
            if unerected:
                reason = (
                    f"{unerected} of {planned} runs did not erect the beam, and the fault is counted among "
                    "erected runs only (a longer t_end, or factors whose every design erects)"
                )
        if reason:
            out.append(Sensitivity(column, reason=reason))
            continue
        values = np.asarray(frame[column].fillna(False) if column == FAULT else frame[column], dtype=float)
        blank = int((~np.isfinite(values)).sum())
        if blank:
            out.append(Sensitivity(column, reason=f"{blank} of {planned} runs hold no value of {column}"))
            continue
        found = sobol_indices(values, keys, seed)
        if isinstance(found, str):
            out.append(Sensitivity(column, reason=found))
        else:
            out.append(Sensitivity(column, tuple(sorted(found, key=lambda i: -i.total))))
    return out
