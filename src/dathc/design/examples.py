"""The example requirements files of ``dathc design``: the paper's rig, and the three-stage rig for N stages.

The two-stage file is ``data/design_example.toml`` as shipped. For N >= 3 stages it is rewritten
line by line into the requirements of the three-stage verification rig
(:data:`dathc.model.tables.THREE_STAGE`: the paper's beam and load F1 with the barrel hinge moved,
closed length 1.059 m, stroke to upright 1.845 m), with ``stages = N``, the rig's 1950 mm of stroke
split equally over the N stages and the rig's assumed 250 mm of closed length that is not stroke.
The required lowering time is 50 s instead of 40 s (assumed): annuli that grow inward, as the
overspeed constraint asks, hold more oil than the paper's two.
"""

from __future__ import annotations

from importlib import resources

from dathc.model.components.beam import BeamParameters
from dathc.model.nstage import STAGES_MAX
from dathc.model.tables import THREE_STAGE

DEAD_LENGTH = 0.25
"""Closed length that is not stroke [m] (eyes, pistons, glands): the three-stage rig's assumed overhead."""
WHY = {3: "250 220 200 160 140 63"}
"""The design the example's header explains with ``--why`` [mm]: for N = 3 the lightest feasible but one."""


def _two_stage_text() -> str:
    return resources.files("dathc").joinpath("data/design_example.toml").read_text(encoding="utf-8")


def _header(n: int) -> str:
    from dathc.design.stages import stage_loads

    beam = BeamParameters(**THREE_STAGE.beam_geometry())
    loads = stage_loads(beam, THREE_STAGE.strokes)
    x, y = THREE_STAGE.x_o1 * 1e3, THREE_STAGE.y_o1 * 1e3
    why = f"#       dathc design design_example.toml --why {WHY[n]}\n" if n in WHY else ""
    return (
        f"# dathc design requirements: what the erecting system needs from its {n}-stage DATHC.\n"
        "#\n"
        "# This example is the three-stage verification rig (dathc.model.tables.THREE_STAGE): the paper's\n"
        f"# beam and load F1 (Table 2) with the barrel hinge moved to o1 = ({x:.0f}, {y:.0f}) mm, so the\n"
        f"# cylinder is {loads.L0 * 1e3:.0f} mm closed and must stroke {loads.stroke * 1e3:.0f} mm to upright, "
        "more than two\n"
        "# stages of it can make; Table 1 pump and relief. Each value is a number and its unit\n"
        '# ("21 MPa", "650 mm", "25 Hz"), with a decimal point; bare numbers only where dimensionless.\n'
        "# Run:  dathc design design_example.toml            (ranked feasible designs)\n"
        f"{why}"
        "\n"
        f"stages = {n}                # number of stages N, 2-{STAGES_MAX} (default 2: the paper's two stages)\n"
    )


def _stroke(n: int) -> str:
    total = sum(THREE_STAGE.strokes)
    each = ", ".join([f'"{total / n * 1e3:g} mm"'] * n)
    return (
        "[stroke]\n"
        f'total = "{total * 1e3:.0f} mm"         # total stroke, split equally over the {n} stages\n'
        f"# strokes = [{each}]   # or: each stage's stroke in the part outside it, outer to inner\n"
        f'dead_length = "{DEAD_LENGTH * 1e3:.0f} mm"    # closed length that is not stroke: base, eyes, pistons, '
        "glands (assumed)\n"
    )


_LINES = {
    'x_o1 = "800 mm"       # barrel-end hinge o1': 'x_o1 = "{x} mm"      # barrel-end hinge o1 (moved: THREE_STAGE)',
    'y_o1 = "-961 mm"': 'y_o1 = "{y} mm"',
    'lower_max = "40 s"            # required: lower from phi_max to 0 deg within this time (assumed)': (
        'lower_max = "50 s"            # required: lower from phi_max to 0 deg within this time (assumed; the '
        "annuli grow inward)"
    ),
    'tube_min = "5 mm"         # minimum stage-1 tube wall (d2 - d3)/2': 'tube_min = "5 mm"         # minimum wall '
    "of every stage tube, (d2 - d3)/2, (d4 - d5)/2, ...",
    'rod_extra = "0 mm"        # length of rod 2 outside stage 1 when retracted (added to x12max)': 'rod_extra = "0 mm"'
    "        # length of the innermost rod outside its stage when retracted",
    "lambda_max = -1.0             # overspeed constraint lambda < lambda_max (Eq. 8: -1); e.g. -1.1 for a margin": (
        "lambda_max = -1.0             # every pair term lambda_k,k+1 < lambda_max (D11: -1); e.g. -1.1 for a margin"
    ),
    'load = "load"             # "load": largest compressive F(phi); "thrust": stage-2 thrust at max_pressure': (
        'load = "load"             # "load": largest compressive F(phi); "thrust": stage-N thrust at max_pressure'
    ),
    'annulus_margin_min = "0 cm^2" # and S4 - S2 above this': 'annulus_margin_min = "0 cm^2" # and every C(k+1) - C(k) '
    "above this",
}


def stage_example_text(n: int) -> str:
    """The example requirements file of the three-stage rig with ``stages = n`` (3 to 6)."""
    text = _two_stage_text()
    body = text[text.index("[beam]") :]
    start, end = body.index("[stroke]"), body.index("[times]")
    body = body[:start] + _stroke(n) + "\n" + body[end:]
    x, y = f"{THREE_STAGE.x_o1 * 1e3:.0f}", f"{THREE_STAGE.y_o1 * 1e3:.0f}"
    for old, new in _LINES.items():
        if old not in body:  # pragma: no cover - the shipped file names these lines
            raise RuntimeError(f"design_example.toml: line {old!r} not found")
        body = body.replace(old, new.format(x=x, y=y), 1)
    return _header(n) + "\n" + body
