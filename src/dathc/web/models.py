"""The JSON API's requests and answers, as pydantic models: they make the OpenAPI schema
(``/openapi.json``) and refuse unknown fields. Values are read by :mod:`dathc.web.inputs`, so a
diameter may be any JSON value here and gets the CLI's message when it does not read.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, WithJsonSchema

from dathc.web.limits import MAX_DIAMETERS, MAX_SYSTEM_TEXT, T_END_MAX

Diameters = Annotated[
    list[Any],
    Field(max_length=MAX_DIAMETERS),
    WithJsonSchema(
        {
            "type": "array",
            "items": {"type": ["number", "string"]},
            "maxItems": MAX_DIAMETERS,
            "description": "2N diameters outer to inner (N = 2 to 6): barrel bore, stage-1 outer diameter, stage-1 "
            'bore, ..., stage-N rod. A number is mm; text may carry a unit ("0.22 m").',
            "examples": [[220, 180, 140, 125]],
        }
    ),
]


class CheckRequest(BaseModel):
    """The diameters of a design to check."""

    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"diameters": [220, 180, 140, 125]}]})
    diameters: Diameters


class RigRequest(BaseModel):
    """The rig to describe or simulate: exactly one of the paper's rig (a load and the diameters), a
    system file, or a requirements file with the diameters (the rig of ``dathc design --verify``)."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"load": "F1", "diameters": [220, 180, 140, 125]},
                {"system": "[beam]\n..."},
                {"requirements": "stages = 2\n[beam]\n...", "diameters": [220, 200, 140, 80]},
            ]
        },
    )
    load: str | None = Field(
        None, description="Table 4 load: F1, F2, F3 or F4 (default F1); not with system or requirements"
    )
    diameters: Diameters | None = Field(
        None,
        description="the cylinder on the paper's rig (default Table 3 case 8; two or three stages) or on the "
        "requirements' rig (required there: 2N for its stages); not with system",
    )
    system: str | None = Field(
        None,
        description=f"a system file (TOML, as `dathc init` writes) as text, at most {MAX_SYSTEM_TEXT} characters; "
        "checked with the CLI's messages",
    )
    requirements: str | None = Field(
        None,
        description="a design-requirements file (TOML, as `dathc init --design` writes) as text, at most "
        f"{MAX_SYSTEM_TEXT} characters, checked with the messages of `dathc design`; simulated with the "
        "diameters on the rig `dathc design --verify` simulates; not with system or load",
    )
    t_end: float | None = Field(
        None, description=f"stop time [s], at most {T_END_MAX:g} (default: the file's, else the end of the command)"
    )


class Term(BaseModel):
    """One term of the N-stage constraint: a pair of neighbouring stages."""

    label: str
    outer: int
    inner: int
    margin: float = Field(description="C_inner - C_outer [m^2]; the term holds when positive")
    lam: float = Field(alias="lambda", description="generalised lambda [-]; the term holds when below -1")
    coupling: float
    meets: bool
    fails_under: str | None


class CheckResponse(BaseModel):
    """The verdict of a design, as ``dathc check`` gives it (SI units)."""

    model_config = ConfigDict(populate_by_name=True)
    stages: int
    diameters: list[float] = Field(description="[m]")
    names: list[str]
    meets_constraint: bool
    verdict: str
    reason: str
    warnings: list[str]
    bores: list[float] = Field(description="B_k [m^2]")
    annuli: list[float] = Field(description="C_k [m^2]; S2 = C1 and S4 = C2 for two stages")
    terms: list[Term]
    units: dict[str, str]
    lam: float | None = Field(None, alias="lambda", description="lambda (Eq. 9), two stages")
    areas: dict[str, float] | None = Field(None, description="S1-S4 [m^2], two stages")
    annulus_margin: float | None = Field(None, description="S4 - S2 [m^2], two stages")


class Case(BaseModel):
    """One design of the paper's Table 3."""

    model_config = ConfigDict(populate_by_name=True)
    case: int
    diameters: list[float] = Field(description="d1-d4 [m]")
    lam: float = Field(alias="lambda")
    lambda_printed: float
    meets_constraint: bool


class RigResponse(BaseModel):
    """What a simulation of the rig would run, and its load against the beam angle."""

    source: str
    origin: dict[str, Any]
    stages: int
    load_holding: str
    t_end: float = Field(description="[s]")
    dt_out: float = Field(description="[s]")
    rtol: float
    samples: int
    geometry: dict[str, Any] = Field(description="beam hinges and centre of gravity [m], phi_max [rad], cylinder [m]")
    load_curve: dict[str, list[float]] = Field(description="phi [rad] and the cylinder load F [N]")
    check: CheckResponse


class JobStatus(BaseModel):
    """A simulation's progress; ``result`` once it is done."""

    id: str
    status: str = Field(description="queued, running, done or failed")
    t: float = Field(description="simulated time reached [s]")
    t_end: float = Field(description="stop time [s]")
    fraction: float
    error: str | None = None
    result: dict[str, Any] | None = Field(
        None,
        description="headline, explain (the events in words), summary, events, stages, samples, series "
        "(decimated, SI), columns (name, unit, doc)",
    )
    downloads: dict[str, str] | None = None


class Problem(BaseModel):
    """A refused request: one line naming the field and the rule."""

    detail: str
    field: str | None = None
    key: str | None = Field(None, description="the key of a system or requirements file the message names")
    errors: list[dict[str, str]] = []
