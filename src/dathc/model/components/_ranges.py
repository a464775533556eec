"""Physical ranges [SI] shared by several parameter declarations (:func:`~dathc.model.components._param.param`).

Each range is a physical one, chosen generously so that an extreme but real rig passes (a 700 bar
relief, a 50 m boom, a 10 L/rev pump) while nonsense (a tank at 1000 MPa, a 220 parsec bore, a
cavitation pressure above atmospheric) is refused with the range in the message.
"""

from __future__ import annotations

MPa = 1e6
"""One megapascal [Pa]."""
LPM = 1e-3 / 60.0
"""One litre per minute [m^3/s]."""

VOLUME = (1e-6, 1.0)
"""1 mL .. 1 m^3: a port .. a long hose run [m^3]."""
GRADIENT = (0.0, 1e6 * LPM / MPa)
"""(0, 10^6 L/min/MPa] [m^3/(s Pa)]."""
TRANSITION = (0.0, 1 * MPa)
"""(0, 1 MPa]: regularisation of the orifice root [Pa]."""
SETTING = (0.1 * MPa, 100 * MPa)
"""Valve settings 0.1 .. 100 MPa (1000 bar) [Pa]."""
RATING_DP = (0.01 * MPa, 35 * MPa)
"""Rated pressure drop of a valve edge [Pa]."""
RATED_FLOW = (0.01 * LPM, 10000 * LPM)
"""Rated flow of a valve [m^3/s]."""
COORD = (-100.0, 100.0)
"""Beam coordinates within 100 m of the hinge [m]."""
STROKE = (0.0, 50.0)
"""(0, 50 m] [m]."""
