"""Fuzz tests (hypothesis) of the sweep-file and uncertainty-file loaders (issue 18).

Random TOML documents, random bytes and random mutations of valid files (characters, lines, values
at any key path): every outcome is a loaded object or a :class:`~dathc.errors.ConfigError` of one
printable line, never another exception.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dathc.assess.uncertainty import default_text, read_uncertainty
from dathc.errors import ConfigError
from dathc.io.config import load_system_file
from dathc.sweep.example import example_sweep_text
from dathc.sweep.spec import KEEP, SCENARIO_KEYS, TOP_KEYS, Sweep, load_sweep

FUZZ = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])

FACTOR_KEYS = ("beam.G", "cylinder.d2", "cylinder.diameters[3]", "cylinder.coulomb_friction", "supply.p_k3",
               "counterbalance.p_mk", "cylinder.masses[0]", "pump.speed", "beam.X", "solver.t_end")  # fmt: skip
SPEC_KEYS = ("values", "low", "high", "levels", "distribution", "mean", "sd", "series")
WORDS = ("lhs", "grid", "random", "sobol", "list", "normal", "uniform", "GB/T 2348", *KEEP, "rig.toml",
         "40 kN", "80 kN", "200 mm", "3 kN", "0.4 kN", "70 s", "-1 s", "1e400 mm", "nan mm", "1,5 MPa", "")  # fmt: skip

GRID = """\
base = "rig.toml"
method = "grid"
keep = "faults"
[factors]
"cylinder.d2" = { values = ["180 mm", "190 mm"] }
"beam.G" = { low = "40 kN", high = "80 kN", levels = 3 }
[scenario]
t_end = "70 s"
command = [[0, 1.0], [50, -0.2]]
"""
LIST = """\
method = "list"
[factors]
"cylinder.d2" = { values = ["180 mm", "190 mm"] }
"beam.G" = { values = ["40 kN", "50 kN"] }
"""
SOBOL = """\
method = "sobol"
samples = 16
seed = 3
[factors]
"cylinder.diameters[3]" = { series = "GB/T 2348", low = "100 mm", high = "140 mm" }
"cylinder.coulomb_friction" = { distribution = "normal", mean = "3 kN", sd = "0.4 kN" }
"""
SWEEPS = (None, GRID, LIST, SOBOL)
"""Valid sweep files, the seeds of the mutations (None: the shipped example, ``dathc init --sweep``)."""


@pytest.fixture(scope="module")
def place(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A directory with a rig (``rig.toml``) that a sweep's ``base`` may name."""
    from dathc.cli.main import main

    d = tmp_path_factory.mktemp("fuzz")
    assert main(["init", str(d / "rig.toml")]) == 0
    return d


def _valid_sweeps() -> list[str]:
    return [example_sweep_text() if s is None else s for s in SWEEPS]


# random TOML values and documents --------------------------------------------------------------

scalars = st.one_of(
    st.sampled_from(WORDS),
    st.text(max_size=12),
    st.integers(),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
)
keys = st.one_of(st.sampled_from((*TOP_KEYS, *SCENARIO_KEYS, *FACTOR_KEYS, *SPEC_KEYS)), st.text(max_size=10))
values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(keys, inner, max_size=4)),
    max_leaves=12,
)
documents = st.dictionaries(keys, values, max_size=7)


def _toml_key(k: str) -> str:
    return _toml_string(k)


def _toml_string(s: str) -> str:
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"


def to_toml(doc: dict[str, Any]) -> str:
    """A document as TOML text: scalars and lists first, each table as ``[name]``."""
    top = [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    tables = []
    for k, v in doc.items():
        if isinstance(v, dict):
            tables.append(f"[{_toml_key(k)}]")
            tables += [f"{_toml_key(kk)} = {_toml_value(vv)}" for kk, vv in v.items()]
    return "\n".join([*top, *tables]) + "\n"


# mutations of valid files ----------------------------------------------------------------------


@st.composite
def text_mutations(draw: st.DrawFn, texts: list[str]) -> str:
    """A valid file with a few characters or lines deleted, repeated, replaced or inserted."""
    text = draw(st.sampled_from(texts))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(("delete", "insert", "replace", "drop line", "repeat line")))
        lines = text.split("\n")
        if op in ("drop line", "repeat line"):
            i = draw(st.integers(0, len(lines) - 1))
            lines[i:i + 1] = [] if op == "drop line" else [lines[i], lines[i]]  # fmt: skip
            text = "\n".join(lines)
            continue
        i = draw(st.integers(0, len(text)))
        j = min(len(text), i + draw(st.integers(0, 8)))
        new = draw(st.one_of(st.sampled_from(WORDS), st.text(max_size=6), st.sampled_from("\"[]{}=,.#\n\\'")))
        text = text[:i] + ("" if op == "delete" else new) + text[(j if op != "insert" else i):]  # fmt: skip
    return text


def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path of a parsed document (table keys and list indices)."""
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, (*prefix, i))
    return out


@st.composite
def value_mutations(draw: st.DrawFn, docs: list[dict[str, Any]]) -> dict[str, Any]:
    """A valid parsed file with a value at some key path replaced or removed, or a key added."""
    doc = copy.deepcopy(draw(st.sampled_from(docs)))
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(doc)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent: Any = doc
        for p in path[:-1]:
            parent = parent[p]
        op = draw(st.sampled_from(("replace", "remove", "add")))
        last = path[-1]
        if op == "remove":
            del parent[last]
        elif op == "add" and isinstance(parent, dict):
            parent[draw(keys)] = draw(values)
        else:
            parent[last] = draw(values)
    return doc


# the invariant ---------------------------------------------------------------------------------


def _one_line(exc: ConfigError) -> None:
    msg = str(exc)
    assert msg and "\n" not in msg and "\r" not in msg and msg.isprintable(), repr(msg)
    assert len(msg) < 2000, msg[:200]


def _load_sweep(place: Path, data: bytes) -> None:
    path = place / "sweep.toml"
    path.write_bytes(data)
    try:
        sweep = load_sweep(path)
    except ConfigError as exc:
        _one_line(exc)
        return
    assert isinstance(sweep, Sweep) and sweep.samples >= 0 and len(sweep.factors) >= 1


def _load_uncertainty(place: Path, data: bytes) -> None:
    path = place / "u.toml"
    path.write_bytes(data)
    rig = load_system_file(place / "rig.toml")
    raw = {}  # the paper's rig as its parsed system file (every value at its default)
    try:
        table = read_uncertainty(path, rig, None, system=raw)
    except ConfigError as exc:
        _one_line(exc)
        return
    assert set(table) == {"method", "seed", "factors", "samples"}


def test_the_valid_files_load(place: Path) -> None:
    """The seeds of the mutations are valid (so the mutations start from files that load)."""
    for text in _valid_sweeps():
        (place / "sweep.toml").write_text(text, encoding="utf-8")
        assert isinstance(load_sweep(place / "sweep.toml"), Sweep)
    (place / "u.toml").write_text(default_text(load_system_file(place / "rig.toml"), "rig.toml"), encoding="utf-8")
    table = read_uncertainty(place / "u.toml", load_system_file(place / "rig.toml"), None, system={})
    assert len(table["factors"]) == 8


@FUZZ
@given(doc=documents)
def test_sweep_loader_random_documents(place: Path, doc: dict[str, Any]) -> None:
    _load_sweep(place, to_toml(doc).encode("utf-8"))


@FUZZ
@given(data=st.one_of(st.binary(max_size=200), st.text(max_size=200).map(lambda t: t.encode("utf-8"))))
def test_sweep_loader_random_bytes(place: Path, data: bytes) -> None:
    _load_sweep(place, data)


@FUZZ
@given(text=text_mutations(_valid_sweeps()))
def test_sweep_loader_mutated_text(place: Path, text: str) -> None:
    _load_sweep(place, text.encode("utf-8", errors="surrogatepass"))


@FUZZ
@given(doc=value_mutations([tomllib.loads(t) for t in _valid_sweeps()]))
def test_sweep_loader_mutated_values(place: Path, doc: dict[str, Any]) -> None:
    _load_sweep(place, to_toml(doc).encode("utf-8"))


def _uncertainty_seed() -> str:
    from dathc.io.config import system_file_from_dict

    return default_text(system_file_from_dict({}), "rig.toml")


@FUZZ
@given(doc=documents)
def test_uncertainty_loader_random_documents(place: Path, doc: dict[str, Any]) -> None:
    _load_uncertainty(place, to_toml(doc).encode("utf-8"))


@FUZZ
@given(text=text_mutations([_uncertainty_seed()]))
def test_uncertainty_loader_mutated_text(place: Path, text: str) -> None:
    _load_uncertainty(place, text.encode("utf-8", errors="surrogatepass"))


@FUZZ
@given(doc=value_mutations([tomllib.loads(_uncertainty_seed())]))
def test_uncertainty_loader_mutated_values(place: Path, doc: dict[str, Any]) -> None:
    _load_uncertainty(place, to_toml(doc).encode("utf-8"))
