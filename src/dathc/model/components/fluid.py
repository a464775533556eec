"""Hydraulic fluid: bulk modulus with an aerated/cavitating low-pressure range.

The pressure-build-up equation ``dp/dt = beta_eff(p) / V (q_in - dV/dt)`` is used by every
volume node (Eqs. 10, 12, 20, 21, 23). Near and below zero gauge pressure entrained air and
cavitation make oil very compliant; ``beta_eff`` falls smoothly from ``beta`` at
``p_low + dp_low`` to ``eps beta`` at ``p_low``. Below ``p_low`` the node holds a cavity of
released gas and vapour, whose isothermal bulk modulus is its absolute pressure: ``beta_eff``
falls in proportion to the absolute pressure and is zero at absolute vacuum. So
``dp/dt`` vanishes there and no node can be driven below vacuum, however fast its volume grows
(the vapour pressure of mineral oil, well under 1 kPa at working temperatures, is taken as zero).

Before dathc 0.2 ``beta_eff`` stayed at ``eps beta`` below ``p_low``; a fast-growing chamber was
then driven below absolute zero (13 of the paper's 48 runs, down to -0.199 MPa gauge).
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from dathc.errors import DesignError
from dathc.model.components._param import documented, param
from dathc.model.components._ranges import MPa
from dathc.model.components._validate import require_finite, require_positive

ATMOSPHERE = 101325.0
"""Standard atmospheric pressure [Pa]: absolute vacuum is -ATMOSPHERE gauge."""


@documented
@dataclass(frozen=True)
class FluidParameters:
    """Hydraulic oil; every field declared once (:func:`param`)."""

    beta: float = param(
        1.2e9, unit="Pa", display="GPa", low=10 * MPa, high=10e9, stiff=1,
        meaning="effective bulk modulus beta", source="assumed: mineral oil with a little air",
        doc="Effective bulk modulus beta [Pa]. Assumed: 1.2e9, mineral oil (~1.5e9) with a little entrained air; "
        "hose compliance ignored as the paper's assumption (b) states.",
        packed=True,
    )  # fmt: skip
    p_tank: float = param(
        0.0, unit="Pa", display="MPa", low=-0.1 * MPa, high=1 * MPa, note="(gauge)", packed=True,
        meaning="tank pressure p_o (gauge)", source="assumed",
        doc="Tank pressure p_o [Pa]. Assumed: 0 (gauge).",
    )  # fmt: skip
    p_low: float = param(
        -0.09e6, unit="Pa", display="MPa", low=-0.101325 * MPa, high=0.0, bounds="()", packed=True,
        note="(gauge: below atmospheric, above absolute vacuum)",
        meaning="gauge pressure where the oil is fully cavitated", source="assumed",
        doc="Gauge pressure where the fluid is fully cavitated [Pa]. Assumed: -0.09e6 (near vacuum).",
    )  # fmt: skip
    dp_low: float = param(
        1.0e6, unit="Pa", display="MPa", low=0.0, high=10 * MPa, bounds="(]", packed=True, stiff=-1,
        meaning="range over which beta_eff rises back to beta", source="assumed",
        doc="Width of the low-pressure range where beta_eff rises to beta [Pa]. Assumed: 1e6, the range over "
        "which entrained air is compressed back into solution.",
    )  # fmt: skip
    eps: float = param(
        1e-3, unit="", display="", low=0.0, high=1.0, bounds="(]", packed=True, stiff=-1,
        meaning="beta_eff / beta when cavitated [-]", source="assumed",
        doc="beta_eff / beta in the cavitated state [-]. Assumed: 1e-3.",
    )  # fmt: skip

    rated_pressure: float = param(
        34.5e6, unit="Pa", display="MPa", low=0.1 * MPa, high=1000 * MPa, note="(gauge)",
        meaning="rated pressure of the lines (hoses)",
        source="assumed: 34.5 MPa, the high-pressure hoses of the paper's model assumption (b)",
        doc="Rated pressure of the lines (the high-pressure hoses) [Pa]. Assumed: 34.5 MPa, the hoses of the "
        "paper's assumption (b) of its model (at 21 MPa their deformation is neglected in beta). Above it the "
        "model no longer describes the rig (a hose or seal would fail first): a run's peak above it is "
        "reported as beyond the model's validity, not as a pressure to believe.",
    )  # fmt: skip

    def __post_init__(self) -> None:
        require_finite(self, "fluid")
        require_positive(self, "fluid", ("beta", "dp_low", "eps"))
        if not self.eps <= 1.0:
            raise DesignError(f"fluid.eps = {self.eps:g} must not exceed 1 (beta_eff falls to eps beta near vacuum)")
        if not -ATMOSPHERE < self.p_low < 0.0:
            raise DesignError(
                f"fluid.p_low = {self.p_low:g} Pa must lie between absolute vacuum (-{ATMOSPHERE:g} Pa gauge) and 0"
            )


@njit(cache=True, error_model="numpy")
def effective_bulk_modulus(p: float, beta: float, p_low: float, dp_low: float, eps: float) -> float:
    """``beta_eff(p) = beta (eps + (1 - eps) s(x))``, ``x = (p - p_low)/dp_low`` [Pa], above ``p_low``.

    ``s`` is the cubic smoothstep ``3x^2 - 2x^3`` clipped to [0, 1], so ``beta_eff`` is C1 there.
    Below ``p_low``: ``eps beta (p + p_atm) / (p_low + p_atm)``, proportional to the absolute
    pressure (a gas-filled cavity), continuous at ``p_low`` and zero at and below absolute vacuum.
    """
    x = (p - p_low) / dp_low
    if x >= 1.0:
        return beta
    if x <= 0.0:
        a = (p + ATMOSPHERE) / (p_low + ATMOSPHERE)
        return eps * beta * a if a > 0.0 else 0.0
    return beta * (eps + (1.0 - eps) * x * x * (3.0 - 2.0 * x))
