"""The report's three-stage section: the verification rig of :data:`dathc.model.tables.THREE_STAGE`,
its design that meets the generalised condition and one design per stage pair that breaks only that
pair's term, each simulated; what the simulation shows, in a table and one figure."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dathc.model.nstage import check_stages
from dathc.model.tables import THREE_STAGE
from dathc.paper import three_stage_system
from dathc.simulation import simulate
from dathc.simulation.summary import RunSummary
from dathc.simulation.verdict import headline


@dataclass(frozen=True)
class ThreeStageSection:
    """What the section shows.

    Attributes
    ----------
    intro : str
        The rig in words.
    rows : list of dict
        One per design: ``design`` (mm text), ``breaks`` (the failing pair or "none"), ``verdict``,
        ``reversal`` (stage and distance, or "none"), ``peak`` [mm/s], ``margin`` [cm^2, smallest].
    figure : Path or None
        The run figure of the design that ran away (PNG), if any did.
    figure_title : str
        Its caption.
    """

    intro: str
    rows: list[dict[str, str]]
    figure: Path | None
    figure_title: str


INTRO = (
    "The paper's beam and load F1 and its pump, with the barrel hinge moved to o1 = (1200, -600) mm: the "
    "closed length is 1059 mm and the stroke to the upright stop 1845 mm, more than two stages of that "
    "closed length reach (2 x 809 mm with an assumed 250 mm overhead per stage). Strokes 3 x 650 mm, stage "
    "masses 100/70/60 kg, extend for 80 s, then retract at -20 %. Each design is simulated with the one "
    "parameter set of the study; the verdict comes from the motion alone."
)


def _mm(d: tuple[float, ...]) -> str:
    return "/".join(f"{x * 1e3:.0f}" for x in d)


def _row(d: tuple[float, ...], summary: Mapping[str, Any]) -> dict[str, str]:
    cond = check_stages(d)
    failing = [t.label for t in cond.terms if not t.meets]
    s = RunSummary.from_dict(summary)
    k = s.reversal_stage
    dist = max(s.reversal_distances, default=0.0)
    return {
        "design": _mm(d),
        "breaks": ", ".join(failing) or "none",
        "margin": f"{min(t.margin for t in cond.terms) * 1e4:+.1f}",
        "verdict": headline(s),
        "reversal": f"stage {k}, {dist * 1e3:.0f} mm" if k else f"none ({dist * 1e3:.1f} mm at most)",
        "peak": f"{s.peak_retraction_speed * 1e3:.0f}",
    }


def build(fig_dir: Path) -> ThreeStageSection:
    """Simulate the designs and draw the figure of the first one that ran away into ``fig_dir``."""
    designs = [THREE_STAGE.diameters, *(d for _, d in THREE_STAGE.breaks)]
    rows: list[dict[str, str]] = []
    figure: Path | None = None
    title = ""
    for d in designs:
        res = simulate(three_stage_system(d))
        rows.append(_row(d, res.summary))
        if figure is None and res.summary.get("overspeed_descent"):
            figure = fig_dir / "fig21_three_stage.png"
            title = f"Three stages, {_mm(d)} mm (breaks pair {rows[-1]['breaks']}): {headline(res.summary)}"
            res.plot(figure)  # written atomically, without pyplot
    return ThreeStageSection(intro=INTRO, rows=rows, figure=figure, figure_title=title)


HEAD = ("design [mm]", "breaks pair", "smallest C_(k+1) - C_k [cm^2]", "simulation", "stage reversal", "peak [mm/s]")
KEYS = ("design", "breaks", "margin", "verdict", "reversal", "peak")
