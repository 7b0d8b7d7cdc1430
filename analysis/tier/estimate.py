"""The resolved tier: every point at several grid sizes on a geometric ladder, a resolved value per point from
its own levels, and the paper's claims decided from those values beside the default tier's.

The per-point rule (`estimate`): the grid-convergence index of Roache, by the procedure of Celik et al. 2008
(`analysis/verification/gci.py`: the observed order from the finest three levels; Fs = 1.25 when they are monotone and the
order is plausible, Fs = 3 at the formal order otherwise, or with two levels; *validated* only when a fourth,
coarser level's estimate has the finest level inside its band). The resolved value is the finest level; its
error is

    error_u_star = GCI band + dt error + the statistical errors of the levels the band used
                   (+ the spread of the finest level's two realisations, where it has two)

The dt error is the point's nearest convergence case's dt-path error at the default N (the convergence study's
`dt` path: `analysis.verification.errors.dt_error`), an upper bound at the finer levels, whose auto dt is smaller. The
statistical error of a level is its periodicity residual (periodic runs) or its batch-means half-width. Where the
finest level has a second realisation (`resolved.replicate`: the `fine` points, from a perturbed initial wall),
their spread is added, and a point whose two realisations disagree beyond their statistical errors is marked
reproducible = 0, so the claims it decides stay open (`realisations`)."""
import math

import numpy as np
import pandas as pd

from analysis.verification.gci import FS_THREE, gci

GCI_VALIDATED, GCI_THREE, GCI_OTHER = "GCI validated", "GCI, not validated", "GCI, Fs 3"
TIER_MAX_WO, CHAOTIC_MIN_WO = 3.0, 10.0     # the periodic regime the tier refines (resolved.Wo <= this), the chaotic one


def estimate(ns, means, stat_errors=0.0, dt_error=0.0):
    """Resolved value of one point from its levels (grid sizes `ns`, their mean U*, their statistical errors:
    one per level, or one number for all): the `analysis.verification.gci.gci` dict plus branch (GCI_VALIDATED: Fs 1.25 and
    a level it did not use confirmed it; GCI_THREE: Fs 1.25, nothing left to confirm it; GCI_OTHER: Fs 3),
    resolution_error (the GCI band), dt_error, stat_error (the levels used) and error (their sum)."""
    order = np.argsort(np.asarray(ns, float))
    stat = np.broadcast_to(np.asarray(stat_errors, float), (len(order),))[order]
    g = gci(np.asarray(ns, float)[order], np.asarray(means, float)[order])
    g["branch"] = (GCI_OTHER if g["fs"] != FS_THREE else GCI_VALIDATED if g["validated"] else GCI_THREE)
    g["resolution_error"] = g["band"]
    g["dt_error"] = float(dt_error)             # NaN (no convergence case bounds the point): error unknown
    g["stat_error"] = float(np.sum(stat[-g["levels_used"]:]))
    g["error"] = g["resolution_error"] + g["dt_error"] + g["stat_error"]
    return g


def realisations(fine, replicate):
    """The finest level's two realisations (`fine`: its run row; `replicate`: the row of the same point, N and
    config from a perturbed initial wall, or None). Returns replicate_mean_u_star, replicate_stat_error_u_star,
    spread_u_star (|difference|, added to the point's error) and reproducible: 1 if the two intervals (mean ±
    statistical error) overlap, 0 if not (the point is not periodic at that N: its claims stay open), -1 with
    one realisation, as the default tier marks its Wo >= 10 points (analysis/verification/errors.py)."""
    if replicate is None:
        return {"replicate_mean_u_star": math.nan, "replicate_stat_error_u_star": math.nan,
                "spread_u_star": 0.0, "reproducible": -1}
    m1, e1 = float(fine["mean_u_star"]), float(fine["stat_error_u_star"])
    m2, e2 = float(replicate["mean_u_star"]), float(replicate["stat_error_u_star"])
    gap = abs(m1 - m2)
    known = all(np.isfinite([m1, e1, m2, e2]))
    return {"replicate_mean_u_star": m2, "replicate_stat_error_u_star": e2, "spread_u_star": gap,
            "reproducible": int(gap <= e1 + e2) if known else -1}


def table(rows, replicates=(), dt_errors=None):
    """rows: one per run of the tier (analysis.tables.reduce.run_row dicts, with N); replicates: rows of second
    realisations (same point and N, perturbed initial wall). Returns one row per point: the finest level's row
    (its waveform measures) with mean_u_star / error_u_star replaced by the resolved value, plus levels,
    level_means, level_stat_errors, branch, order, resolution_error, cells_across_tube of the finest level,
    n_finest, and the finest level's realisations (`realisations`; their spread is added to error_u_star).
    dt_errors: callable (D, Wo) -> the point's dt error (None: 0)."""
    df = pd.DataFrame(rows)
    reps = {(r.get("variant", "base"), float(r["D"]), float(r["Wo"]), float(r["stiffness"]), int(r["N"])): r
            for r in replicates}
    if "variant" not in df:
        df["variant"] = "base"
    out = []
    for (variant, D, Wo, s), g in df.groupby(["variant", "D", "Wo", "stiffness"]):
        g = g.sort_values("N")
        fine = g.iloc[-1].to_dict()
        dt = dt_errors(float(D), float(Wo)) if dt_errors else 0.0
        e = estimate(g.N.values, g.mean_u_star.values, g.stat_error_u_star.values, dt)
        rep = realisations(fine, reps.get((variant, float(D), float(Wo), float(s), int(fine["N"]))))
        fine.update({"variant": variant, "finest_mean_u_star": fine["mean_u_star"], "mean_u_star": e["value"],
                     "error_u_star": e["error"] + rep["spread_u_star"], "resolution_error": e["resolution_error"],
                     "branch": e["branch"], "fs": e["fs"], "dt_error": e["dt_error"], "stat_error": e["stat_error"],
                     "order": e["order"], "extrapolated": e["extrapolated"], "checks": e["checks"],
                     "check_gap": e["check_gap"], "check_band": e["check_band"],
                     "n_finest": int(g.N.iloc[-1]), "levels": "/".join(str(int(n)) for n in g.N),
                     "level_means": "/".join(f"{x:+.4f}" for x in g.mean_u_star),
                     "level_stat_errors": "/".join(f"{x:.4f}" for x in g.stat_error_u_star), **rep})
        out.append(fine)
    return pd.DataFrame(out).sort_values(["variant", "Wo", "D", "stiffness"]).reset_index(drop=True)


def third_beat_mean(beat_means):
    """The mean U* of a run's third beat: where the former tier (3 fixed beats, the last one's mean) stopped."""
    return float(beat_means[2]) if len(beat_means) >= 3 else math.nan
