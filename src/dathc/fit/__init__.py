"""``dathc fit``: calibrate a system file's parameters against measurements from the rig.

:func:`fit_files` reads a system file and a measurement file (:mod:`dathc.fit.measured`), fits the
named parameters by least squares (:mod:`dathc.fit.solve`) and :func:`write_outputs` writes the fit's
folder (``fit.json``: values, intervals, correlations, noise; ``residuals.png``) and the fitted
system file beside the input, never over it. The method is described in docs/fit.md.
"""

from __future__ import annotations

from dathc.fit.measured import Channel, Measured, measurable, read_measured
from dathc.fit.output import fitted_name, result_json, write_outputs
from dathc.fit.problem import FitParameter, parse_parameters
from dathc.fit.run import fit_files, load_base
from dathc.fit.solve import CORRELATION_LIMIT, FitResult, fit

__all__ = [
    "CORRELATION_LIMIT",
    "Channel",
    "FitParameter",
    "FitResult",
    "Measured",
    "fit",
    "fit_files",
    "fitted_name",
    "load_base",
    "measurable",
    "parse_parameters",
    "read_measured",
    "result_json",
    "write_outputs",
]
