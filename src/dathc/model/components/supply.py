"""Pump check valve (Eq. 11) and pressure-relief valve (Eq. 12)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from numba import njit

from dathc.errors import DesignError
from dathc.model.components._param import Derivation, documented, param
from dathc.model.components._ranges import GRADIENT, SETTING, VOLUME, MPa
from dathc.model.components._validate import require_positive

_LPM = 1e-3 / 60.0


def pump_flow(values: Mapping[str, float]) -> float:
    """The pump's geometric flow ``displacement x speed`` [m^3/s] from a system file's values."""
    return values["pump.displacement"] * values["pump.speed"]


def check_gradient(values: Mapping[str, float]) -> float:
    """The derived ``supply.k_c4`` [m^3/(s Pa)] of a system file: full pump flow 0.5 MPa above cracking."""
    return pump_flow(values) / 0.5e6


def relief_gradient(values: Mapping[str, float]) -> float:
    """The derived ``supply.k_r3`` [m^3/(s Pa)] of a system file: full pump flow 1 MPa above cracking."""
    return pump_flow(values) / 1.0e6


_FROM_PUMP = ("pump.displacement", "pump.speed")
"""The keys the supply's gradients follow."""


@documented
@dataclass(frozen=True)
class SupplyParameters:
    """Check valve after the pump, relief valve and supply volume; every field declared once (:func:`param`)."""

    p_k4: float = param(
        0.05e6, unit="Pa", display="MPa", low=0.0, high=10 * MPa, bounds="(]", packed=True,
        meaning="check-valve cracking pressure p_k4, below p_k3", source="assumed",
        doc="Check-valve cracking pressure p_k4 [Pa]. Assumed: 0.05e6, a light spring. Must be below ``p_k3``: "
        "the check valve cracks before the relief valve opens.",
    )  # fmt: skip
    k_c4: float = param(
        67.5 * _LPM / 0.5e6, unit="m^3/s/Pa", display="L/min/MPa", low=GRADIENT[0], high=GRADIENT[1], bounds="(]",
        packed=True, stiff=1,
        meaning="check-valve flow-pressure gradient k_c4", source="assumed: pump flow per 0.5 MPa",
        doc="Check-valve flow-pressure gradient k_c4 [m^3/(s Pa)]. Assumed: 67.5 L/min per 0.5 MPa, full pump "
        "flow at 0.5 MPa above cracking. In a system file this default follows the pump: ``pump flow / 0.5 MPa`` "
        "(displacement x speed), unless given.",
        derived=Derivation(_FROM_PUMP, "= pump flow / 0.5 MPa", check_gradient),
    )  # fmt: skip
    p_k3: float = param(
        21e6, unit="Pa", display="MPa", low=SETTING[0], high=SETTING[1], packed=True,
        meaning="relief valve cracking pressure p_k3", source="Table 1",
        doc="Relief cracking pressure p_k3 [Pa]. Table 1: 21 MPa.",
    )  # fmt: skip
    k_r3: float = param(
        67.5 * _LPM / 1.0e6, unit="m^3/s/Pa", display="L/min/MPa", low=GRADIENT[0], high=GRADIENT[1], bounds="(]",
        packed=True, stiff=1,
        meaning="relief flow-pressure gradient k_r3", source="assumed: pump flow per 1 MPa",
        doc="Relief flow-pressure gradient k_r3 [m^3/(s Pa)]. Assumed: 67.5 L/min per 1 MPa, an override of "
        "1 MPa at full pump flow (direct-acting relief valve). In a system file this default follows the pump: "
        "``pump flow / 1 MPa``, unless given.",
        derived=Derivation(_FROM_PUMP, "= pump flow / 1 MPa", relief_gradient),
    )  # fmt: skip
    V_r: float = param(
        0.5e-3, unit="m^3", display="L", low=VOLUME[0], high=VOLUME[1], packed=True, stiff=-1,
        meaning="supply volume between check valve, relief valve and PDCV", source="assumed",
        doc="Supply volume V_r between check valve, relief valve and PDCV [m^3]. Assumed: 0.5e-3.",
    )  # fmt: skip

    def __post_init__(self) -> None:
        require_positive(self, "supply")
        if not self.p_k4 < self.p_k3:
            raise DesignError(
                f"supply.p_k4 = {self.p_k4 / 1e6:g} MPa must be below supply.p_k3 = {self.p_k3 / 1e6:g} MPa "
                "(the check valve must crack before the relief valve opens)"
            )


@njit(cache=True, error_model="numpy")
def check_valve_flow(p_pump: float, p_s: float, p_k4: float, k_c4: float) -> float:
    """Eq. 11: ``q = k_c4 (p_p - p_s - p_k4)`` when positive, else 0 [m^3/s]."""
    dp = p_pump - p_s - p_k4
    return k_c4 * dp if dp > 0.0 else 0.0


@njit(cache=True, error_model="numpy")
def relief_flow(p_s: float, p_tank: float, p_k3: float, k_r3: float) -> float:
    """Eq. 12: ``q_r = k_r3 (p_s - p_o - p_k3)`` when positive, else 0 [m^3/s].

    The compressibility term of Eq. 12 is the supply node's pressure build-up.
    """
    dp = p_s - p_tank - p_k3
    return k_r3 * dp if dp > 0.0 else 0.0
