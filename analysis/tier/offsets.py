"""Sub-grid positions of the structure (grid.offset, in cells): a fixed quasi-random set, and the spread of a
point's mean U* over them at one grid size.

IB delta kernels are only nearly translation-invariant (Bao, Kaiser, Kaye & Peskin 2016), so where the walls sit
inside a cell moves a mean by an amount that does not shrink smoothly with N. Treating the position as a random
variable, a level's value is the mean over K offsets and the offsets' spread is a measured scatter.

The runs of one point at K offsets, and their spread: `python -m analysis.study.offset_runs` (analysis/study/)."""
import math

import numpy as np
import pandas as pd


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


def offset_index(offset):
    """The index in OFFSETS of an offset (a pair, or its str as a run file's config records it); -1 if none."""
    pair = tuple(round(float(x), 6) for x in str(offset).strip("[]() ").split(","))
    return OFFSETS.index(pair) if pair in OFFSETS else -1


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
    point and N: the offsets' mean, standard deviation, range, the runs' median statistical error, the level's 95 %
    error, and the values in the order of OFFSETS."""
    df = pd.DataFrame(rows)
    out = []
    for (D, Wo, s, n), g in df.groupby(["D", "Wo", "stiffness", "N"]):
        lv = level(g.mean_u_star, g.stat_error_u_star)
        out.append({"D": D, "Wo": Wo, "stiffness": s, "N": n, "offsets": len(g), "mean": lv["mean"],
                    "offset_sd": lv["offset_sd"], "range": float(np.ptp(g.mean_u_star)),
                    "median_stat_error": float(np.median(g.stat_error_u_star)), "level_error95": lv["error"],
                    "values": " / ".join(f"{x:+.4f}" for x in g.assign(i=g.offset.map(offset_index))
                                         .sort_values("i").mean_u_star)})
    return pd.DataFrame(out)
