"""The common units are read without pint's registry, and every such reading equals pint's own."""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction

from hypothesis import given, settings
from hypothesis import strategies as st

from dathc import units
from dathc.io.config_keys import SECTIONS


def test_every_fast_name_equals_pint() -> None:
    for name in units._BASE:
        assert units._fast_unit(name) == units._pint_unit(name), name


def test_every_display_unit_of_the_system_file_is_read_fast_and_equals_pint() -> None:
    shown = {spec.unit for specs in SECTIONS.values() for spec in specs.values() if spec.unit}
    shown -= {"rpm"}  # a speed: read by SPEED_UNITS, never by pint
    for unit in sorted(shown):
        fast = units._fast_unit(unit)
        assert fast is not None, unit
        assert fast == units._pint_unit(unit), unit


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(st.sampled_from(sorted(units._BASE)), st.integers(-3, 3).filter(bool), st.sampled_from("*/")),
        min_size=1,
        max_size=4,
    )
)
def test_compound_units_equal_pint(parts: list[tuple[str, int, str]]) -> None:
    text = ""
    for i, (name, power, op) in enumerate(parts):
        term = name if power == 1 else f"{name}^{power}"
        text += term if i == 0 else f" {op} {term}" if i % 2 else f"{op}{term}"
    assert units._fast_unit(text) == units._pint_unit(text), text


def test_dimension_texts_equal_pint() -> None:
    for specs in SECTIONS.values():
        for spec in specs.values():
            if spec.dimension.startswith("["):
                want = dict(units._exact().get_dimensionality(spec.dimension))
                assert units._dimensionality(spec.dimension) == units._dims(want), spec.dimension


def test_other_units_still_go_to_pint() -> None:
    assert units._fast_unit("inch") is None
    assert units._unit("inch") == (Fraction(254, 10000), (("[length]", 1),))
    assert units._fast_unit("N m") is None  # implicit multiplication: pint's reading
    assert units._unit("N m") == units._unit("N*m")


def test_reading_the_paper_rig_builds_no_pint_registry() -> None:
    code = (
        "import dathc.units as u, dathc.io.config as c, tempfile, os\n"
        "from dathc.io.config_example import example_system_text\n"
        "d = tempfile.mkdtemp(); p = os.path.join(d, 'rig.toml')\n"
        "open(p, 'w').write(example_system_text())\n"
        "c.load_system(p)\n"
        "u.parse_length('220', 'd1')\n"
        "print(u._exact.cache_info().currsize, u.registry.cache_info().currsize)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["0", "0"]
