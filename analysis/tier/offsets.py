"""Sub-grid positions of the structure (grid.offset, in cells): a fixed quasi-random set, and the spread of a
point's mean U* over them at one grid size.

IB delta kernels are only nearly translation-invariant (Bao, Kaiser, Kaye & Peskin 2016), so where the walls sit
inside a cell moves a mean by an amount that does not shrink smoothly with N. Treating the position as a random
variable, a level's value is the mean over K offsets and the offsets' spread is a measured scatter.

    python -m analysis.tier.offsets configs --D 0.1 --Wo 1 --n 192 --k 4 --out DIR [--configfile config/config.yaml]
    python -m analysis.tier.offsets spread RUN.nc [RUN.nc ...] [--out FILE.md]

`configs` writes the K solver configs of the tier run of a point (its resolved-tier config, analysis.study.tier_runs)
at the first K offsets of `OFFSETS`; run each with `python -m solver run CFG --out RUN.nc`. `spread` groups run
files by point and N and gives the offsets' mean, standard deviation, range and standard error beside the runs'
statistical errors."""
import argparse
import math
import os

import numpy as np
import pandas as pd
import yaml


def halton(i, base):
    """The i-th (1-based) element of van der Corput's sequence in `base`."""
    f, x = 1.0, 0.0
    while i > 0:
        f /= base
        x += f * (i % base)
        i //= base
    return x


# offset 0 first (the unshifted run: the default study's own file at the default N), then Halton (2, 3) points in
# [0, 1)² cells: any K of them fill the cell evenly, and a run at K is a prefix of one at K + 1
OFFSETS = [(0.0, 0.0)] + [(round(halton(i, 2), 6), round(halton(i, 3), 6)) for i in range(1, 16)]


def offsets(k):
    """The first k sub-grid offsets (x, y) in cells."""
    if not 1 <= k <= len(OFFSETS):
        raise ValueError(f"offsets: k must be in [1, {len(OFFSETS)}] (got {k})")
    return OFFSETS[:k]


def level(means, stat_errors):
    """A level from its K offsets' runs: the offset mean, and its 95 % half-width from the offsets' spread
    (t(0.975, K−1)·s/√K; with one offset, the run's own statistical error) and the runs' statistical errors
    (their root-mean-square over √K: the mean of K independent runs)."""
    from scipy import stats
    m, e = np.asarray(means, float), np.asarray(stat_errors, float)
    k = len(m)
    stat = float(np.sqrt(np.mean(e**2) / k))
    if k == 1:
        return {"mean": float(m[0]), "offset_sd": math.nan, "error": float(e[0]), "offsets": 1}
    sd = float(np.std(m, ddof=1))
    spread95 = float(stats.t.ppf(0.975, k - 1) * sd / math.sqrt(k))
    return {"mean": float(m.mean()), "offset_sd": sd, "error": math.hypot(spread95, stat), "offsets": k}


def spread(rows):
    """rows: dicts with D, Wo, stiffness, N, offset, mean_u_star, stat_error_u_star (one per run). One row per
    point and N: the offsets' mean, standard deviation, range, and the runs' median statistical error."""
    df = pd.DataFrame(rows)
    out = []
    for (D, Wo, s, n), g in df.groupby(["D", "Wo", "stiffness", "N"]):
        lv = level(g.mean_u_star, g.stat_error_u_star)
        out.append({"D": D, "Wo": Wo, "stiffness": s, "N": n, "offsets": len(g), "mean": lv["mean"],
                    "offset_sd": lv["offset_sd"], "range": float(np.ptp(g.mean_u_star)),
                    "median_stat_error": float(np.median(g.stat_error_u_star)), "level_error95": lv["error"],
                    "values": " / ".join(f"{x:+.4f}" for x in g.sort_values("offset").mean_u_star)})
    return pd.DataFrame(out)


def _configs(a):
    from analysis.study.plan import resolve_study
    from analysis.study import tier_runs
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
    import json
    import xarray as xr
    from analysis.tables.reduce import run_row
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
