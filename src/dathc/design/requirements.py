"""The requirements file of ``dathc design``: what the erecting system needs from its cylinder.

A TOML file read into a frozen pydantic model, SI inside. Every value follows the rule of every
input file (:func:`dathc.units.read_value`, shared with system files): ``<number> [<unit>]``
with a unit of the key's kind (``"21 MPa"``, ``"911 mm"``, ``"1500 rpm"`` or ``"25 Hz"``), a
decimal point, at most 64 characters, inside the key's physical range. A bare number is refused
for a dimensional key (the message gives an example with its unit); the dimensionless keys
(``efficiency`` and ``volumetric_efficiency``, also as ``"95 %"``; the safety factors;
``lambda_max``; ``top``) take plain numbers. The keys shared with system files (beam geometry,
pump, strokes) use the same declaration (:data:`dathc.io.config_keys.SECTIONS`), ranges included;
the others are declared in :data:`~dathc.design.specs.SPECS`. Every error is one line naming the key
path and the rule, raised as :class:`~dathc.errors.ConfigError`.

The top-level key ``stages`` (2 to 6, default 2) sets the number of stages N; one
:class:`Requirements` holds every N. Its ``[stroke]`` (:class:`StrokeSection`) holds, for two stages,
the paper's ``x1max`` and ``x12max``; for N >= 3 either ``strokes`` (one length per stage, outer to
inner) or ``total`` (split equally), and ``dead_length`` (the closed length that is not stroke),
declared in :data:`~dathc.design.specs.STAGE_SPECS`; ``docs/design.md`` gives the model.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, ValidationError, ValidationInfo

from dathc.design.messages import validation_message
from dathc.design.specs import SPECS, STAGE_SPECS, STAGES_DEFAULT
from dathc.errors import ConfigError, DesignError
from dathc.io.config_keys import SECTIONS
from dathc.io.tomlfile import one_line, read_toml
from dathc.model.components.beam import BeamParameters
from dathc.model.nstage import STAGES_MAX, STAGES_MIN
from dathc.units import Spec, read_value, show

__all__ = ["SPECS", "STAGE_SPECS", "TOP_MAX", "Requirements", "StrokeSection", "load_requirements"]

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


def _stage_key(key: str) -> BeforeValidator:
    return _value(STAGE_SPECS[key])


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


def _list_of_lengths(value: Any) -> Any:
    if not isinstance(value, list | tuple):
        raise ValueError(f'expected a list of lengths, one per stage (e.g. ["650 mm", "650 mm"]), got {show(value)}')
    return value


_Strokes = Annotated[tuple[Annotated[float, _stage_key("stroke.strokes")], ...], BeforeValidator(_list_of_lengths)]


class StrokeSection(_Section):
    """The strokes [m], each stage's in the part outside it, outer to inner.

    Two stages: ``x1max`` and ``x12max`` in (0, 50] m (the paper's names: stage 1 in the barrel,
    stage 2 in stage 1). N >= 3 stages: ``strokes`` (N lengths in (0, 50] m) or ``total`` in
    (0, 300] m, split equally over the stages; and ``dead_length`` in [0, 50] m, the closed length
    that is not stroke. Which keys a file needs for its ``stages`` is checked by
    :func:`requirements_from_dict`.
    """

    x1max: Annotated[float, _shared("cylinder", "x1max")] | None = None
    x12max: Annotated[float, _shared("cylinder", "x12max")] | None = None
    strokes: _Strokes | None = None
    total: Annotated[float, _stage_key("stroke.total")] | None = None
    dead_length: Annotated[float, _stage_key("stroke.dead_length")] | None = None

    def stage_strokes(self, n_stages: int) -> tuple[float, ...]:
        """The stroke of each stage in the part outside it [m], outer to inner (``total`` split equally)."""
        if self.x1max is not None and self.x12max is not None:  # two stages, the paper's keys
            return (self.x1max, self.x12max)
        if self.strokes is not None:
            return self.strokes
        assert self.total is not None  # one of them, checked by requirements_from_dict
        return (self.total / n_stages,) * n_stages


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
    [m^2] in [0, 10000] cm^2; or, with ``overspeed = "envelope"`` (two stages), the envelope criterion on
    the requirements' rig instead (:mod:`dathc.design.float_check`)."""

    lambda_max: Annotated[float, _own("constraint.lambda_max")] = -1.0
    annulus_margin_min: Annotated[float, _own("constraint.annulus_margin_min")] = 0.0
    overspeed: Literal["constraint", "envelope"] = "constraint"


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


def _stages(v: Any) -> int:
    if not isinstance(v, int) or isinstance(v, bool) or not STAGES_MIN <= v <= STAGES_MAX:
        raise ValueError(
            f"expected a whole number from {STAGES_MIN} to {STAGES_MAX} (the cylinder's stages), got {show(v)}"
        )
    return v


class Requirements(_Section):
    """Everything ``dathc design`` needs, SI units (see ``data/design_example.toml``), for N = 2..6 stages.

    ``stages = 2`` (the default) is the paper's cylinder; every section reads the same for any N except
    ``[stroke]`` (:class:`StrokeSection`). ``walls.tube_min`` bounds every tube wall
    ``(d(2k) - d(2k+1))/2`` and ``buckling.rod_extra`` lengthens the innermost rod (``docs/design.md``).
    """

    stages: Annotated[int, BeforeValidator(_stages)] = STAGES_DEFAULT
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

    @property
    def n_stages(self) -> int:
        """N, the number of stages."""
        return self.stages

    @property
    def strokes(self) -> tuple[float, ...]:
        """The stroke of each stage in the part outside it [m], outer to inner."""
        return self.stroke.stage_strokes(self.stages)

    @property
    def dead_length(self) -> float | None:
        """The closed length that is not stroke [m]; None for two stages (no closed-length check)."""
        return self.stroke.dead_length


_TWO_STAGE_STROKE = ("x1max", "x12max")
_STAGE_STROKE = ("strokes", "total", "dead_length")


def _stage_count(data: dict[str, Any]) -> int:
    """``stages`` of the file (default 2), and its ``[stroke]`` keys checked against it.

    Raises
    ------
    ConfigError
        ``stages`` not a whole number in 2..6, or a ``[stroke]`` key of the other kind of cylinder.
    """
    try:
        n = _stages(data.get("stages", STAGES_DEFAULT))
    except ValueError as exc:
        raise ConfigError(f"stages: {exc}") from None
    stroke = data.get("stroke")
    if not isinstance(stroke, dict):
        return n
    if n == 2:  # two stages keep the paper's stroke names, x1max and x12max
        for key in _STAGE_STROKE:
            if key in stroke:
                raise ConfigError(
                    f"stroke.{key}: for stages = 3 to {STAGES_MAX}; with stages = 2 (the default) the strokes "
                    "are stroke.x1max and stroke.x12max"
                )
    else:
        for key in _TWO_STAGE_STROKE:
            if key in stroke:
                raise ConfigError(
                    f"stroke.{key}: for stages = 2; with stages = {n} give stroke.strokes ({n} lengths, outer "
                    "to inner) or stroke.total (split equally over the stages)"
                )
    return n


def _missing(keys: list[str]) -> ConfigError:
    """The message pydantic gives a missing key: ``stroke.x1max: required key is missing``."""
    more = len(keys) - 1
    return ConfigError(
        f"stroke.{keys[0]}: required key is missing"
        + (f" (and {more} more error{'s' if more > 1 else ''})" if more else "")
    )


def _check_strokes(req: Requirements) -> None:
    """The ``[stroke]`` keys the file's ``stages`` needs (raises :class:`ConfigError`): ``x1max`` and
    ``x12max`` for two stages; ``dead_length``, one of ``strokes`` and ``total``, and N strokes for N >= 3."""
    s, n = req.stroke, req.stages
    if n == 2:  # the paper's names of its two strokes
        missing = [k for k in _TWO_STAGE_STROKE if getattr(s, k) is None]
        if missing:
            raise _missing(missing)
        return
    if s.dead_length is None:
        raise _missing(["dead_length"])
    if s.strokes is None and s.total is None:
        raise ConfigError(
            "stroke.strokes: required key is missing: give stroke.strokes (one length per stage, outer to inner) "
            "or stroke.total (split equally over the stages)"
        )
    if s.strokes is not None and s.total is not None:
        raise ConfigError("stroke.total: give stroke.strokes or stroke.total, not both")
    if s.strokes is not None and len(s.strokes) != n:
        raise ConfigError(f"stroke.strokes: expected {n} lengths (one per stage, stages = {n}), got {len(s.strokes)}")


def requirements_from_dict(data: dict[str, Any]) -> Requirements:
    """Validate a parsed TOML mapping.

    Returns
    -------
    Requirements
        For ``stages`` = 2 (the default) to 6.

    Raises
    ------
    ConfigError
        One line ``key.path: rule``, as for system files (:mod:`dathc.io.config`).
    """
    _stage_count(data)
    try:
        req = Requirements.model_validate(data)
        req.beam_parameters()
    except ValidationError as exc:
        raise ConfigError(validation_message(exc, Requirements)) from None
    except DesignError as exc:
        raise ConfigError(one_line(str(exc).splitlines()[0])) from None
    _check_strokes(req)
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
