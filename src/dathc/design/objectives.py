"""The design search's objectives, declared where the command line can read them without loading the
design package's numerics (numba, pint): objective name -> column of the screen's table."""

from __future__ import annotations

OBJECTIVES = {"mass": "mass", "outer_diameter": "barrel_outer", "erect_time": "t_erect"}
"""Objective name -> table column [kg, m, s]; smaller is better."""
