"""results/resolved.md: the resolved tier's report section, every number computed from its runs and tables.

`markdown(default, table, runs, study, square=None)`: default = the default tier's mean_velocity table, table =
analysis.resolved.table, runs = one row per tier run (analysis.reduce.run_row), study = the resolved study config
(analysis.study.resolve_study; its `resolved:` section is the tier's), square = rows of the square-box runs of
`resolved.square_check` at the same N and beats (rule resolved_square_run), for the box check. Every run config
it costs is built by analysis.study.resolved_keys, as the workflow builds the tier's runs."""
import math
import re

import numpy as np
import pandas as pd

from . import claims, cost, resolved
from .grid import run_config
from .study import next_rung, resolved_keys


def _pm(v, e):
    return f"{v:+.3f} ± {e:.3f}" if np.isfinite(e) else f"{v:+.3f} ± ?"


def _points(v, claim):
    """(D, Wo) points of the resolved tier's comparisons that stayed within errors, from the deciding text."""
    pts = set()
    for part in v.loc[v.claim == claim, "resolved_deciding"].iloc[0].split("; "):
        if "[within errors]" not in part and "[error unknown]" not in part:
            continue
        m = re.match(r"\s*Wo=([\d.e+-]+):", part)
        if not m:
            continue
        Wo = float(m.group(1))
        top = float(claims.D_PERISTALTIC)
        if claim.startswith("b"):
            pts |= {(float(claims.D_DSP), Wo), (top, Wo)}
        elif claim.startswith("c"):
            peak = re.search(r"peak near [\d.]+: Wo=([\d.e+-]+)", v.loc[v.claim == claim, "resolved_deciding"].iloc[0])
            pts |= {(top, Wo)} | ({(top, float(peak.group(1)))} if peak else set())
        else:
            other = re.search(r"D=([\d.e+-]+) [+-]", part)
            pts |= {(top, Wo)} | ({(float(other.group(1)), Wo)} if other else set())
    return sorted(pts)


def deciding_runs(v, table, study):
    """Per open claim a-c at the tier: the points within errors, the next grid size each needs, its cost (the
    tier's run config at that size, analysis.study.resolved_keys, priced by the cost model)."""
    res = study["resolved"]
    rows = []
    for claim in ("a-signed", "a-magnitude", "b", "c-signed", "c-magnitude"):
        if claim not in set(v.claim) or v.loc[v.claim == claim, "resolved Wo <= 3"].iloc[0] != "unresolved":
            continue
        need, seconds = [], 0.0
        for D, Wo in _points(v, claim):
            r = table[np.isclose(table.D, D) & np.isclose(table.Wo, Wo)]
            if not len(r):
                continue
            r = r.iloc[0]
            n = next_rung(str(r.levels).split("/"))
            seconds += cost.estimate_seconds(run_config(study, D, Wo, res["stiffness"], resolved_keys(res, n),
                                                        variant="resolved"))
            need.append(f"D={D:g} Wo={Wo:g} at N={n} (error now {r.error_u_star:.3f}, a first-order level halves "
                        f"its resolution part)")
        if need:
            rows.append({"claim": claim, "runs that would decide it": "; ".join(need),
                         "estimated core-hours": round(seconds / 3600, 1)})
    return pd.DataFrame(rows)


def wo10(default, study, target_half_width=0.05, stokes_cells=3.0):
    """What a decided Wo >= 10 verdict would need: `stokes_cells` grid cells in the Stokes layer and beats for a
    batch-means half-width of `target_half_width` (the size of the differences the Wo <= 3 claims turn on:
    0.25 |U*(100)| ≈ 0.03, and the D = 100 lead ≈ 0.1), from the default tier's measured half-widths (they
    shrink as 1/√beats), and what it would cost: each point's tier run config (analysis.study.resolved_keys) at
    that N for those beats + one transient beat, with batch statistics."""
    res = study["resolved"]
    b = default[(default.get("variant", "base") == "base") & (default.Wo >= 10.0 - 1e-9) & np.isclose(default.stiffness, 1.0)]
    if not len(b) or "ci95_u_star" not in b:
        return []
    n0 = int(b.N.max())
    out = ["Wo >= 10 is not refined by this tier. What a decided verdict there would need, from the default "
           f"tier's own numbers (N = {n0}):", ""]
    total = 0.0
    for Wo, g in b.groupby("Wo"):
        cells = float(g.stokes_layer_cells.median())
        ci, beats0 = float(g.ci95_u_star.median()), float(g.beats_in_mean.median())
        if not (np.isfinite(ci) and np.isfinite(cells) and cells > 0 and beats0 > 0):
            out.append(f"- Wo = {Wo:g}: no batch-means interval measured at the default tier; no estimate.")
            continue
        n = n0
        while cells * n / n0 < stokes_cells:
            n *= 2
        beats = math.ceil(beats0 * (ci / target_half_width) ** 2)
        keys = {**resolved_keys({**res, "beats": beats + 1}, n), "scene.beats.statistics": "batch"}
        secs = sum(cost.estimate_seconds(run_config(study, r.D, Wo, r.stiffness, keys, variant="resolved"))
                   for r in g.itertuples())
        total += secs
        out.append(f"- Wo = {Wo:g}: the Stokes layer has {cells:.2f} cells at N = {n0}; {stokes_cells:g} cells need "
                   f"N = {n}. The 95 % half-width is {ci:.3f} (median of {len(g)} points) over {beats0:g} beats; "
                   f"{target_half_width:g} needs about {beats} beats. {len(g)} points × {beats + 1} beats at N = {n} "
                   f"≈ {secs / 3600:,.0f} core-hours.")
    if total > 0:
        out += ["", f"Together ≈ {total / 3600:,.0f} core-hours ({total / 3600 / 24:,.0f} core-days) in the tier's "
                f"box (grid.height {res['height']}): a cluster's job, through the SLURM profile, not a workstation's."]
    return out + [""]


def box_check(table_runs, square):
    """Fitted against square box at equal N (equal h), same beats: mean U* of each pair and its difference
    against the point's resolution error at that N (|U*(N) − U*(next N)| of the square runs, the next N of their
    ladder)."""
    if square is None or not len(square):
        return []
    sq = square.set_index(["D", "Wo", "N"])
    rows = []
    for r in table_runs.itertuples():
        key = (r.D, r.Wo, r.N)
        if key not in sq.index:
            continue
        above = sorted(n for (D, Wo, n) in sq.index if (D, Wo) == (r.D, r.Wo) and n > r.N)
        finer = (r.D, r.Wo, above[0] if above else None)
        res = abs(sq.mean_u_star[key] - sq.mean_u_star[finer]) if finer in sq.index else 0.0
        tol = res + float(sq.stat_error_u_star[key]) + float(r.stat_error_u_star)
        rows.append({"D": r.D, "Wo": r.Wo, "N": r.N, "square": sq.mean_u_star[key], "fitted": r.mean_u_star,
                     "difference": r.mean_u_star - sq.mean_u_star[key],
                     "resolution error at N": res if finer in sq.index else math.nan,
                     "stat errors": float(sq.stat_error_u_star[key]) + float(r.stat_error_u_star),
                     "within": bool(abs(r.mean_u_star - sq.mean_u_star[key]) <= tol)})
    if not rows:
        return []
    t = pd.DataFrame(rows).sort_values(["Wo", "D", "N"])
    return ["### Fitted box against the square box", "",
            "Mean U* of the same point, N and beats in the tier's fitted box and in the square box "
            "(`resolved.square_check`, rule `resolved_square_run`, equal h); the resolution error at N is "
            "|U*(N) − U*(next N)| of the square runs (NaN at their finest N), the statistical errors are both runs' (their last-beat residuals); `within`: "
            "the difference is within their sum.", "",
            t.to_markdown(index=False, floatfmt=".4f"), "",
            f"{int(t.within.sum())} of {len(t)} differences are within those errors; the largest |difference| is "
            f"{t.difference.abs().max():.4f} (at D = {t.loc[t.difference.abs().idxmax(), 'D']:g}, Wo = "
            f"{t.loc[t.difference.abs().idxmax(), 'Wo']:g}, N = {int(t.loc[t.difference.abs().idxmax(), 'N'])}).", ""]


def cost_table(runs):
    """Measured seconds per beat per N (median over the tier's runs) against the cost model's estimate."""
    r = runs.copy()
    r["measured"] = r.seconds_per_step / r.dt * [1.0 / c["scene"]["frequency"] for c in r._raw]
    r["model"] = [cost.beat_seconds(json_cfg) for json_cfg in r._raw]
    g = r.groupby("N").agg(runs=("measured", "size"), measured=("measured", "median"), model=("model", "median"),
                           wall_h=("wall_time_s", lambda x: x.sum() / 3600))
    g["measured / model"] = g.measured / g.model
    return g.reset_index()


def tiers_table(v):
    """The claims at both tiers (resolved.verdicts), as the report and the README block print them."""
    return (v.assign(**{"resolved Wo <= 3": v["resolved Wo <= 3"].where(v.covered, "— (no tier runs)")})
            [["claim", "default", "default Wo <= 3", "default Wo >= 10", "resolved Wo <= 3"]].to_markdown(index=False))


def markdown(default, table, runs, study, square=None):
    cfg = study["resolved"]
    v = resolved.verdicts(default, table)
    mv = resolved.moved(default, table)
    n_fine = sorted(set(table.n_finest))
    dh = [float(runs[runs.N == n].cells_across_tube.median()) for n in cfg["n"]]
    lines = ["## The resolved tier (`snakemake resolved`)", "",
             f"{len(table)} points (D = {', '.join(f'{d:g}' for d in sorted(table.D.unique()))}; Wo = "
             f"{', '.join(f'{w:g}' for w in sorted(table.Wo.unique()))}; stiffness {cfg['stiffness']:g}), each run "
             f"at N = {'/'.join(map(str, cfg['n']))} (d/h = {', '.join(f'{x:.3g}' for x in dh)}) and the "
             f"`fine` points one level further; box height {cfg['height']} (grid.height), {cfg['beats']:g} beats per "
             "run, the mean over the last beat, its change from the one before as the statistical error. Resolved "
             "value per point (`analysis/resolved.py`): Richardson from the finest three levels where a level it did "
             "not use confirms it (×1.25 safety), else the finest level ± the last difference; + the statistical "
             f"error. Finest levels: N = {', '.join(map(str, n_fine))}.", "",
             "![resolved](figures/mean_ustar_vs_wo_resolved.png)", "",
             mv.assign(default=[_pm(a, b) for a, b in zip(mv.mean_u_star_default, mv.error_u_star_default)],
                       resolved=[_pm(a, b) for a, b in zip(mv.mean_u_star, mv.error_u_star)],
                       overlap=mv.overlap.map({1: "yes", 0: "**no**", -1: "—"}),
                       realisation_2=[_pm(a, b) if np.isfinite(a) else "—" for a, b in
                                      zip(mv.replicate_mean_u_star, mv.replicate_stat_error_u_star)],
                       reproducible=mv.reproducible.map({1: "yes", 0: "**no**", -1: "one run"}),
                       sign=mv.sign_known.map({1: "known", 0: "open"}))
             [["D", "Wo", "levels", "level_means", "branch", "order", "realisation_2", "reproducible", "resolved",
               "default", "overlap", "sign"]]
             .to_markdown(index=False, floatfmt=".2f"), "",
             "`overlap`: the default tier's interval and the resolved one overlap (no: the resolution moved the "
             "point beyond both errors). `sign`: |resolved value| exceeds its error. `realisation_2`: the finest "
             "level's second realisation (perturbed initial wall; `resolved.replicate`), its spread added to the "
             "resolved error; `reproducible` no: the two disagree beyond their statistical errors, the point is not "
             "periodic at that N and the claims it decides stay open.", "",
             "### The claims at both tiers", "",
             tiers_table(v), "", resolved.changed_sentence(v), "",
             "Deciding numbers at the resolved tier:", ""]
    lines += [f"- {r.claim}: {r.resolved_deciding}" for r in v[v.covered].itertuples()] + [""]
    dec = deciding_runs(v, table, study)
    if len(dec):
        lines += ["### What would decide the claims still open at Wo <= 3", "",
                  dec.to_markdown(index=False), "",
                  "Estimated from the cost model (`analysis/cost.py`); whether one level more decides depends on "
                  "the differences shrinking no faster than the errors.", ""]
    lines += wo10(default, study)
    lines += box_check(runs, square)
    if "_raw" in runs:
        ct = cost_table(runs)
        lines += ["### What the tier cost", "",
                  ct.to_markdown(index=False, floatfmt=".3g"), "",
                  f"{ct.wall_h.sum():.2f} h of run time in {int(ct.runs.sum())} runs (one core each).", ""]
    return "\n".join(lines)
