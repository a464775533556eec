"""The levels of ``dathc assess`` and their meanings, declared once (no imports: ``dathc --help`` reads
them without loading the model). The rules are :func:`dathc.assess.verdict.level_of`'s."""

from __future__ import annotations

LEVELS = (
    "safe by design",
    "safe for this rig",
    "not confirmed",
    "at risk",
    "runs away",
    "does not erect",
    "cannot judge",
)
SAFE_LEVELS = LEVELS[:2]
"""The levels a command answers with exit status 0; every other level is a finding (exit 1)."""

MEANING: dict[str, str] = {
    "runs away": "the nominal simulation shows an overspeed descent",
    "at risk": "the Monte Carlo finds runs that run away, or the constraint fails and the envelope finds "
    "a seat that can open during the retraction",
    "cannot judge": "the nominal simulation failed its own plausibility checks: it is outside its validity",
    "does not erect": "the nominal run never reached the upright stop (stalled, relief-limited or too slow): "
    "the rig does not do its job and its descent was not tested",
    "safe by design": "the constraint holds (lambda < -1; C1 < ... < CN for N stages) and the nominal run confirms it",
    "safe for this rig": "the constraint fails, the envelope's margin is positive over the whole retraction, "
    "the nominal run confirms it and the Monte Carlo's 95 % upper bound is below the threshold",
    "not confirmed": "as safe for this rig, but with no Monte Carlo (nominal only) or one too small to bring "
    "its 95 % upper bound below the threshold",
}
"""Each level in one line: the CLI's help, docs/assess.md and the web page show these words."""

DEFAULT_THRESHOLD = 0.05
"""Largest 95 % upper bound of the runaway probability that counts as safe for this rig [-]."""
