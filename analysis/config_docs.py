"""Write config/README.md from the two schemas (workflow keys and solver keys): `python -m analysis.config_docs`."""
import os
import sys

import yaml

from solver.config import keys_markdown

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HEADER = """# Configuration

A study config (`config/config.yaml`, `config/paper.yaml`, `config/smoke.yaml`) has the workflow keys below;
its `base` section is a solver config (the solver keys further down), shared by every run, to which each sweep
point adds `scene.D`, `scene.womersley` and `scene.stiffness`. `snakemake` validates the study config against
`workflow/schemas/config.schema.yaml` and every run's solver config against the solver schema before any job
starts. This file is generated: `python -m analysis.config_docs`.

Units: the racetrack is non-dimensional. Box side L = 1, ρ = 1, one beat (1/f) is one time unit; M, L, T in the
units column are mass, length and time in those units; "FHN" units are the FitzHugh-Nagumo cable's own.

## Adding a grid

Add a named sweep under `sweeps:` (any lists of D, Wo, stiffness). The union of all sweeps is simulated once per
point; points that already have `results/runs/<point>.nc` are not rerun. Per-point changes of any solver key go
under `overrides:` (`match` some axis values, `set` dotted keys).

## Workflow keys
"""


def workflow_rows(schema, prefix=""):
    rows = []
    for k, v in schema.get("properties", {}).items():
        key = prefix + k
        rows.append(f"| `{key}` | {v.get('description', '')} | `{v.get('default', '')}` |")
        if v.get("type") == "object" and "properties" in v:
            rows += workflow_rows(v, key + ".")
    return rows


def text():
    schema = yaml.safe_load(open(os.path.join(ROOT, "workflow", "schemas", "config.schema.yaml")))
    rows = ["| key | meaning | default |", "|---|---|---|"] + workflow_rows(schema)
    rows.append("| `sweeps.<name>.D`, `.Wo`, `.stiffness` | lists of FHN diffusivity, Womersley number, stiffness "
                "multiplier; the sweep is their product | |")
    return HEADER + "\n".join(rows) + "\n\n## Solver keys\n\n" + keys_markdown() + "\n"


if __name__ == "__main__":
    out = os.path.join(ROOT, "config", "README.md")
    with open(out, "w") as fh:
        fh.write(text())
    print(f"wrote {out}", file=sys.stderr)
