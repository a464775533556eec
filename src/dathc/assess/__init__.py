"""One safety verdict for a rig: the constraint, the envelope criterion, the nominal simulation and a
Monte Carlo over what the engineer does not know (``dathc assess``).

Modules: :mod:`~dathc.assess.verdict` (the levels and the evidence), :mod:`~dathc.assess.uncertainty`
(the uncertainty file and the Monte Carlo), :mod:`~dathc.assess.proof` (the envelope's proof at
scale against the simulation).
"""
