"""Write config/README.md from the one schema system (solver.schema.Spec trees): the study keys
(analysis.study.plan.STUDY) and the solver keys (solver.config): `python -m analysis.study.config_docs`."""
import os
import sys

from analysis.study.plan import STUDY
from solver.config import keys_markdown, walk

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))   # the repository
HEADER = """# Configuration

A study config (`config/config.yaml`, `config/paper.yaml`, `config/smoke.yaml`, `config/ciona.yaml`) has the
workflow keys below; its `base` section is a solver config (the solver keys further down), shared by every run,
to which each sweep point adds `scene.D`, `scene.womersley` and `scene.stiffness`. Both kinds of keys are declared in one schema
system (`Spec` trees: `analysis/study/plan.py` for the study, `solver/config.py` and each scene for the solver);
`snakemake` resolves the study config (`workflow/rules/common.smk`: every default filled, a bad key refused with
its name and allowed range) and every run's solver config before any job starts. This file is generated:
`python -m analysis.study.config_docs`.

Units: the racetrack is non-dimensional. Box side L = 1, ρ = 1, one beat (1/f) is one time unit; M, L, T in the
units column are mass, length and time in those units; "FHN" units are the FitzHugh-Nagumo cable's own. The keys
take any consistent units: `config/ciona.yaml` (the Ciona model of Waldrop & Miller's C code) is in SI
(m, s, kg, per metre of depth; `grid.length` 0.015, `scene.frequency` 0.554, so `time.t_end` is in seconds and
Wo sets μ through d, f and ρ as given); its parameters against the C code's: solver/README.md.

## Adding a grid

Add a named sweep under `sweeps:` (any lists of D, Wo, stiffness). The union of all sweeps is simulated once per
point; points that already have `results/runs/<point>.nc` are not rerun. Per-point changes of any solver key go
under `overrides:` (`match` some axis values, `set` dotted keys).

## Workflow keys
"""


def text():
    rows = ["| key | meaning | default | allowed |", "|---|---|---|---|"]
    rows += [f"| `{key}` | {v.desc} | `{v.default!r}` | {v.range_text()} |" for key, v in walk(STUDY)]
    return HEADER + "\n".join(rows) + "\n\n## Solver keys\n\n" + keys_markdown() + "\n"


if __name__ == "__main__":
    out = os.path.join(ROOT, "config", "README.md")
    with open(out, "w") as fh:
        fh.write(text())
    print(f"wrote {out}", file=sys.stderr)
