"""The Python API: a rig from its system file, one value changed by its key, simulated, checked and assessed.

Everything here is a thin entry to the engines the commands use (the system file's reader
:mod:`dathc.io.config`, the simulation :func:`dathc.simulation.run.simulate`, the N-stage check
:func:`dathc.model.nstage.check_stages`, the assessment :mod:`dathc.assess`, the design screen
:mod:`dathc.design`, the sweep engine :mod:`dathc.sweep`), with the values of a system file.

Values: one rule, the system file's
-----------------------------------
Every value given to this API is read as a system file reads it (:func:`dathc.units.read_value`):
a string with its unit, ``"110 mm"``, ``"21 MPa"``, ``"65 s"``. A bare number -- ``220`` or
``"220"`` -- is refused for any quantity with a dimension, with the system file's one-line message
(``d1: give a unit, for example "220 mm"``); only dimensionless values (``solver.rtol``,
``counterbalance.kappa``, ``fluid.eps``) take bare numbers. So ``check(220, 180, 140, 125)`` is
refused rather than read as metres (or guessed as millimetres), and no value can be off by a factor
of 1000 without a unit on the page. (The command line is text typed at a prompt: there, and on the
web page's diameter fields, a bare diameter is millimetres, as their help says.) Below this API the
library is SI throughout: :func:`dathc.simulation.run.simulate` and the parameter classes take SI
numbers.

``dathc.System``, ``dathc.simulate`` and ``dathc.check`` are this module's; ``dathc.assess``,
``dathc.design`` and ``dathc.sweep`` are the packages of those engines, and calling one calls the
entry here of the same name (``dathc.assess("rig.toml")`` is :func:`assess`).
"""

from __future__ import annotations

from dathc.api.entries import Designs, assess, check, design, simulate, sweep
from dathc.api.system import System

__all__ = ["Designs", "System", "assess", "check", "design", "simulate", "sweep"]
