"""The runs of one tier point at K sub-grid offsets of the walls (analysis/tier/offsets.py), and their spread.

    python -m analysis.study.offset_runs configs --D 0.1 --Wo 1 --n 192 --k 4 --out DIR [--configfile config/config.yaml]
    python -m analysis.study.offset_runs spread RUN.nc [RUN.nc ...] [--out FILE.md]

`configs` writes the K solver configs of the tier run of a point (its resolved-tier config, analysis.study.tier_runs)
at the first K offsets of `offsets.OFFSETS`; run each with `python -m solver run CFG --out RUN.nc`. `spread` groups
run files by point and N: the offsets' mean, standard deviation, range, the runs' median statistical error and the
level's 95 % error (`offsets.level`)."""
import argparse
import json
import os

import xarray as xr
import yaml

from analysis.study import tier_runs
from analysis.study.plan import resolve_study
from analysis.tables.reduce import run_row
from analysis.tier.offsets import offsets, spread


def _configs(a):
    with open(a.configfile) as fh:
        study = resolve_study(yaml.safe_load(fh))
    os.makedirs(a.out, exist_ok=True)
    for i, off in enumerate(offsets(a.k)):
        cfg = tier_runs.config(study, ("base", a.D, a.Wo, a.stiffness), a.n)
        cfg.setdefault("grid", {})["offset"] = list(off)
        path = os.path.join(a.out, f"D~{a.D:g}_Wo~{a.Wo:g}_n~{a.n}_offset~{i}.yaml")
        with open(path, "w") as fh:
            yaml.safe_dump(cfg, fh, sort_keys=False)
        print(path)


def _spread(a):
    rows = []
    for path in a.runs:
        row, _ = run_row(path)
        with xr.open_dataset(path) as ds:
            cfg = json.loads(ds.attrs["config"])
        rows.append({**row, "offset": str(cfg["grid"].get("offset", [0.0, 0.0]))})
    text = spread(rows).to_markdown(index=False, floatfmt=".4f")
    print(text)
    if a.out:
        with open(a.out, "w") as fh:
            fh.write(text + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("configs", help="the K offset configs of one tier run")
    c.add_argument("--D", type=float, required=True)
    c.add_argument("--Wo", type=float, required=True)
    c.add_argument("--stiffness", type=float, default=1.0)
    c.add_argument("--n", type=int, required=True)
    c.add_argument("--k", type=int, default=4)
    c.add_argument("--configfile", default="config/config.yaml")
    c.add_argument("--out", required=True)
    s = sub.add_parser("spread", help="the offsets' spread of run files")
    s.add_argument("runs", nargs="+")
    s.add_argument("--out")
    a = ap.parse_args(argv)
    (_configs if a.cmd == "configs" else _spread)(a)


if __name__ == "__main__":
    main()
