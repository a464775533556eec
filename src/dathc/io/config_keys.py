"""The keys of a system file: for every component table, each field's kind, display unit, range and doc.

Used by :mod:`dathc.io.config` to read and write system files, by :mod:`dathc.report.paramdoc` for the
parameter table and by the requirements file for the keys they share; kept apart so the schema
reads as one table.

Both load-holding valves are of one kind, chosen by ``[load_holding] valve``
(:data:`LOAD_HOLDING_KEYS`, the kinds :data:`VALVES`); each kind has its own table of the same name
(``[counterbalance]``, the paper's valve and the default, or ``[pilot_check]``).

The cylinder's stage tuples also have list keys (:data:`STAGE_LISTS`: ``diameters``, ``strokes``, ...),
whose every element takes the spec of the two-stage key it generalises (``d1``, ``x1max``, ...).

Each range is a physical one, chosen generously so that an extreme but real rig passes (a 700 bar
relief, a 50 m boom, a 10 L/rev pump) while nonsense (a tank at 1000 MPa, a 220 parsec bore, a
cavitation pressure above atmospheric) is refused with the range in the message.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import MISSING, dataclass, fields, replace

from dathc.model.components.beam import BeamParameters, moment_of_inertia
from dathc.model.components.counterbalance import CounterbalanceParameters
from dathc.model.components.cylinder import TWO_STAGE_KEYS, CylinderParameters
from dathc.model.components.directional_valve import DirectionalValveParameters
from dathc.model.components.fluid import FluidParameters
from dathc.model.components.load_holding import KINDS
from dathc.model.components.pilot_check import PilotCheckParameters
from dathc.model.components.pump import PumpParameters
from dathc.model.components.supply import SupplyParameters
from dathc.model.constraint import DIAMETER_MAX, DIAMETER_MIN
from dathc.model.nstage import STAGES_MAX, STAGES_MIN
from dathc.units import Spec, format_value

__all__ = [
    "DERIVED",
    "EXAMPLE_CASE",
    "EXAMPLE_LOAD",
    "LOAD_HOLDING_DEFAULT",
    "LOAD_HOLDING_KEYS",
    "SECTIONS",
    "SOLVER_KEYS",
    "STAGE_LISTS",
    "TOP_KEYS",
    "VALVES",
    "Derivation",
    "Spec",
    "StageList",
    "nstage_cylinder_keys",
]

EXAMPLE_CASE = 8
"""Table 3 case of the default cylinder and of the example file."""
EXAMPLE_LOAD = "F1"
"""Table 4 load of the default beam and of the example file."""

MPa = 1e6
_LPM = 1e-3 / 60.0
_LPM_MPA = _LPM / 1e6

# kind, pint dimensionality, display unit, SI unit
_P = ("a pressure", "[mass] / [length] / [time] ** 2", "MPa", "Pa")
_L = ("a length", "[length]", "mm", "m")
_V = ("a volume", "[length] ** 3", "L", "m^3")
_Q = ("a flow", "[length] ** 3 / [time]", "L/min", "m^3/s")
_K = ("a flow-pressure gradient", "[length] ** 4 * [time] / [mass]", "L/min/MPa", "m^3/s/Pa")
_T = ("a time", "[time]", "s", "s")
_N = ("a plain number", "", "", "")
_F = ("a force", "[length] * [mass] / [time] ** 2", "N", "N")
_M = ("a mass", "[mass]", "kg", "kg")
_C = ("a damping coefficient", "[mass] / [time]", "N*s/m", "N*s/m")
_S = ("a stiffness", "[mass] / [time] ** 2", "N/m", "N/m")
_A = ("an angle", "angle", "deg", "rad")


def _s(
    t: tuple[str, str, str, str],
    doc: str,
    low: float | None,
    high: float | None,
    bounds: str = "[]",
    *,
    unit: str | None = None,
    note: str = "",
    percent: bool = False,
) -> Spec:
    return Spec(t[0], t[1], unit or t[2], t[3], doc, low, high, bounds, note, percent)


# shared ranges [SI]
_VOLUME = (1e-6, 1.0)  # 1 mL .. 1 m^3: a port .. a long hose run
_GRADIENT = (0.0, 1e6 * _LPM_MPA)  # (0, 10^6 L/min/MPa]
_P_TR = (0.0, 1 * MPa)  # (0, 1 MPa]: regularisation of the orifice root
_SETTING = (0.1 * MPa, 100 * MPa)  # valve settings 0.1 .. 100 MPa (1000 bar)
_RATING_DP = (0.01 * MPa, 35 * MPa)  # rated pressure drop of a valve edge
_COORD = (-100.0, 100.0)  # beam coordinates within 100 m of the hinge
_STROKE = (0.0, 50.0)  # (0, 50 m]

SECTIONS: dict[str, dict[str, Spec]] = {
    "fluid": {
        "beta": _s(
            _P, "effective bulk modulus beta; assumed: mineral oil with a little air", 10 * MPa, 10e9, unit="GPa"
        ),
        "p_tank": _s(_P, "tank pressure p_o (gauge); assumed", -0.1 * MPa, 1 * MPa, note="(gauge)"),
        "p_low": _s(
            _P,
            "gauge pressure where the oil is fully cavitated; assumed",
            -0.101325 * MPa,
            0.0,
            "()",
            note="(gauge: below atmospheric, above absolute vacuum)",
        ),
        "dp_low": _s(_P, "range over which beta_eff rises back to beta; assumed", 0.0, 10 * MPa, "(]"),
        "eps": _s(_N, "beta_eff / beta when cavitated [-]; assumed", 0.0, 1.0, "(]"),
    },
    "pump": {
        "displacement": Spec(
            "a displacement", "displacement", "mL", "m^3", "geometric displacement V per rev; Table 1", 1e-7, 1e-2
        ),  # 0.1 mL .. 10 L per revolution
        "speed": Spec("a shaft speed", "speed", "rpm", "rev/s", "shaft speed n; Table 1", 1 / 60, 20000 / 60),
        "volumetric_efficiency": _s(_N, "eta_v at rated_pressure [-]; assumed", 0.0, 1.0, "(]", percent=True),
        "rated_pressure": _s(_P, "pressure where volumetric_efficiency holds; assumed: the relief setting", *_SETTING),
        "V_p": _s(_V, "outlet volume between pump and check valve; assumed", *_VOLUME),
    },
    "supply": {
        "p_k4": _s(_P, "check-valve cracking pressure p_k4, below p_k3; assumed", 0.0, 10 * MPa, "(]"),
        "k_c4": _s(_K, "check-valve flow-pressure gradient k_c4; assumed: pump flow per 0.5 MPa", *_GRADIENT, "(]"),
        "p_k3": _s(_P, "relief valve cracking pressure p_k3; Table 1", *_SETTING),
        "k_r3": _s(_K, "relief flow-pressure gradient k_r3; assumed: pump flow per 1 MPa", *_GRADIENT, "(]"),
        "V_r": _s(_V, "supply volume between check valve, relief valve and PDCV; assumed", *_VOLUME),
    },
    "pdcv": {
        "q_rated": _s(_Q, "flow at full opening; Table 1", 0.01 * _LPM, 10000 * _LPM),
        "dp_rated": _s(_P, "pressure drop per metering edge at q_rated; assumed", *_RATING_DP),
        "tau": _s(_T, "spool time constant; assumed", 1e-4, 10.0),
        "p_tr": _s(_P, "transition pressure of the regularised orifice; assumed", *_P_TR, "(]"),
    },
    "counterbalance": {
        "p_mk": _s(_P, "main-stage setting p_mk; Table 1", *_SETTING),
        "dp_open": _s(_P, "p_mmax - p_mk of Eq. 18: kappa x 0.7 MPa; Table 1", 0.0, 100 * MPa, "(]"),
        "kappa": _s(_N, "pilot ratio [-]; Table 1", 0.0, 100.0, "(]"),
        "q_main": _s(_Q, "main-stage flow at maximum opening; Table 1", 0.01 * _LPM, 10000 * _LPM),
        "dp_main": _s(_P, "pressure drop at which q_main holds; assumed", *_RATING_DP),
        "p_ck": _s(_P, "check-stage cracking pressure; Table 1", 0.0, 10 * MPa, "(]"),
        "k_c": _s(_K, "check-stage flow-pressure gradient; Table 1", *_GRADIENT, "(]"),
        "tau_m": _s(_T, "time constant of the main-stage opening; assumed", 1e-4, 100.0),
        "V_line": _s(_V, "volume between PDCV port and valve V_cv; assumed", *_VOLUME),
        "p_tr": _s(_P, "transition pressure of the regularised orifice; assumed", *_P_TR, "(]"),
    },
    "pilot_check": {
        "pilot_ratio": _s(
            _N,
            "pilot piston area over seat area R [-]; assumed: 4, mid-range of cartridge POCVs (3:1-10:1)",
            0.0,
            100.0,
            "(]",
        ),
        "p_spring": _s(
            _P, "spring force over seat area; assumed: 0.2 MPa, a typical POCV cracking pressure", 0.0, 10 * MPa, "(]"
        ),
        "dp_open": _s(
            _P,
            "pilot-pressure rise from first to full opening; assumed: 0.5 MPa, a poppet opens over a small pilot range",
            0.0,
            100 * MPa,
            "(]",
        ),
        "q_main": _s(
            _Q,
            "reverse (piloted) flow at full opening; assumed: 60 L/min, as the counterbalance valve (Table 1)",
            0.01 * _LPM,
            10000 * _LPM,
        ),
        "dp_main": _s(
            _P, "pressure drop at which q_main holds; assumed: 1 MPa, as the counterbalance valve", *_RATING_DP
        ),
        "p_ck": _s(
            _P,
            "free-flow (check) cracking pressure; assumed: 0.17 MPa, as the paper's check stage",
            0.0,
            10 * MPa,
            "(]",
        ),
        "k_c": _s(_K, "free-flow gradient; assumed: 450 L/min/MPa, as the paper's check stage", *_GRADIENT, "(]"),
        "tau_m": _s(
            _T, "poppet time constant; assumed: 0.02 s, a poppet of a few grams against its spring", 1e-4, 100.0
        ),
        "V_line": _s(_V, "volume between PDCV port and valve; assumed: 1 L, as for the counterbalance valve", *_VOLUME),
        "p_tr": _s(
            _P,
            "transition pressure of the regularised orifice; assumed: 0.05 MPa, as the counterbalance valve",
            *_P_TR,
            "(]",
        ),
    },
    "cylinder": {
        "d1": _s(_L, "barrel bore; Table 3", DIAMETER_MIN, DIAMETER_MAX),
        "d2": _s(_L, "rod-1 (tube) outer diameter; Table 3", DIAMETER_MIN, DIAMETER_MAX),
        "d3": _s(_L, "tube bore (piston 2); Table 3", DIAMETER_MIN, DIAMETER_MAX),
        "d4": _s(_L, "rod-2 diameter; Table 3", DIAMETER_MIN, DIAMETER_MAX),
        "x1max": _s(_L, "stroke of stage 1; Table 1", *_STROKE, "(]"),
        "x12max": _s(_L, "stroke of stage 2 relative to stage 1; Table 1", *_STROKE, "(]"),
        "m1": _s(_M, "stage-1 mass; assumed", 0.0, 1e5, "(]"),
        "m2": _s(_M, "stage-2 mass; assumed", 0.0, 1e5, "(]"),
        "F_coul1": _s(_F, "Coulomb friction, barrel-stage 1 (Eq. 27); assumed", 0.0, 1e7, "(]"),
        "F_coul2": _s(_F, "Coulomb friction, stage 1-stage 2 (Eq. 28); assumed", 0.0, 1e7, "(]"),
        "k_f1": _s(_C, "viscous friction coefficient, stage 1; assumed", 0.0, 1e9, "(]"),
        "k_f2": _s(_C, "viscous friction coefficient, stage 2; assumed", 0.0, 1e9, "(]"),
        "v_s": Spec(
            "a velocity",
            "[length] / [time]",
            "mm/s",
            "m/s",
            "velocity scale of the smoothed Coulomb sign",
            0.0,
            1.0,
            "(]",
        ),
        "K01": _s(_S, "end-stop stiffness, barrel-stage 1 (Eq. 29); assumed", 0.0, 1e13, "(]"),
        "K12": _s(_S, "end-stop stiffness, stage 1-stage 2 (Eq. 30); assumed", 0.0, 1e13, "(]"),
        "c01": _s(_C, "end-stop damping, barrel-stage 1; assumed", 0.0, 1e10, "(]"),
        "c12": _s(_C, "end-stop damping, stage 1-stage 2; assumed", 0.0, 1e10, "(]"),
        "delta_c": _s(_L, "penetration over which the end-stop damping builds up; assumed", 0.0, 0.01, "(]"),
        "V_dead1": _s(_V, "cap-side dead volume V10; assumed", *_VOLUME),
        "V_dead2": _s(_V, "rod-side dead volume (V20 less the stroke volumes); assumed", *_VOLUME),
    },
    "beam": {
        "x_o1": _s(_L, "barrel-end hinge o1, x; Table 2 / Table 4", *_COORD),
        "y_o1": _s(_L, "barrel-end hinge o1, y; Table 2 / Table 4", *_COORD),
        "x_o2": _s(_L, "rod-end hinge o2 with the beam horizontal, x; Table 2 / Table 4", *_COORD),
        "y_o2": _s(_L, "rod-end hinge o2 with the beam horizontal, y; Table 2 / Table 4", *_COORD),
        "x_g": _s(_L, "centre of gravity of beam plus load, x; Table 2 / Table 4", *_COORD),
        "y_g": _s(_L, "centre of gravity of beam plus load, y; Table 2 / Table 4", *_COORD),
        "G": _s(_F, "weight of beam plus load; Table 2 / Table 4", 0.0, 1e9, "(]", unit="kN"),
        "J": Spec(
            "a moment of inertia",
            "[mass] * [length] ** 2",
            "kg*m^2",
            "kg*m^2",
            "moment of inertia about o; leave out for the assumed slender beam (4/3) (G/g) l_g^2",
            0.0,
            1e11,
            "(]",
        ),
        "phi_max": _s(_A, "upright stop; assumed: vertical", 0.0, 3.141592653589793, "()"),
        "K_stop": Spec(
            "a rotational stiffness",
            "[length] ** 2 * [mass] / [time] ** 2",
            "N*m/rad",
            "N*m/rad",
            "stop stiffness; assumed",
            0.0,
            1e14,
            "(]",
        ),
        "c_stop": Spec(
            "a rotational damping",
            "[length] ** 2 * [mass] / [time]",
            "N*m*s/rad",
            "N*m*s/rad",
            "stop damping; assumed",
            0.0,
            1e12,
            "(]",
        ),
        "delta_c": _s(_A, "penetration over which the stop damping builds up; assumed", 0.0, 0.1, "(]", unit="rad"),
    },
}
"""Every key of every component table, in file order, with its range [SI]."""

_CLASSES: dict[str, type] = {
    "fluid": FluidParameters,
    "pump": PumpParameters,
    "supply": SupplyParameters,
    "pdcv": DirectionalValveParameters,
    "counterbalance": CounterbalanceParameters,
    "pilot_check": PilotCheckParameters,
    "cylinder": CylinderParameters,
    "beam": BeamParameters,
}

COMMAND_TIME = Spec("a time", "[time]", "s", "s", "time of a command point", 0.0, 1e5)
"""A ``[command] points`` time: seconds when bare (the documented pair form ``[time, command]``)."""
COMMAND_VALUE = Spec("a command", "", "", "", "PDCV command [-], -1 .. 1", percent=True)
"""A ``[command] points`` command; its range [-1, 1] is checked by :class:`~dathc.model.system.CommandProfile`."""
MAX_POINTS = 10_000
"""Most points in ``[command] points`` (a 100 s profile sampled every 10 ms)."""
SOLVER: dict[str, Spec] = {
    "rtol": Spec("a plain number", "", "", "", "relative tolerance of the integrator (CVODE)"),
    "dt_out": Spec("a time", "[time]", "s", "s", "output sampling", 0.0, 0.01 + 1e-15, "(]", example=0.01),
    "t_end": Spec("a time", "[time]", "s", "s", "stop time", 0.0, 1e5, "(]", example=100.0),
}
"""Keys of ``[solver]``; ``rtol``'s range is the solver's converged range (:data:`dathc.solvers.driver.RTOL_MIN`)."""

SOLVER_KEYS = tuple(SOLVER)
ORIGIN_KEYS = ("version", "case", "load")
"""Keys of ``[dathc]``: the version that wrote the file and the paper run it came from."""

VALVES: tuple[str, ...] = tuple(KINDS)
"""The kinds of load-holding valve (:data:`dathc.model.components.load_holding.KINDS`); each is also the
name of its table (``[pilot_check]``)."""
LOAD_HOLDING_DEFAULT = "counterbalance"
"""The kind of a file without ``[load_holding] valve``: the paper's counterbalance valve."""
LOAD_HOLDING_KEYS = ("valve",)
"""Keys of ``[load_holding]``: ``valve``, the kind of both load-holding valves (one of :data:`VALVES`)."""
_FIRST_VALVE = next(s for s in SECTIONS if s in VALVES)
TOP_KEYS = tuple(
    k for s in ("dathc", *SECTIONS, "command", "solver") for k in (("load_holding", s) if s == _FIRST_VALVE else (s,))
)
"""Every table of a system file, in file order; ``[load_holding]`` stands before the valves' tables."""
_SYSTEM_KEYS = {"command": "command.points", "holding": "load_holding.valve"}
"""The fields of :class:`~dathc.model.system.SystemParameters` that are not component tables, and the
key that reaches each."""


@dataclass(frozen=True)
class Derivation:
    """A default that follows other keys unless given (documented in the parameter's docstring).

    Attributes
    ----------
    sources : tuple of str
        The keys it follows (``"supply.p_k3"``).
    text : str
        The rule, for the resolved file's comment and the docs (``"= supply.p_k3"``).
    rule : callable
        ``values -> float`` from the flat ``{"section.key": SI value}`` mapping.
    """

    sources: tuple[str, ...]
    text: str
    rule: Callable[[dict[str, float]], float]


def _pump_flow(v: dict[str, float]) -> float:
    return v["pump.displacement"] * v["pump.speed"]


DERIVED: dict[str, Derivation] = {
    "pump.rated_pressure": Derivation(("supply.p_k3",), "= supply.p_k3", lambda v: v["supply.p_k3"]),
    "supply.k_c4": Derivation(
        ("pump.displacement", "pump.speed"), "= pump flow / 0.5 MPa", lambda v: _pump_flow(v) / 0.5e6
    ),
    "supply.k_r3": Derivation(
        ("pump.displacement", "pump.speed"), "= pump flow / 1 MPa", lambda v: _pump_flow(v) / 1.0e6
    ),
    "counterbalance.dp_open": Derivation(
        ("counterbalance.kappa",), "= counterbalance.kappa x 0.7 MPa", lambda v: v["counterbalance.kappa"] * 0.7e6
    ),
}
"""Derived defaults of a system file; with the paper's values each rule gives the class default exactly."""

J_RULE = "(4/3) (G/g) l_g^2, a slender beam"
"""The documented derivation of ``beam.J`` (see :func:`dathc.model.components.beam.moment_of_inertia`)."""


def case_defaults(case: int) -> dict[str, float]:
    """Cylinder diameters [m] of Table 3's ``case``."""
    from dathc.model.tables import case as table_case

    c = table_case(case)
    return {"d1": c.d1, "d2": c.d2, "d3": c.d3, "d4": c.d4}


def load_defaults(load: str) -> dict[str, float]:
    """Beam geometry [m] and weight [N] of Table 4's ``load``."""
    from dathc.model.tables import load_geometry

    return dict(load_geometry(load))


def class_defaults(section: str) -> dict[str, float]:
    """The dataclass defaults of a section's fields (fields without a default left out)."""
    out: dict[str, float] = {}
    if section == "cylinder":  # the two-stage keys of the file (the class holds stage tuples)
        for _, names, values in TWO_STAGE_KEYS:
            out.update(zip(names, values, strict=True))
    for f in fields(_CLASSES[section]):
        if isinstance(f.default, tuple):
            continue
        if f.default is not MISSING and f.default is not None:
            out[f.name] = float(f.default)  # type: ignore[arg-type]
    return out


def _with_examples() -> None:
    """Give every spec its example: the default of the paper's rig (case 8, load F1)."""
    base = {"cylinder": case_defaults(EXAMPLE_CASE), "beam": load_defaults(EXAMPLE_LOAD)}
    for section, specs in SECTIONS.items():
        values = {**class_defaults(section), **base.get(section, {})}
        if section == "beam":
            b = BeamParameters(**base["beam"])
            values["J"] = b.inertia
        for key, spec in specs.items():
            if key in values:
                specs[key] = replace(spec, example=values[key])


_with_examples()


@dataclass(frozen=True)
class StageList:
    """A list-valued key of ``[cylinder]``: one stage tuple of
    :class:`~dathc.model.components.cylinder.CylinderParameters`, outer to inner, for N = 2..6 stages.

    Attributes
    ----------
    spec : Spec
        The rule of every element: that of the two-stage key it generalises (kind, unit, range,
        example), with the list's own doc.
    two_stage : tuple of str
        The two-stage keys that give the same tuple for N = 2 (``("d1", "d2", "d3", "d4")``).
    per_diameter : bool
        True for the diameters (2N values), False for one value per stage (N values).
    default : str
        The default in words, in display units (``"2000 N for stage 1, 1500 N for each inner stage"``).
    follows_n : bool
        Whether the default is given for every N (so it follows the number of diameters); False for
        the strokes and masses, which the class requires for N != 2.
    """

    spec: Spec
    two_stage: tuple[str, ...]
    per_diameter: bool
    default: str
    follows_n: bool

    @property
    def most(self) -> int:
        """Most values the list takes (6 stages)."""
        return 2 * STAGES_MAX if self.per_diameter else STAGES_MAX

    def count_text(self, n: int) -> str:
        """``"6 values (2N diameters, outer to inner)"`` or ``"3 values (one per stage)"`` for ``n`` stages."""
        return f"{2 * n} values (2N diameters, outer to inner)" if self.per_diameter else f"{n} values (one per stage)"


_LIST_DOCS = {
    "diameters": "2N diameters, outer to inner: barrel bore, stage-1 outer diameter, stage-1 bore, ..., "
    f"stage-N rod, for N = {STAGES_MIN} to {STAGES_MAX} stages; for two stages d1-d4 (Table 3)",
    "strokes": "stroke of each stage relative to the one outside it; for two stages x1max, x12max (Table 1)",
    "masses": "mass of each stage; assumed",
    "coulomb_friction": "Coulomb friction of each stage's seals on the part outside it (Eqs. 27-28); assumed",
    "viscous_friction": "viscous friction coefficient of each stage (Eqs. 27-28); assumed",
    "stop_stiffness": "end-stop stiffness of each stage on the part outside it (Eqs. 29-30); assumed",
    "stop_damping": "end-stop damping of each stage on the part outside it (Eqs. 29-30); assumed",
}
_REQUIRED_FOR_N = ("strokes", "masses")
"""The stage tuples without a default for N != 2 (:class:`CylinderParameters` says so)."""


def _list_default(name: str, pair: tuple[float, float], spec: Spec) -> str:
    first, inner = (format_value(v, spec, digits=6) for v in pair)
    if name in _REQUIRED_FOR_N:
        return f"{first}, {inner} for two stages; required for other N"
    return f"{first} for each stage" if first == inner else f"{first} for stage 1, {inner} for each inner stage"


def _stage_lists() -> dict[str, StageList]:
    cyl = SECTIONS["cylinder"]
    out = {
        "diameters": StageList(
            replace(cyl["d1"], doc=_LIST_DOCS["diameters"]),
            ("d1", "d2", "d3", "d4"),
            True,
            f"d1-d4 of Table 3's case {EXAMPLE_CASE} (or the [dathc] case): two stages",
            False,
        )
    }
    for name, pair, values in TWO_STAGE_KEYS:
        spec = replace(cyl[pair[0]], doc=_LIST_DOCS[name])
        out[name] = StageList(spec, pair, False, _list_default(name, values, spec), name not in _REQUIRED_FOR_N)
    return out


STAGE_LISTS: dict[str, StageList] = _stage_lists()
"""The list-valued keys of ``[cylinder]`` (named as the class's stage tuples), in file order; each element
is read with the rule of the two-stage key it generalises (``diameters`` like ``d1``)."""


def nstage_cylinder_keys() -> tuple[str, ...]:
    """The keys of ``[cylinder]`` as a file for N != 2 writes them: each list where its first two-stage
    key stands in :data:`SECTIONS` (``diameters`` for ``d1``), the scalar keys kept."""
    first = {sl.two_stage[0]: name for name, sl in STAGE_LISTS.items()}
    members = {k for sl in STAGE_LISTS.values() for k in sl.two_stage}
    return tuple(first.get(k, k) for k in SECTIONS["cylinder"] if k in first or k not in members)


def all_fields_covered() -> list[str]:
    """Dataclass fields that no system-file key reaches (empty when the schema is complete).

    Every field of :class:`~dathc.model.system.SystemParameters` is a component table of
    :data:`SECTIONS` (with a class in ``_CLASSES``) or is reached by its key of ``_SYSTEM_KEYS``
    (``holding`` by ``load_holding.valve``); every field of a component class is a key of its table.
    A cylinder stage tuple is reached by its list key (:data:`STAGE_LISTS`), and each of its two-stage
    keys must be a key of ``[cylinder]`` too.
    """
    from dathc.model.system import SystemParameters

    own = {"command": ("points",), "load_holding": LOAD_HOLDING_KEYS}
    missing = []
    for f in fields(SystemParameters):
        if f.name in _SYSTEM_KEYS:
            table, key = _SYSTEM_KEYS[f.name].split(".")
            if table not in TOP_KEYS or key not in own.get(table, ()):
                missing.append(f"{f.name} ({_SYSTEM_KEYS[f.name]})")
        elif f.name not in SECTIONS or f.name not in _CLASSES:
            missing.append(f"{f.name} (no [{f.name}] table)")
    for section, cls in _CLASSES.items():
        lists = STAGE_LISTS if section == "cylinder" else {}
        for f in fields(cls):
            if f.name not in SECTIONS.get(section, {}) and f.name not in lists:
                missing.append(f"{section}.{f.name}")
        for name, stage_list in lists.items():
            missing += [f"{section}.{k} ({name})" for k in stage_list.two_stage if k not in SECTIONS[section]]
    return missing


def slender_beam_inertia(b: BeamParameters) -> float:
    """The derived ``beam.J`` [kg m^2] (the class's assumption when J is left out)."""
    from dathc.model.components.beam import geometry

    return moment_of_inertia(b.G, geometry(b).l_g)
