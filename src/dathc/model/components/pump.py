"""Fixed-displacement pump with leakage (Eq. 10)."""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from dathc.errors import DesignError
from dathc.model.components._validate import require_positive


@dataclass(frozen=True)
class PumpParameters:
    """Pump and its outlet volume.

    Attributes
    ----------
    displacement : float
        Geometric displacement V [m^3/rev]. Table 1: 45 mL/r.
    speed : float
        Shaft speed n [rev/s]. Table 1: 1500 r/min.
    volumetric_efficiency : float
        eta_v at ``rated_pressure`` [-]. Assumed: 0.95, typical of a gear or axial-piston pump
        at its rated pressure; it sets the leakage coefficient c_p (Eq. 10).
    rated_pressure : float
        Pressure where ``volumetric_efficiency`` holds [Pa]. Assumed: 21e6, the relief setting; in a
        system file this default follows ``supply.p_k3`` unless given.
    V_p : float
        Outlet volume V_p between pump and check valve [m^3]. Assumed: 0.2e-3 (pump outlet
        port plus a short pipe).
    """

    displacement: float = 45e-6
    speed: float = 25.0
    volumetric_efficiency: float = 0.95
    rated_pressure: float = 21e6
    V_p: float = 0.2e-3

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
