"""The paper's rigs, built in one place: the two-stage rig of §4.1 and the three-stage verification rig.

Every caller that needs one of them (the paper's study, ``dathc init``'s example files, the web
page's rig) builds it here, so a change of the rig is one edit. Everything not given takes its
documented default (``docs/parameters.md``).
"""

from __future__ import annotations

from dathc.model.components.beam import BeamParameters
from dathc.model.components.cylinder import CylinderParameters
from dathc.model.system import CommandProfile, SystemParameters
from dathc.model.tables import THREE_STAGE, case, load_geometry


def paper_rig(diameters: tuple[float, float, float, float], load: str) -> SystemParameters:
    """The paper's two-stage rig (Fig. 5) with a cylinder of these diameters [m] under Table 4's ``load``.

    Parameters
    ----------
    diameters : tuple of 4 float
        d1, d2, d3, d4 [m] (Table 3's columns; any design, not only the table's).
    load : str
        ``"F1"``-``"F4"`` (case-insensitive): the beam's hinge and CG coordinates [m] and weight [N]
        of Tables 2 and 4.

    Raises
    ------
    DesignError
        Diameters the cylinder refuses (nesting, walls); ValueError for a load not in Table 4.
    """
    return SystemParameters(
        cylinder=CylinderParameters(diameters=diameters),
        beam=BeamParameters(**load_geometry(load)),
    )


def paper_system(case_number: int, load: str) -> SystemParameters:
    """The paper's rig with Table 3's design ``case_number`` (1-12) and Table 4's load ``load``."""
    c = case(case_number)
    return paper_rig((c.d1, c.d2, c.d3, c.d4), load)


def three_stage_rig(diameters: tuple[float, ...] | None = None) -> SystemParameters:
    """The three-stage verification rig (:data:`dathc.model.tables.THREE_STAGE`), optionally with
    other diameters [m] (six, outer to inner); everything else is the paper's rig, its barrel hinge
    moved for load F1 and its command lengthened (:class:`dathc.model.tables.ThreeStageRig`)."""
    rig = THREE_STAGE
    times, values = rig.command()
    return SystemParameters(
        cylinder=CylinderParameters(diameters=diameters or rig.diameters, strokes=rig.strokes, masses=rig.masses),
        beam=BeamParameters(**rig.beam_geometry()),
        command=CommandProfile(times=times, values=values),
    )
