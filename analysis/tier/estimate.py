"""The resolved tier: every point at several grid sizes, a resolved value per point from its own levels, and the
paper's claims decided from those values beside the default tier's.

A level is one grid size N. Where the tier runs K sub-grid positions of the walls (`resolved.offsets`,
analysis/tier/offsets.py), the level's value is their mean and its statistical error combines their spread and
the runs' own errors (`offsets.level`); with one, it is the run's mean and statistical error (its periodicity
residual, batch-means half-width, or the decay of its beat means when it stopped before the periodic state).

The per-point rule (`estimate`): the least-squares uncertainty of Eça & Hoekstra 2014 adapted to a first-order
method (analysis/verification/uncertainty.py: fits of φ₀ + αh^p, αh, αh², α₁h + α₂h², the largest error of the
models the data cannot reject; with two or three levels Fs = 3 at the formal order), whose stated error holds
the converged value in >= 95 % of synthetic ladders (`python -m analysis.verification.coverage`). The resolved
value is the finest level; its error is

    error_u_star = uncertainty U (resolution and statistical parts) + dt error
                   (+ the spread of the finest level's two realisations, where it has two)

The dt error is the point's nearest convergence case's dt-path error at the default N (the convergence study's
`dt` path: `analysis.verification.errors.dt_errors`), an upper bound at the finer levels, whose auto dt is
smaller. Where the finest level has a second realisation (`resolved.replicate`, from a perturbed initial wall),
their spread is added, and a point whose two realisations disagree beyond their statistical errors is marked
reproducible = 0, so the claims it decides stay open (`realisations`). A point carries its least periodic
level's flag: one level that did not reach the periodic state marks the whole point."""
import math

import numpy as np
import pandas as pd

from analysis.tier.offsets import level
from analysis.verification import uncertainty

TIER_MAX_WO, CHAOTIC_MIN_WO = 3.0, 10.0     # the periodic regime the tier refines (resolved.Wo <= this), the chaotic one


def estimate(ns, means, stat_errors=0.0, dt_error=0.0):
    """Resolved value of one point from its levels (grid sizes `ns`, their mean U*, their 95 % statistical
    errors: one per level, or one number for all): the `analysis.verification.uncertainty.estimate` dict plus
    resolution_error (its non-statistical part), dt_error and error (the sum of all three)."""
    u = uncertainty.estimate(ns, means, stat_errors)
    u["resolution_error"] = u["band"]
    u["dt_error"] = float(dt_error)             # NaN (no convergence case bounds the point): error unknown
    u["error"] = u["error"] + u["dt_error"]
    return u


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


def levels_of(g):
    """One row per grid size of a point's runs (`g`: its run rows, with an `offset` column where the tier ran
    several sub-grid positions): N, mean, stat_error, offsets, offset_sd, and the least periodic run's flag."""
    out = []
    for n, r in g.groupby("N"):
        lv = level(r.mean_u_star, r.stat_error_u_star)
        out.append({"N": int(n), "mean": lv["mean"], "stat_error": lv["error"], "offsets": lv["offsets"],
                    "offset_sd": lv["offset_sd"], "periodic": float(r.periodic_tolerance_met.min()),
                    "unknown": unknown_runs(int(n), r)})
    return pd.DataFrame(out).sort_values("N")


def unknown_runs(n, runs):
    """The runs of one level whose statistical error is unknown (NaN: they stopped before the periodic state and
    their beat means do not decay geometrically, analysis/runs/beats.decay_error), as 'N=n' or 'N=n offset k'
    joined by ', '; '' when every run's error is known. One such run leaves the level's, and so the point's,
    error unknown: the point stays open."""
    bad = runs[~np.isfinite(runs.stat_error_u_star.astype(float))]
    if not len(bad):
        return ""
    if "offset" not in bad or len(runs) == 1:
        return f"N={n}"
    from analysis.tier.offsets import offset_index
    index = (lambda o: int(o) if isinstance(o, (int, np.integer)) else offset_index(o))
    return ", ".join(f"N={n} offset {index(o)}" for o in bad.offset)


def table(rows, replicates=(), dt_errors=None):
    """rows: one per run of the tier (analysis.tables.reduce.run_row dicts, with N, and `offset` where several
    sub-grid positions ran); replicates: rows of second realisations (same point and N, perturbed initial wall).
    Returns one row per point: the finest level's first run's row (its waveform measures) with mean_u_star /
    error_u_star replaced by the resolved value, plus levels, level_means, level_stat_errors, level_offset_sd,
    offsets, model, fs, order, resolution_error, n_finest, periodic_tolerance_met (the least periodic level's),
    unknown_runs (the runs whose statistical error is unknown, which leave the point's error unknown: open),
    and the finest level's realisations (`realisations`; their spread is added to error_u_star).
    dt_errors: callable (D, Wo) -> the point's dt error (None: 0)."""
    df = pd.DataFrame(rows)
    reps = {(r.get("variant", "base"), float(r["D"]), float(r["Wo"]), float(r["stiffness"]), int(r["N"])): r
            for r in replicates}
    if "variant" not in df:
        df["variant"] = "base"
    out = []
    for (variant, D, Wo, s), g in df.groupby(["variant", "D", "Wo", "stiffness"]):
        lv = levels_of(g)
        fine = g[g.N == g.N.max()].iloc[0].to_dict()
        dt = dt_errors(float(D), float(Wo)) if dt_errors else 0.0
        e = estimate(lv.N.values, lv["mean"].values, lv.stat_error.values, dt)
        rep = realisations({**fine, "mean_u_star": lv["mean"].iloc[-1], "stat_error_u_star": lv.stat_error.iloc[-1]},
                           reps.get((variant, float(D), float(Wo), float(s), int(fine["N"]))))
        fine.update({"variant": variant, "finest_mean_u_star": lv["mean"].iloc[-1], "mean_u_star": e["value"],
                     "error_u_star": e["error"] + rep["spread_u_star"], "resolution_error": e["resolution_error"],
                     "model": e["model"], "fs": e["fs"], "dt_error": e["dt_error"], "stat_error": e["stat_error"],
                     "order": e["order"], "checks": e["checks"], "periodic_tolerance_met": lv.periodic.min(),
                     "n_finest": int(lv.N.iloc[-1]), "levels": "/".join(str(n) for n in lv.N),
                     "offsets": "/".join(str(k) for k in lv.offsets),
                     "level_means": "/".join(f"{x:+.4f}" for x in lv["mean"]),
                     "level_stat_errors": "/".join(f"{x:.4f}" for x in lv.stat_error),
                     "level_offset_sd": "/".join("—" if math.isnan(x) else f"{x:.4f}" for x in lv.offset_sd),
                     "unknown_runs": ", ".join(x for x in lv.unknown if x), **rep})
        out.append(fine)
    return pd.DataFrame(out).sort_values(["variant", "Wo", "D", "stiffness"]).reset_index(drop=True)


def third_beat_mean(beat_means):
    """The mean U* of a run's third beat: where the former tier (3 fixed beats, the last one's mean) stopped."""
    return float(beat_means[2]) if len(beat_means) >= 3 else math.nan
