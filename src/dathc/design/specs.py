"""The keys of a requirements file that a system file does not have: kind, unit, range [SI], example.

:data:`SPECS` are the keys of every requirements file (listed in ``docs/parameters.md``);
:data:`STAGE_SPECS` the keys that only a cylinder of three or more stages reads (``stages = 3``,
``docs/design.md``). Every value is read by :func:`dathc.units.read_value`.
"""

from __future__ import annotations

from dathc.units import Spec

MPa = 1e6
_LPM = 1e-3 / 60.0
_P = "[mass] / [length] / [time] ** 2"

SPECS: dict[str, Spec] = {
    # the keys of a requirements file that a system file does not have; range [SI] and example
    "force.max_pressure": Spec(
        "a pressure",
        _P,
        "MPa",
        "Pa",
        "relief-valve setting p_k3, the largest cylinder pressure [Pa]; up to 1000 bar",
        0.1 * MPa,
        100 * MPa,
        example=21e6,
    ),
    "force.efficiency": Spec(
        "a plain number",
        "",
        "",
        "",
        "cylinder force efficiency (seal friction) [-]",
        0.0,
        1.0,
        "(]",
        percent=True,
        example=1.0,
    ),
    "times.erect_max": Spec(
        "a time", "[time]", "s", "s", "required time to erect from 0 to phi_max [s]", 0.0, 1e5, "(]", example=60.0
    ),
    "times.lower_max": Spec(
        "a time", "[time]", "s", "s", "required time to lower from phi_max to 0 [s]", 0.0, 1e5, "(]", example=40.0
    ),
    "times.lowering_flow": Spec(
        "a flow",
        "[length] ** 3 / [time]",
        "L/min",
        "m^3/s",
        "commanded rod-side flow while lowering [m^3/s]; default: the pump flow",
        0.0,
        10000 * _LPM,
        "(]",
        example=30 * _LPM,
    ),
    "material.yield_strength": Spec(
        "a pressure",
        _P,
        "MPa",
        "Pa",
        "yield strength of barrel, tube and rod steel [Pa]; above any steel made",
        1 * MPa,
        10000 * MPa,
        example=355e6,
    ),
    "material.elastic_modulus": Spec(
        "a pressure",
        _P,
        "GPa",
        "Pa",
        "elastic modulus of the steel [Pa]; polymers to carbides",
        1e9,
        1000e9,
        example=206e9,
    ),
    "material.density": Spec(
        "a density",
        "[mass] / [length] ** 3",
        "kg/m^3",
        "kg/m^3",
        "density of the steel [kg/m^3]; foams to tungsten",
        100.0,
        30000.0,
        example=7850.0,
    ),
    "walls.safety_factor": Spec("a plain number", "", "", "", "safety factor [-], at least 1", 1.0, 100.0, example=1.5),
    "walls.barrel_min": Spec(
        "a length", "[length]", "mm", "m", "minimum barrel wall [m]", 0.0, 1.0, "(]", example=8e-3
    ),
    "walls.tube_min": Spec(
        "a length", "[length]", "mm", "m", "minimum stage-1 tube wall (d2 - d3)/2 [m]", 0.0, 1.0, "(]", example=5e-3
    ),
    "walls.barrel_step": Spec(
        "a length", "[length]", "mm", "m", "the barrel wall is a multiple of this [m]", 0.0, 0.1, "(]", example=0.5e-3
    ),
    "walls.barrel_outer_max": Spec(
        "a length",
        "[length]",
        "mm",
        "m",
        "largest barrel outer diameter [m]; optional; the largest bore is 5 m",
        0.0,
        5.0,
        "(]",
        example=0.28,
    ),
    "buckling.safety_factor": Spec(
        "a plain number", "", "", "", "safety factor [-], at least 1", 1.0, 100.0, example=3.0
    ),
    "buckling.rod_extra": Spec(
        "a length",
        "[length]",
        "mm",
        "m",
        "length of rod 2 outside stage 1 when retracted [m]; as the strokes, 50 m",
        0.0,
        50.0,
        example=0.0,
    ),
    "constraint.lambda_max": Spec(
        "a plain number",
        "",
        "",
        "",
        "bound of the constraint lambda < lambda_max [-]; Eq. 8 is -1",
        None,
        -1.0,
        example=-1.0,
    ),
    "constraint.annulus_margin_min": Spec(
        "an area", "[length] ** 2", "cm^2", "m^2", "least margin S4 - S2 [m^2]", 0.0, 1.0, example=0.0
    ),
}
"""Requirement keys not shared with system files: kind, display unit, range [SI] and example."""

STAGES_DEFAULT = 2
"""Stages of the cylinder when a requirements file names none: the paper's two."""

STAGE_SPECS: dict[str, Spec] = {
    # the [stroke] keys of a cylinder of three or more stages (stages = 2 reads x1max and x12max)
    "stroke.strokes": Spec(
        "a length",
        "[length]",
        "mm",
        "m",
        "stroke of each stage in the part outside it, outer to inner [m]; as the system file's strokes, 50 m",
        0.0,
        50.0,
        "(]",
        example=0.65,
    ),
    "stroke.total": Spec(
        "a length",
        "[length]",
        "mm",
        "m",
        "total stroke, split equally over the stages [m]; 50 m a stage, six stages",
        0.0,
        300.0,
        "(]",
        example=1.95,
    ),
    "stroke.dead_length": Spec(
        "a length",
        "[length]",
        "mm",
        "m",
        "closed length that is not stroke: base, eyes, pistons, glands, guide overlap [m]; as a stroke, 50 m",
        0.0,
        50.0,
        example=0.25,
    ),
}
"""The ``[stroke]`` keys of a cylinder of N >= 3 stages: kind, display unit, range [SI] and example."""
