"""The least-squares fit: ``scipy.optimize.least_squares`` on the measured channels, its Jacobian by
forward differences run in parallel on the one batch executor, and the fitted values' confidence
intervals and correlations (docs/fit.md).

Residuals. Channel c with samples y_ci at times t_i gives r_ci = (m_c(t_i; theta) - y_ci) / (s_c sqrt(N_c)),
where m_c is the model, s_c the channel's spread (the standard deviation of its measured values,
so that a channel in Pa and one in m count alike) and N_c its number of samples (so that a channel
sampled 10 times as often does not count 10 times as much). The parameters are fitted as
z_j = theta_j / scale_j, so that every unknown is of order one.

Uncertainty. With the noise of channel c estimated from its residuals at the solution,
sigma_c^2 = sum_i e_ci^2 / (N_c (1 - n/m)) (n parameters, m samples in all; e the raw residuals), the
covariance of the estimate is the sandwich (J'WJ)^-1 J'W S W J (J'WJ)^-1, with J the Jacobian of the
model in SI, W the fit's weights and S = diag(sigma_c^2): exact to first order for any weights. The
95 % intervals use Student's t with m - n degrees of freedom. Two parameters whose estimates
correlate above :data:`CORRELATION_LIMIT` (or a Jacobian of lower rank than n) cannot be told apart
by these measurements: said in :attr:`FitResult.warnings`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.batch.executor import run_pool
from dathc.errors import SimulationError
from dathc.fit.measured import Measured
from dathc.fit.problem import Channels, FitParameter, simulate_channels
from dathc.sweep.keys import Base

CORRELATION_LIMIT = 0.95
"""Above this |correlation| two fitted parameters are reported as not identifiable apart [-]."""
STEP = 1e-4
"""Forward-difference step, relative to each parameter's scale [-]: well above the solver's noise
(rtol 1e-8 by default) and small against the curvature."""


@dataclass(frozen=True)
class FitResult:
    """What a fit found.

    Attributes
    ----------
    parameters : tuple of FitParameter
        What was fitted (start values and bounds).
    values : ndarray
        The fitted values [SI].
    stderr : ndarray
        Their standard errors [SI].
    ci95 : ndarray
        Their 95 % confidence intervals [SI], shape (n, 2).
    correlation : ndarray
        The estimates' correlation matrix, shape (n, n).
    sigma : dict
        Each channel's noise estimated from the residuals [SI].
    rms : dict
        Each channel's root-mean-square residual [SI].
    cost : float
        Half the sum of the squared weighted residuals at the solution [-].
    runs : int
        Simulations the fit ran.
    message : str
        The optimiser's reason for stopping.
    warnings : tuple of str
        Identifiability and bound warnings, one line each.
    model : tuple of ndarray
        The fitted model at each channel's sample times [SI].
    """

    parameters: tuple[FitParameter, ...]
    values: NDArray[np.float64]
    stderr: NDArray[np.float64]
    ci95: NDArray[np.float64]
    correlation: NDArray[np.float64]
    sigma: dict[str, float]
    rms: dict[str, float]
    cost: float
    runs: int
    message: str
    warnings: tuple[str, ...] = ()
    model: tuple[NDArray[np.float64], ...] = field(default_factory=tuple)


class _Model:
    """The model's channels for a vector of scaled parameters, each vector simulated once."""

    def __init__(self, base: Base, params: tuple[FitParameter, ...], measured: Measured, t_end: float, workers: int):
        self.base, self.params, self.t_end, self.workers = base, params, t_end, workers
        self.targets = tuple(p.target for p in params)
        self.scale = np.array([p.scale for p in params])
        self.channels = Channels(tuple(c.name for c in measured.channels), tuple(c.t for c in measured.channels))
        self.cache: dict[tuple[float, ...], tuple[NDArray[np.float64], ...]] = {}
        self.runs = 0

    def many(self, zs: list[NDArray[np.float64]]) -> list[tuple[NDArray[np.float64], ...]]:
        """The channels for each scaled vector, the new ones simulated in parallel."""
        keys = [tuple(float(v) for v in z) for z in zs]
        todo = list(dict.fromkeys(k for k in keys if k not in self.cache))
        got: dict[int, Any] = {}

        def done(i: int, get: Callable[[], Any]) -> None:
            got[i] = get()

        tasks = [(self.base, self.targets, tuple(np.array(k) * self.scale), self.channels, self.t_end) for k in todo]
        run_pool(simulate_channels, tasks, self.workers, done)
        self.runs += len(todo)
        for i, k in enumerate(todo):
            self.cache[k] = got[i]
        return [self.cache[k] for k in keys]


def fit(
    base: Base,
    params: tuple[FitParameter, ...],
    measured: Measured,
    t_end: float,
    *,
    workers: int = 1,
    max_runs: int = 400,
) -> FitResult:
    """Fit ``params`` to ``measured`` (module docstring).

    Parameters
    ----------
    base : Base
        The system as read from its file.
    params : tuple of FitParameter
        What to fit, with bounds.
    measured : Measured
        The measurements [SI].
    t_end : float
        Simulated time [s] (at least the last sample).
    workers : int
        Processes for the Jacobian's runs (one run per parameter, in parallel).
    max_runs : int
        Give up after about this many simulations.

    Raises
    ------
    SimulationError
        When the model cannot be simulated at the start values, or the fit is given up.
    """
    from scipy.optimize import least_squares
    from scipy.stats import t as student_t

    model = _Model(base, params, measured, t_end, workers)
    y = [c.y for c in measured.channels]
    spread = np.array(
        [max(float(np.std(c.y)), 1e-12 * max(1.0, float(np.max(np.abs(c.y))))) for c in measured.channels]
    )
    wrow = np.concatenate(
        [np.full(c.y.size, 1.0 / (s * np.sqrt(c.y.size))) for c, s in zip(measured.channels, spread, strict=True)]
    )
    z0 = np.array([p.start for p in params]) / model.scale
    lo = np.array([p.low for p in params]) / model.scale
    hi = np.array([p.high for p in params]) / model.scale

    def flat(sim: tuple[NDArray[np.float64], ...]) -> NDArray[np.float64]:
        return np.concatenate([s - m for s, m in zip(sim, y, strict=True)])

    def fun(z: NDArray[np.float64]) -> NDArray[np.float64]:
        return flat(model.many([z])[0]) * wrow

    def jac(z: NDArray[np.float64]) -> NDArray[np.float64]:
        steps = [_step(z, j, lo, hi) for j in range(z.size)]
        sims = model.many([z] + [z + h * np.eye(z.size)[j] for j, h in enumerate(steps)])
        f0 = flat(sims[0])
        cols = [(flat(s) - f0) / h for s, h in zip(sims[1:], steps, strict=True)]
        return np.column_stack(cols) * wrow[:, None]

    try:
        fun(z0)
    except Exception as exc:
        raise SimulationError(
            f"fit: the model cannot be simulated at the system file's values ({_line(exc)})"
        ) from None
    max_nfev = max(3, max_runs // (z0.size + 1))
    try:
        sol = least_squares(fun, z0, jac=jac, bounds=(lo, hi), method="trf", x_scale=1.0, max_nfev=max_nfev)
    except Exception as exc:
        raise SimulationError(f"fit: a guess could not be simulated ({_line(exc)}); narrow the bounds") from None
    return _result(model, params, measured, sol, wrow, student_t)


def _step(z: NDArray[np.float64], j: int, lo: NDArray[np.float64], hi: NDArray[np.float64]) -> float:
    """A forward step for parameter j that stays inside its bounds (backwards at the upper one)."""
    h = STEP * max(1.0, abs(float(z[j])))
    return -h if z[j] + h > hi[j] else h


def _line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _result(
    model: _Model, params: tuple[FitParameter, ...], measured: Measured, sol: Any, wrow: Any, student_t: Any
) -> FitResult:
    z = np.asarray(sol.x, dtype=float)
    sim = model.many([z])[0]
    jw = np.asarray(sol.jac, dtype=float)  # d(weighted residual)/dz
    j_si = jw / wrow[:, None] / model.scale[None, :]  # d(model)/d(theta) [SI]
    n, m = z.size, int(wrow.size)
    dof = max(m - n, 1)
    sigma, rms, srow = {}, {}, []
    for c, s in zip(measured.channels, sim, strict=True):
        e = s - c.y
        var = float(np.sum(e**2)) / max(c.y.size * (1.0 - n / m), 1.0)
        sigma[c.name], rms[c.name] = float(np.sqrt(var)), float(np.sqrt(np.mean(e**2)))
        srow.append(np.full(c.y.size, var))
    w2 = wrow**2
    a = j_si.T @ (w2[:, None] * j_si)
    warnings: list[str] = []
    rank = int(np.linalg.matrix_rank(a))
    if rank < n:
        warnings.append(
            f"{', '.join(p.key for p in params)} cannot be told apart by these measurements (the model's "
            f"sensitivities have rank {rank} of {n}): fit fewer of them, or measure a channel that separates them"
        )
        cov = np.full((n, n), np.nan)
    else:
        ainv = np.linalg.inv(a)
        meat = j_si.T @ ((w2**2 * np.concatenate(srow))[:, None] * j_si)
        cov = ainv @ meat @ ainv
    sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd, sd)
    tq = float(student_t.ppf(0.975, dof))
    values = z * model.scale
    ci = np.column_stack([values - tq * sd, values + tq * sd])
    for i in range(n):
        for k in range(i + 1, n):
            if np.isfinite(corr[i, k]) and abs(corr[i, k]) > CORRELATION_LIMIT:
                warnings.append(
                    f"{params[i].key} and {params[k].key} cannot be told apart by these measurements "
                    f"(correlation {corr[i, k]:+.3f}): fix one of them, or measure a channel that separates them"
                )
        if np.isclose(values[i], params[i].low, rtol=1e-6) or np.isclose(values[i], params[i].high, rtol=1e-6):
            warnings.append(f"{params[i].key} ended on a bound; its interval is not to be trusted: widen the bounds")
    return FitResult(
        parameters=params,
        values=values,
        stderr=sd,
        ci95=ci,
        correlation=corr,
        sigma=sigma,
        rms=rms,
        cost=float(sol.cost),
        runs=model.runs,
        message=str(sol.message),
        warnings=tuple(warnings),
        model=sim,
    )
