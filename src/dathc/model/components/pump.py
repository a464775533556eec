"""Fixed-displacement pump with leakage (Eq. 10)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from numba import njit

from dathc.errors import DesignError
from dathc.model.components._param import Derivation, documented, param
from dathc.model.components._ranges import SETTING, VOLUME
from dathc.model.components._validate import require_positive


def relief_setting(values: Mapping[str, float]) -> float:
    """The derived ``pump.rated_pressure`` [Pa] of a system file: the relief setting ``supply.p_k3``."""
    return values["supply.p_k3"]


@documented
@dataclass(frozen=True)
class PumpParameters:
    """Pump and its outlet volume; every field declared once (:func:`param`)."""

    displacement: float = param(
        45e-6, unit="m^3/rev", display="mL", low=1e-7, high=1e-2,
        meaning="geometric displacement V per rev", source="Table 1",
        doc="Geometric displacement V [m^3/rev]. Table 1: 45 mL/r.",
    )  # fmt: skip
    speed: float = param(
        25.0, unit="rev/s", display="rpm", low=1 / 60, high=20000 / 60,
        meaning="shaft speed n", source="Table 1",
        doc="Shaft speed n [rev/s]. Table 1: 1500 r/min.",
    )  # fmt: skip
    volumetric_efficiency: float = param(
        0.95, unit="", display="", low=0.0, high=1.0, bounds="(]", percent=True,
        meaning="eta_v at rated_pressure [-]", source="assumed",
        doc="eta_v at ``rated_pressure`` [-]. Assumed: 0.95, typical of a gear or axial-piston pump at its rated "
        "pressure; it sets the leakage coefficient c_p (Eq. 10).",
    )  # fmt: skip
    rated_pressure: float = param(
        21e6, unit="Pa", display="MPa", low=SETTING[0], high=SETTING[1],
        meaning="pressure where volumetric_efficiency holds", source="assumed: the relief setting",
        doc="Pressure where ``volumetric_efficiency`` holds [Pa]. Assumed: 21e6, the relief setting; in a system "
        "file this default follows ``supply.p_k3`` unless given.",
        derived=Derivation(("supply.p_k3",), "= supply.p_k3", relief_setting),
    )  # fmt: skip
    V_p: float = param(
        0.2e-3, unit="m^3", display="L", low=VOLUME[0], high=VOLUME[1], packed=True, stiff=-1,
        meaning="outlet volume between pump and check valve", source="assumed",
        doc="Outlet volume V_p between pump and check valve [m^3]. Assumed: 0.2e-3 (pump outlet port plus a "
        "short pipe).",
    )  # fmt: skip

    def __post_init__(self) -> None:
        require_positive(self, "pump")
        if not self.volumetric_efficiency <= 1.0:
            raise DesignError(f"pump.volumetric_efficiency = {self.volumetric_efficiency:g} must not exceed 1")

    @property
    def geometric_flow(self) -> float:
        """``V n`` [m^3/s]."""
        return self.displacement * self.speed

    @property
    def c_p(self) -> float:
        """Leakage coefficient c_p [m^3/(s Pa)]: ``(1 - eta_v) V n / p_rated``."""
        return (1.0 - self.volumetric_efficiency) * self.geometric_flow / self.rated_pressure


@njit(cache=True, error_model="numpy")
def delivered_flow(geometric_flow: float, c_p: float, p_pump: float, p_tank: float) -> float:
    """Pump flow after leakage ``V n - c_p (p_p - p_o)`` [m^3/s] (Eq. 10 without compressibility).

    The compressibility term ``V_p/beta dp_p/dt`` of Eq. 10 is the outlet node's pressure build-up,
    integrated by the system.
    """
    return geometric_flow - c_p * (p_pump - p_tank)
