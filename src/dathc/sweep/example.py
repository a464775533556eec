"""The commented example sweep file that ``dathc init --sweep PATH`` writes."""

from __future__ import annotations

EXAMPLE = """\
# dathc sweep file: many runs of one erecting system (docs/sweep.md).
# Run:  dathc sweep {name} --out store
#       then  python -c "import pandas; print(pandas.read_parquet('store/results'))"
# base = "rig.toml"          # a system file, relative to this file; left out: the paper's rig
method = "lhs"               # grid | random | lhs | sobol (scipy.stats.qmc) | saltelli (SALib)
samples = 8                  # runs drawn (random / lhs / sobol); saltelli: base points, a power of two,
                             # runs = samples x (factors + 2), and summarize gives Sobol' indices
seed = 7                     # the same seed draws the same runs

[factors]                    # any key of a system file, in engineering units
"beam.G" = {{ low = "40 kN", high = "80 kN" }}                             # a range
"cylinder.d2" = {{ values = ["180 mm", "190 mm", "200 mm"] }}              # a discrete choice
"cylinder.coulomb_friction" = {{ distribution = "normal", mean = "3 kN", sd = "0.4 kN" }}
# "counterbalance.p_mk" = {{ distribution = "uniform", low = "18 MPa", high = "23 MPa" }}
# "cylinder.diameters[3]" = {{ series = "GB/T 2348", low = "100 mm", high = "140 mm" }}

[scenario]                   # optional overrides of the base
t_end = "100 s"
"""


def example_sweep_text(name: str = "sweep.toml") -> str:
    """The example sweep file, its "Run:" line naming ``name``."""
    return EXAMPLE.format(name=name)
