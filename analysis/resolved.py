"""The resolved tier: every point at several grid sizes on a geometric ladder, a resolved value per point from
its own levels, and the paper's claims decided from those values beside the default tier's.

The per-point rule (`estimate`), on the levels' mean U* sorted by N (ratio r between neighbours):

1. *Richardson, validated.* With three or more levels, the finest three (a, b, c) give an observed order
   p = log((a − b)/(b − c)) / log r and the limit c + (c − b)/(r^p − 1) when the sequence is monotone and
   0 < p <= MAX_ORDER (`analysis.convergence.richardson`); its error is SAFETY · |limit − c| (Roache's
   grid-convergence index with the three-grid factor 1.25). It is trusted only if a level it did not use
   confirms it: the same estimate made without the finest level (from the three levels below it, or, with
   only two below it, with the IB method's formal order ASSUMED_ORDER = 1) must have the finest level inside
   its error band SAFETY · |its limit − its finest level|.
2. *Finest level* otherwise (two levels, a non-monotone sequence, an implausible order, or a coarser
   estimate the finest level falls outside of): the finest level's mean, with the last difference |b − c|
   as its error.

The statistical error of the finest level (its periodicity residual or batch-means half-width) is added in
both branches, so `error_u_star` = resolution error + statistical error as at the default tier. Where the finest
level has a second realisation (`resolved.replicate`: the `fine` points, from a perturbed initial wall), their
spread is added too, and a point whose two realisations disagree beyond their statistical errors is marked
reproducible = 0, so the claims it decides stay open (`realisations`)."""
import math

import numpy as np
import pandas as pd

from . import claims
from .convergence import richardson

SAFETY = 1.25                 # Roache's factor for a three-grid study with the observed order
ASSUMED_ORDER = 1.0           # formal order of the IB method (regularised delta), for a two-level check
RICHARDSON, FINEST = "richardson (validated)", "finest level"
TIER_MAX_WO, CHAOTIC_MIN_WO = 3.0, 10.0     # the periodic regime the tier refines (resolved.Wo <= this), the chaotic one
REGIMES = {f"Wo <= {TIER_MAX_WO:g}": lambda t: t[t.Wo <= TIER_MAX_WO + 1e-9],
           f"Wo >= {CHAOTIC_MIN_WO:g}": lambda t: t[t.Wo >= CHAOTIC_MIN_WO - 1e-9]}


def estimate(ns, means, stat_error=0.0):
    """Resolved value of one point from its levels (grid sizes `ns`, their mean U*): a dict with value, error
    (resolution + `stat_error`, the finest level's), resolution_error, branch, order, and check (the coarser
    extrapolation's limit and band the finest level was tested against; NaN when there was none)."""
    order = np.argsort(ns)
    ns, m = np.asarray(ns, float)[order], np.asarray(means, float)[order]
    if len(m) < 2:
        raise ValueError("a resolved point needs at least two levels")
    ratios = ns[1:] / ns[:-1]
    if not np.allclose(ratios, ratios[0]):
        raise ValueError(f"levels {ns.astype(int).tolist()} are not a geometric ladder")
    r = float(ratios[0])
    out = {"branch": FINEST, "value": m[-1], "resolution_error": abs(m[-1] - m[-2]), "order": math.nan,
           "check_value": math.nan, "check_band": math.nan}
    if len(m) >= 3:
        if len(m) >= 4:
            p_old, old = richardson(list(m[:-1]), r)
        else:
            p_old, old = ASSUMED_ORDER, m[-2] + (m[-2] - m[-3]) / (r**ASSUMED_ORDER - 1)
        p, new = richardson(list(m), r)
        if np.isfinite(p_old):
            band = SAFETY * abs(old - m[-2])
            out.update(check_value=old, check_band=band)
            if np.isfinite(p) and abs(m[-1] - old) <= band:
                out.update(branch=RICHARDSON, value=new, resolution_error=SAFETY * abs(new - m[-1]), order=p)
    out["error"] = out["resolution_error"] + float(stat_error)
    return out


def realisations(fine, replicate):
    """The finest level's two realisations (`fine`: its run row; `replicate`: the row of the same point, N and
    config from a perturbed initial wall, or None). Returns replicate_mean_u_star, replicate_stat_error_u_star,
    spread_u_star (|difference|, added to the point's error) and reproducible: 1 if the two intervals (mean ±
    statistical error) overlap, 0 if not (the point is not periodic at that N: its claims stay open), -1 with
    one realisation, as the default tier marks its Wo >= 10 points (analysis/errors.py)."""
    if replicate is None:
        return {"replicate_mean_u_star": math.nan, "replicate_stat_error_u_star": math.nan,
                "spread_u_star": 0.0, "reproducible": -1}
    m1, e1 = float(fine["mean_u_star"]), float(fine["stat_error_u_star"])
    m2, e2 = float(replicate["mean_u_star"]), float(replicate["stat_error_u_star"])
    gap = abs(m1 - m2)
    known = all(np.isfinite([m1, e1, m2, e2]))
    return {"replicate_mean_u_star": m2, "replicate_stat_error_u_star": e2, "spread_u_star": gap,
            "reproducible": int(gap <= e1 + e2) if known else -1}


def table(rows, replicates=()):
    """rows: one per run of the tier (analysis.reduce.run_row dicts, with N); replicates: rows of second
    realisations (same point and N, perturbed initial wall). Returns one row per point: the finest level's row
    (its waveform measures) with mean_u_star / error_u_star replaced by the resolved value, plus levels,
    level_means, level_stat_errors, branch, order, resolution_error, cells_across_tube of the finest level,
    n_finest, and the finest level's realisations (`realisations`; their spread is added to error_u_star)."""
    df = pd.DataFrame(rows)
    reps = {(float(r["D"]), float(r["Wo"]), float(r["stiffness"]), int(r["N"])): r for r in replicates}
    out = []
    for (D, Wo, s), g in df.groupby(["D", "Wo", "stiffness"]):
        g = g.sort_values("N")
        fine = g.iloc[-1].to_dict()
        e = estimate(g.N.values, g.mean_u_star.values, fine["stat_error_u_star"])
        rep = realisations(fine, reps.get((float(D), float(Wo), float(s), int(fine["N"]))))
        fine.update({"variant": "base", "finest_mean_u_star": fine["mean_u_star"], "mean_u_star": e["value"],
                     "error_u_star": e["error"] + rep["spread_u_star"], "resolution_error": e["resolution_error"],
                     "branch": e["branch"],
                     "order": e["order"], "check_value": e["check_value"], "check_band": e["check_band"],
                     "n_finest": int(g.N.iloc[-1]), "levels": "/".join(str(int(n)) for n in g.N),
                     "level_means": "/".join(f"{x:+.4f}" for x in g.mean_u_star),
                     "level_stat_errors": "/".join(f"{x:.4f}" for x in g.stat_error_u_star), **rep})
        out.append(fine)
    return pd.DataFrame(out).sort_values(["Wo", "D"]).reset_index(drop=True)


def verdicts(default, resolved):
    """Per claim: the verdict at the default tier (all Wo and per regime) and at the resolved tier (per regime
    it covers), with the resolved tier's deciding numbers. Columns: claim, default, default Wo <= 3,
    default Wo >= 10, resolved Wo <= 3, resolved_deciding, changed."""
    base = claims.evaluate(default)[["claim", "verdict"]].rename(columns={"verdict": "default"})
    for name, sel in REGIMES.items():
        v = claims.evaluate(sel(default))[["claim", "verdict", "deciding"]]
        base = base.merge(v.rename(columns={"verdict": f"default {name}", "deciding": f"_d {name}"}), on="claim")
    res = claims.evaluate(REGIMES["Wo <= 3"](resolved))
    base = base.merge(res[["claim", "verdict", "deciding"]].rename(
        columns={"verdict": "resolved Wo <= 3", "deciding": "resolved_deciding"}), on="claim")
    base["covered"] = [covers(d) for d in base.resolved_deciding]
    covered = base.covered
    base["changed"] = covered & (base["default Wo <= 3"] != base["resolved Wo <= 3"])
    return base


def covers(deciding):
    """Whether a claim's deciding text used any run of the table (not only 'missing' / 'run missing' parts)."""
    if deciding.startswith(("missing column", "no runs", "no ")):
        return False
    return any("missing" not in part for part in deciding.split("; "))


def changed_sentence(v):
    """One computed sentence: which Wo <= 3 verdicts the resolved tier changed, and the numbers why."""
    ch = v[v.changed]
    cov = v[v.covered]
    if not len(cov):
        return "The resolved tier covers none of the claims."
    if not len(ch):
        return (f"At Wo <= 3 the resolved tier changes none of the {len(cov)} verdicts it can test "
                f"({', '.join(cov.claim)}).")
    parts = [f"{r.claim} ({r['default Wo <= 3']} -> {r['resolved Wo <= 3']}: {r.resolved_deciding})"
             for _, r in ch.iterrows()]
    return (f"At Wo <= 3 the resolved tier changes {len(ch)} of the {len(cov)} verdicts it can test: "
            + "; ".join(parts) + ".")


def moved(default, resolved):
    """Per point of the tier: default-tier mean ± error against the resolved value ± error, and whether the two
    intervals overlap (a point whose default value the resolution moved beyond both errors: overlap 0)."""
    d = default[(default.get("variant", "base") == "base") & np.isclose(default.stiffness, 1.0)]
    m = resolved.merge(d[["D", "Wo", "stiffness", "mean_u_star", "error_u_star"]], on=["D", "Wo", "stiffness"],
                       how="left", suffixes=("", "_default"))
    gap = (m.mean_u_star - m.mean_u_star_default).abs()
    m["overlap"] = np.where(m.error_u_star_default.notna(),
                            (gap <= m.error_u_star + m.error_u_star_default).astype(int), -1)
    m["sign_known"] = (m.mean_u_star.abs() > m.error_u_star).astype(int)
    return m
