"""Paired differences at the resolved tier: a claim that compares two points (or a weighted sum of a few) is
decided on the ladder of their difference, not on the two points' errors summed.

At each grid size N and sub-grid offset k the tier's runs of every point share the grid and the walls' position
against it. So the combination c(N, k) = Σ_j w_j·f_j(U*_j(N, k)) (f_j the identity, or |·| for a claim on
magnitudes) is formed run by run, its level at N is the offsets' mean with their spread in its statistical error
(`analysis.tier.offsets.level`), and its limit and error come from the same least-squares uncertainty as a single
point's (`analysis.verification.uncertainty.estimate`). The part of the grid and offset error the points share
cancels in c; what they do not share stays in its ladder's scatter.

Two terms are not paired and are added with their weights, as the per-point errors add them: each point's dt
error (an upper bound from the convergence study, not a measured difference) and the spread of its finest level's
two realisations, where it has two. Points whose ladders share fewer than two levels give no paired estimate
(None): the claim then falls back to the per-point errors."""
import math

import numpy as np
import pandas as pd

from analysis.tier.offsets import level, offset_index
from analysis.verification import uncertainty

KEYS = ["variant", "D", "Wo", "stiffness"]


def runs_table(rows):
    """The tier's runs as the paired estimate reads them: KEYS, N, offset (index into OFFSETS), mean_u_star,
    stat_error_u_star. `rows`: run rows (a DataFrame or dicts) whose `offset` is an index or the offset as the run's
    config records it; no `offset`: every run at offset 0."""
    df = pd.DataFrame(rows).copy()
    if "variant" not in df:
        df["variant"] = "base"
    if "offset" not in df:
        df["offset"] = 0
    df["offset"] = [int(o) if isinstance(o, (int, np.integer)) else offset_index(o) for o in df.offset]
    return df[KEYS + ["N", "offset", "mean_u_star", "stat_error_u_star"]].astype(
        {"D": float, "Wo": float, "stiffness": float, "N": int, "offset": int})


def _point_runs(runs, key):
    variant, D, Wo, s = key
    m = ((runs.variant == variant) & np.isclose(runs.D, D) & np.isclose(runs.Wo, Wo)
         & np.isclose(runs.stiffness, s))
    return runs[m]


def _point_row(table, key):
    if table is None or not len(table):
        return None
    g = _point_runs(table.assign(variant=table.get("variant", "base")), key)
    return g.iloc[0] if len(g) else None


def combine(runs, terms, table=None):
    """The paired estimate of Σ_j w_j·f_j(U*_j). terms: (key, weight, magnitude) with key = (variant, D, Wo,
    stiffness); runs: `runs_table`; table: the tier's point table (analysis.tier.estimate.table) for each point's
    dt_error and spread_u_star (None: both 0). Returns a dict (value, error, resolution_error, stat_error,
    unpaired_error, levels, level_means, level_stat_errors, offsets) or None when the points share fewer than
    two levels."""
    per = [(_point_runs(runs, key), float(w), bool(mag)) for key, w, mag in terms]
    if any(not len(g) for g, _, _ in per):
        return None
    ns = sorted(set.intersection(*(set(g.N) for g, _, _ in per)))
    levels = []
    for n in ns:
        at = [g[g.N == n].groupby("offset").first() for g, _, _ in per]     # one run per offset
        common = sorted(set.intersection(*(set(a.index) for a in at)))
        if not common:
            continue
        vals = sum(w * (a.loc[common, "mean_u_star"].abs() if mag else a.loc[common, "mean_u_star"]).values
                   for a, (_, w, mag) in zip(at, per))
        errs = np.sqrt(sum((w * a.loc[common, "stat_error_u_star"].values) ** 2 for a, (_, w, _) in zip(at, per)))
        levels.append((n, level(vals, errs)))
    if len(levels) < 2:
        return None
    ns = np.array([n for n, _ in levels])
    means = np.array([lv["mean"] for _, lv in levels])
    errs = np.array([lv["error"] for _, lv in levels])
    u = uncertainty.estimate(ns, means, errs)
    unpaired = 0.0
    for (key, w, _) in terms:
        row = _point_row(table, key)
        if row is not None:
            unpaired += abs(float(w)) * (float(row.get("dt_error", 0.0)) + float(row.get("spread_u_star", 0.0)))
    return {"value": u["value"], "error": u["error"] + unpaired, "resolution_error": u["band"],
            "stat_error": u["stat_error"], "unpaired_error": unpaired, "model": u["model"],
            "levels": "/".join(str(int(n)) for n in ns), "offsets": "/".join(str(lv["offsets"]) for _, lv in levels),
            "level_means": "/".join(f"{x:+.4f}" for x in means),
            "level_stat_errors": "/".join(f"{x:.4f}" if math.isfinite(x) else "nan" for x in errs)}


def provider(runs, table=None):
    """A callable terms -> `combine(runs, terms, table)`, as `analysis.verdicts.claims.evaluate(paired=...)`
    takes it. runs: run rows (see `runs_table`)."""
    rt = runs_table(runs)
    return lambda terms: combine(rt, terms, table)
