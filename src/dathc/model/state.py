"""Named slots of the state vector: code reads ``y[P1]``, never ``y[9]``."""

from __future__ import annotations

X1 = 0  # stage-1 displacement from the barrel [m]
V1 = 1  # stage-1 velocity [m/s]
X2 = 2  # stage-2 displacement from the barrel (cylinder stroke) [m]
V2 = 3  # stage-2 velocity [m/s]
P_PUMP = 4  # pump outlet pressure p_p [Pa]
P_S = 5  # supply pressure p_s between check valve and PDCV [Pa]
P_A = 6  # PDCV port A pressure [Pa]
P_B = 7  # PDCV port B pressure [Pa]
P1 = 8  # cap-side pressure, chambers 1 and 3 [Pa]
P2 = 9  # rod-side pressure, chambers 2 and 4 [Pa]
XS = 10  # PDCV spool position, fraction of full opening [-]
CHI1 = 11  # left counterbalance valve main-stage opening [-]
CHI2 = 12  # right counterbalance valve main-stage opening [-]
N_STATES = 13

NAMES = ("x1", "v1", "x2", "v2", "p_pump", "p_supply", "p_A", "p_B", "p1", "p2", "x_spool", "chi1", "chi2")

SCALE = (1e-3, 1e-3, 1e-3, 1e-3, 1e5, 1e5, 1e5, 1e5, 1e5, 1e5, 1e-3, 1e-3, 1e-3)
"""Typical magnitudes, for absolute tolerances and finite-difference steps."""
