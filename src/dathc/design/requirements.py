"""The requirements file of ``dathc design``: what the erecting system needs from its cylinder.

A TOML file read into a frozen pydantic model, SI inside. Every value follows the rule of every
input file (:func:`dathc.units.read_value`, shared with system files): ``<number> [<unit>]``
with a unit of the key's kind (``"21 MPa"``, ``"911 mm"``, ``"1500 rpm"`` or ``"25 Hz"``), a
decimal point, at most 64 characters, inside the key's physical range. A bare number is refused
for a dimensional key (the message gives an example with its unit); the dimensionless keys
(``efficiency`` and ``volumetric_efficiency``, also as ``"95 %"``; the safety factors;
``lambda_max``; ``top``) take plain numbers. The keys shared with system files (beam geometry,
pump, strokes) use the same declaration (:data:`dathc.io.config_keys.SECTIONS`), ranges included;
the others are declared in :data:`SPECS`. Every error is one line naming the key path and the
rule, raised as :class:`~dathc.errors.ConfigError`.
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError, ValidationInfo

from dathc.errors import ConfigError, DesignError
from dathc.io.config_keys import SECTIONS
from dathc.io.tomlfile import key_path, one_line, read_toml
from dathc.model.components.beam import BeamParameters
from dathc.units import Spec, read_value, show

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

TOP_MAX = 100_000
"""Most designs ``objective.top`` asks for."""


def _strip(msg: str, field: str) -> str:
    prefix = f"{field}: "
    return msg[len(prefix) :] if msg.startswith(prefix) else msg


def _value(spec: Spec) -> BeforeValidator:
    def check(value: Any, info: ValidationInfo) -> float:
        field = info.field_name or "value"
        try:
            return read_value(value, spec, field)
        except ConfigError as exc:
            raise ValueError(_strip(str(exc), field)) from None

    return BeforeValidator(check)


def _shared(section: str, key: str) -> BeforeValidator:
    return _value(SECTIONS[section][key])


def _own(key: str) -> BeforeValidator:
    return _value(SPECS[key])


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class BeamSection(_Section):
    """Hinge geometry, centre of gravity and weight with the beam horizontal (Table 2).

    Coordinates [m] within 100 m of the hinge o; ``G`` [N] in (0, 10^6 kN]; ``phi_max`` [rad] in
    (0, 180) deg: the ranges of the system file's ``[beam]``.
    """

    x_o1: Annotated[float, _shared("beam", "x_o1")]
    y_o1: Annotated[float, _shared("beam", "y_o1")]
    x_o2: Annotated[float, _shared("beam", "x_o2")]
    y_o2: Annotated[float, _shared("beam", "y_o2")]
    x_g: Annotated[float, _shared("beam", "x_g")]
    y_g: Annotated[float, _shared("beam", "y_g")]
    G: Annotated[float, _shared("beam", "G")]
    phi_max: Annotated[float, _shared("beam", "phi_max")] = math.pi / 2


class ForceSection(_Section):
    """``max_pressure`` [Pa] in [0.1, 100] MPa: the relief setting; ``efficiency`` [-] in (0, 1] (or "95 %")."""

    max_pressure: Annotated[float, _own("force.max_pressure")]
    efficiency: Annotated[float, _own("force.efficiency")] = 1.0


class PumpSection(_Section):
    """``displacement`` [m^3 per revolution], ``speed`` [rev/s], ``volumetric_efficiency`` [-].

    The ranges of the system file's ``[pump]``: 0.1 mL to 10 L per revolution, 1 to 20000 rpm,
    an efficiency in (0, 1].
    """

    displacement: Annotated[float, _shared("pump", "displacement")]
    speed: Annotated[float, _shared("pump", "speed")]
    volumetric_efficiency: Annotated[float, _shared("pump", "volumetric_efficiency")] = 1.0

    @property
    def flow(self) -> float:
        """Delivered flow ``V n eta_v`` [m^3/s] (Eq. 10 without leakage and compressibility)."""
        return self.displacement * self.speed * self.volumetric_efficiency


class StrokeSection(_Section):
    """``x1max`` and ``x12max`` [m] in (0, 50] m: stroke of stage 1 in the barrel and of stage 2 in stage 1."""

    x1max: Annotated[float, _shared("cylinder", "x1max")]
    x12max: Annotated[float, _shared("cylinder", "x12max")]


class TimesSection(_Section):
    """Required times [s] in (0, 10^5] s and the commanded rod-side flow while lowering [m^3/s]
    in (0, 10000] L/min (default: pump flow)."""

    erect_max: Annotated[float, _own("times.erect_max")]
    lower_max: Annotated[float, _own("times.lower_max")]
    lowering_flow: Annotated[float, _own("times.lowering_flow")] | None = None


class MaterialSection(_Section):
    """Steel of barrel, tube and rod: ``yield_strength`` [Pa] in [1, 10000] MPa, ``elastic_modulus``
    [Pa] in [1, 1000] GPa, ``density`` [kg/m^3] in [100, 30000] kg/m^3."""

    yield_strength: Annotated[float, _own("material.yield_strength")]
    elastic_modulus: Annotated[float, _own("material.elastic_modulus")] = 206e9
    density: Annotated[float, _own("material.density")] = 7850.0


class WallsSection(_Section):
    """Wall rules [m] in (0, 1] m (``barrel_step`` (0, 100] mm, ``barrel_outer_max`` (0, 5] m);
    ``safety_factor`` [-] in [1, 100] on the yield strength for the hoop stress."""

    safety_factor: Annotated[float, _own("walls.safety_factor")]
    barrel_min: Annotated[float, _own("walls.barrel_min")]
    tube_min: Annotated[float, _own("walls.tube_min")]
    barrel_step: Annotated[float, _own("walls.barrel_step")] = 0.5e-3
    barrel_outer_max: Annotated[float, _own("walls.barrel_outer_max")] | None = None


class BucklingSection(_Section):
    """``safety_factor`` [-] in [1, 100] on the Euler load; ``load``: the compressive load to check;
    ``rod_extra`` [m] in [0, 50] m."""

    safety_factor: Annotated[float, _own("buckling.safety_factor")]
    load: Literal["load", "thrust"] = "load"
    rod_extra: Annotated[float, _own("buckling.rod_extra")] = 0.0


class ConstraintSection(_Section):
    """Overspeed constraint: ``lambda < lambda_max`` (at most -1) and ``S4 - S2 > annulus_margin_min``
    [m^2] in [0, 10000] cm^2."""

    lambda_max: Annotated[float, _own("constraint.lambda_max")] = -1.0
    annulus_margin_min: Annotated[float, _own("constraint.annulus_margin_min")] = 0.0


class ObjectiveSection(_Section):
    """Ranking of the feasible designs; ``top`` in [1, 100000]."""

    rank_by: Literal["mass", "outer_diameter", "erect_time"] = "mass"
    top: Annotated[int, BeforeValidator(lambda v: _int_positive(v))] = 10


def _int_positive(v: Any) -> int:
    if not isinstance(v, int) or isinstance(v, bool) or v < 1:
        raise ValueError(f"expected a whole number of at least 1, got {show(v)}")
    if v > TOP_MAX:
        raise ValueError(f"{show(v)} must be at most {TOP_MAX}")
    return v


class Requirements(_Section):
    """Everything ``dathc design`` needs, SI units (see ``data/design_example.toml``)."""

    beam: BeamSection
    force: ForceSection
    pump: PumpSection
    stroke: StrokeSection
    times: TimesSection
    material: MaterialSection
    walls: WallsSection
    buckling: BucklingSection
    constraint: ConstraintSection = ConstraintSection()
    objective: ObjectiveSection = ObjectiveSection()

    def beam_parameters(self) -> BeamParameters:
        """The erecting beam as the model's :class:`BeamParameters`."""
        b = self.beam
        return BeamParameters(
            x_o1=b.x_o1, y_o1=b.y_o1, x_o2=b.x_o2, y_o2=b.y_o2, x_g=b.x_g, y_g=b.y_g, G=b.G, phi_max=b.phi_max
        )

    @property
    def lowering_flow(self) -> float:
        """Commanded rod-side flow while lowering [m^3/s]."""
        return self.times.lowering_flow if self.times.lowering_flow is not None else self.pump.flow


def _model_at(loc: tuple[Any, ...]) -> type[BaseModel] | None:
    model: type[BaseModel] = Requirements
    for part in loc:
        field = model.model_fields.get(str(part))
        ann = field.annotation if field else None
        if not (isinstance(ann, type) and issubclass(ann, BaseModel)):
            return None
        model = ann
    return model


def _message(exc: ValidationError) -> str:
    errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
    err = errors[0]
    loc = tuple(err["loc"])
    path = key_path(loc) or "(top level)"
    kind = err["type"]
    if kind == "missing":
        msg = f"{path}: required key is missing"
    elif kind == "extra_forbidden":
        parent = _model_at(loc[:-1])
        valid = sorted(parent.model_fields) if parent is not None else []
        close = difflib.get_close_matches(str(loc[-1])[:64], valid, n=1, cutoff=0.5)
        near = ".".join((*(str(x) for x in loc[:-1]), close[0])) if close else ""
        hint = f"did you mean {near!r}?" if close else f"valid keys: {', '.join(valid)}"
        msg = f"{path}: unknown key; {hint}"
    elif kind == "value_error":
        msg = f"{path}: {one_line(str(err['msg']).removeprefix('Value error, '))}"
    elif kind == "model_type":
        msg = f"{path}: expected a table [{path}], got {show(err.get('input'))}"
    elif kind == "literal_error":
        msg = f"{path}: {one_line(err['msg'].lower())}, got {show(err.get('input'))}"
    else:
        msg = f"{path}: {one_line(err['msg'])}"
    n = len(errors)
    return msg + (f" (and {n - 1} more error{'s' if n > 2 else ''})" if n > 1 else "")


def requirements_from_dict(data: dict[str, Any]) -> Requirements:
    """Validate a parsed TOML mapping.

    Raises
    ------
    ConfigError
        One line ``key.path: rule``, as for system files (:mod:`dathc.io.config`).
    """
    try:
        req = Requirements.model_validate(data)
        req.beam_parameters()
    except ValidationError as exc:
        raise ConfigError(_message(exc)) from None
    except DesignError as exc:
        raise ConfigError(one_line(str(exc).splitlines()[0])) from None
    return req


def load_requirements(path: str | Path) -> Requirements:
    """Read and validate a requirements TOML file.

    Raises
    ------
    ConfigError
        Missing or unreadable file, malformed TOML (with line and column), unknown key (with the
        nearest valid name), wrong dimension, non-finite or out-of-range value.
    """
    data = read_toml(path, "requirements file", f"dathc init --design {path}")
    return requirements_from_dict(data)
