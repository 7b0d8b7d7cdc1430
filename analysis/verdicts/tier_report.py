"""results/resolved.md: the resolved tier's report section, every number computed from its runs and tables.

`markdown(default, table, runs, study, square=None)`: default = the default tier's mean_velocity table, table =
analysis.tier.estimate.table, runs = one row per tier run (analysis.tables.reduce.run_row, with `_raw`, its config, and
`three_beat_mean`, its third beat's mean U*, where it has one), study = the resolved study config
(analysis.study.plan.resolve_study; its `resolved:` section is the tier's), square = rows of the square-box runs and
of their fitted-box counterparts (`box_check`). Every run config it costs is built by analysis.study.tier_runs.config, as
the workflow builds the tier's runs; which points an open claim hinges on comes from the comparisons
claims.evaluate returns."""
import math

import numpy as np
import pandas as pd

from analysis.study import cost
from analysis.study import tier_runs
from analysis.study.grid import RESOLVED, run_config
from analysis.tier import paired
from analysis.verdicts import tiers
from analysis.verification.coverage import NOISES
from solver.config import resolve


def _pm(v, e):
    return f"{v:+.3f} ± {e:.3f}" if np.isfinite(e) else f"{v:+.3f} ± ?"


def open_points(table):
    """The sentence naming the points whose error is unknown (open) and the runs that leave them so."""
    bad = table[~np.isfinite(table.error_u_star.astype(float))]
    if not len(bad):
        return "No point is open: every level's statistical error is known."
    runs = bad.unknown_runs if "unknown_runs" in bad else pd.Series([""] * len(bad), index=bad.index)
    return (f"{len(bad)} point(s) open (error unknown; their claims stay unresolved): "
            + "; ".join(f"D={r.D:g} Wo={r.Wo:g} s={r.stiffness:g} ({r.variant})" + (f": {u}" if u else "")
                        for r, u in zip(bad.itertuples(), runs))
            + ". Those runs stopped before the periodic state and their beat means neither settle nor decay "
              "geometrically (analysis/runs/beats.decay_error gives no limit), so no error can be stated; more "
              "beats (resolved.finer_t_end) would decide them.")


def _points(v, claim):
    """The tier points (variant, D, Wo, stiffness) of a claim's comparisons left open at the tier."""
    return tiers.open_points(v.loc[v.claim == claim, "resolved_comparisons"].iloc[0])


def deciding_runs(v, table, study):
    """Per claim a-d left open at the tier: the points of its open comparisons, the next grid size of each
    point's ladder and its cost (the tier's run config at that size, analysis.study.tier_runs.config, priced by the cost
    model)."""
    rows = []
    for claim in v.claim:
        if not claim.startswith(("a", "b", "c", "d")) or v.loc[v.claim == claim, "resolved Wo <= 3"].iloc[0] != "unresolved":
            continue
        need, seconds = [], 0.0
        for point in _points(v, claim):
            variant, D, Wo, s = point
            r = table[(table.variant == variant) & np.isclose(table.D, D) & np.isclose(table.Wo, Wo)
                      & np.isclose(table.stiffness, s)]
            if not len(r):
                continue
            r = r.iloc[0]
            n = tier_runs.next_rung(str(r.levels).split("/"), study["resolved"]["height"])
            seconds += cost.estimate_seconds(tier_runs.config(study, point, n))
            need.append(f"{'' if variant == 'base' else variant + ' '}D={D:g} Wo={Wo:g}"
                        f"{'' if s == 1.0 else f' s={s:g}'} at N={n} (error now {r.error_u_star:.3f}, of which "
                        f"resolution {r.get('resolution_error', math.nan):.3f})")
        if need:
            rows.append({"claim": claim, "runs that would decide it": "; ".join(need),
                         "estimated core-hours": round(seconds / 3600, 1)})
    return pd.DataFrame(rows)


def wo10(default, study, target_half_width=0.05, stokes_cells=3.0):
    """What a decided Wo >= 10 verdict would need: `stokes_cells` grid cells in the Stokes layer and beats for a
    batch-means half-width of `target_half_width` (the size of the differences the Wo <= 3 claims turn on:
    0.25 |U*(100)| ≈ 0.03, and the D = 100 lead ≈ 0.1), from the default tier's measured half-widths (they
    shrink as 1/√beats), and what it would cost: each point's run config in the tier's box at that N for those
    beats + one transient beat, with batch statistics."""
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
        secs = 0.0
        for r in g.itertuples():
            f = resolve(run_config(study, r.D, Wo, r.stiffness, variant=RESOLVED))["scene"]["frequency"]
            keys = {"grid.n": n, "grid.height": res["height"], "time.t_end": (beats + 1) / f,
                    "scene.beats.min": beats + 1, "scene.beats.statistics": "batch"}
            secs += cost.estimate_seconds(run_config(study, r.D, Wo, r.stiffness, keys, variant=RESOLVED))
        total += secs
        out.append(f"- Wo = {Wo:g}: the Stokes layer has {cells:.2f} cells at N = {n0}; {stokes_cells:g} cells need "
                   f"N = {n}. The 95 % half-width is {ci:.3f} (median of {len(g)} points) over {beats0:g} beats; "
                   f"{target_half_width:g} needs about {beats} beats. {len(g)} points × {beats + 1} beats at N = {n} "
                   f"≈ {secs / 3600:,.0f} core-hours.")
    if total > 0:
        out += ["", f"Together ≈ {total / 3600:,.0f} core-hours ({total / 3600 / 24:,.0f} core-days) in the tier's "
                f"box (grid.height {res['height']}): a cluster's job, through the SLURM profile, not a workstation's."]
    return out + [""]


def box_check(square):
    """Fitted against square box at equal N (equal h), each run with its own beat rule: `square` has one row per
    run with D, Wo, N, mean_u_star, stat_error_u_star, periodic_tolerance_met and box ("fitted" / "square").
    The tolerance is the two runs' statistical errors: the box effect is decided where it exceeds them."""
    if square is None or not len(square):
        return []
    rows = []
    for (D, Wo, N), g in square.groupby(["D", "Wo", "N"]):
        f, q = g[g.box == "fitted"], g[g.box == "square"]
        if not len(f) or not len(q):
            continue
        f, q = f.iloc[0], q.iloc[0]
        tol = float(f.stat_error_u_star) + float(q.stat_error_u_star)
        diff = float(f.mean_u_star - q.mean_u_star)
        rows.append({"D": D, "Wo": Wo, "N": int(N), "square": q.mean_u_star, "fitted": f.mean_u_star,
                     "difference": diff, "stat errors": tol,
                     "statistics": "batch means" if str(f.get("stat_method", "")).startswith("batch") else "periodic",
                     "within": bool(abs(diff) <= tol) if np.isfinite(tol) else False})
    if not rows:
        return []
    t = pd.DataFrame(rows).sort_values(["Wo", "D"])
    ok = t.groupby("Wo").within.all()
    holds = [f"{w:g}" for w, x in ok.items() if x]
    fails = [f"{w:g}" for w, x in ok.items() if not x]
    return ["### Fitted box against the square box", "",
            "Mean U* of the same point at the default N in the study's fitted box (the default study's own run) and "
            "in the square box (`resolved.square_check`, rule `resolved_square_run`), each with its own beat rule; "
            "the tolerance is the two runs' statistical errors (periodicity residuals, or batch-means half-widths "
            "where the flow is not periodic); `within`: the difference is within their sum.", "",
            t.to_markdown(index=False, floatfmt=".4f"), "",
            f"{int(t.within.sum())} of {len(t)} differences are within those errors. The fitted box is checked "
            + (f"and holds at Wo = {', '.join(holds)}" if holds else "and holds at no Wo checked")
            + (f"; it does not hold at Wo = {', '.join(fails)}: there the square box is the measured one." if fails
               else "."), ""]


def replicate_note(study):
    """Which fine points have a second realisation, and what the others' would cost (the cost model)."""
    res = study["resolved"]
    have, every = tier_runs.replicates(res), tier_runs.replicates(res, "fine")
    rest = [p for p in every if p not in have]
    name = lambda p: f"D={p[1]:g} Wo={p[2]:g} (N={every[p]})"
    line = f"Second realisations: {', '.join(map(name, have)) or 'none'}."
    if rest:
        secs = sum(cost.estimate_seconds(tier_runs.config(study, p, every[p], replicate=True)) for p in rest)
        line += (f" Not run (`resolved.replicate`, to keep the tier's budget): {', '.join(map(name, rest))}, "
                 f"≈ {secs / 3600:.1f} core-hours more; their realisation spread is not in their errors.")
    return [line, ""]


def old_gap(runs):
    """The former tier's quantity against this one on the same runs: each default-rung run's third-beat mean
    (where the former tier stopped) minus its periodic-state mean."""
    if "three_beat_mean" not in runs:
        return pd.DataFrame()
    r = runs[np.isfinite(runs.three_beat_mean.astype(float))]
    return pd.DataFrame({"variant": r.variant, "D": r.D, "Wo": r.Wo, "stiffness": r.stiffness, "N": r.N,
                         "3-beat mean": r.three_beat_mean, "periodic mean": r.mean_u_star,
                         "gap": r.three_beat_mean - r.mean_u_star, "beats run": r.beats_used}).sort_values(
        ["variant", "Wo", "D", "stiffness"])


def cost_table(runs):
    """Measured seconds per beat per N (median over the tier's runs) against the cost model's estimate."""
    r = runs.copy()
    r["measured"] = r.seconds_per_step / r.dt * [1.0 / c["scene"]["frequency"] for c in r._raw]
    r["model"] = [cost.beat_seconds(json_cfg) for json_cfg in r._raw]
    g = r.groupby("N").agg(runs=("measured", "size"), measured=("measured", "median"), model=("model", "median"),
                           wall_h=("wall_time_s", lambda x: x.sum() / 3600))
    g["measured / model"] = g.measured / g.model
    return g.reset_index()


def noise_check(table, bench_max=max(NOISES)):
    """How noisy the tier's ladders are against the coverage bench's matrix: per point the largest level noise
    (sd = 95 % statistical error / 1.96) over the finest pair's difference |φ₁ − φ₂|, as the bench scales its noise
    (analysis/verification/coverage.py). Returns the sentence: median and largest ratio, and the points beyond the
    bench's largest noise, where its coverage is not measured."""
    ratios = {}
    for r in table.itertuples():
        means = [float(x) for x in str(r.level_means).split("/")]
        errs = [float(x) for x in str(r.level_stat_errors).split("/")]
        if len(means) < 2 or not all(np.isfinite(errs)):
            continue
        diff = abs(means[-1] - means[-2])
        ratios[f"D={r.D:g} Wo={r.Wo:g}" + ("" if r.stiffness == 1.0 else f" s={r.stiffness:g}")
               + ("" if r.variant == "base" else f" {r.variant}")] = max(errs) / 1.96 / max(diff, 1e-300)
    if not ratios:
        return []
    x = np.array(list(ratios.values()))
    beyond = [k for k, v in ratios.items() if v > bench_max]
    return [f"Level noise against the finest difference (the coverage bench's scale; its matrix reaches "
            f"{bench_max:g}): median {np.median(x):.2f}, largest {x.max():.2f} over {len(x)} points with known "
            f"errors; {len(beyond)} beyond the bench's range" + (": " + ", ".join(beyond) if beyond else "") + ".", ""]


def tiers_table(v):
    """The claims at both tiers (tiers.verdicts), as the report and the README block print them."""
    return (v.assign(**{"resolved Wo <= 3": v["resolved Wo <= 3"].where(v.covered, "— (no tier runs)")})
            [["claim", "default", "default Wo <= 3", "default Wo >= 10", "resolved Wo <= 3"]].to_markdown(index=False))


def markdown(default, table, runs, study, square=None):
    cfg = study["resolved"]
    v = tiers.verdicts(default, table, paired.provider(runs, table))
    mv = tiers.moved(default, table)
    n_fine = sorted(set(table.n_finest))
    dh = [float(runs[runs.N == n].cells_across_tube.median()) for n in cfg["n"]]
    unperiodic = table[table.periodic_tolerance_met < 1]
    lines = ["## The resolved tier (`snakemake resolved`)", "",
             f"{len(table)} points (D = {', '.join(f'{d:g}' for d in sorted(table.D.unique()))}; Wo = "
             f"{', '.join(f'{w:g}' for w in sorted(table.Wo.unique()))}; and the stiffness points at Wo = "
             f"{cfg['stiffness_Wo']:g}), each run at N = {'/'.join(map(str, cfg['n']))} (d/h = "
             f"{', '.join(f'{x:.3g}' for x in dh)}) and the `fine` points one rung further (finest levels: N = "
             f"{', '.join(map(str, n_fine))}); box height {cfg['height']} (grid.height). Every run follows the "
             "study's own beat rule (to the periodic state, the same averaging window as the default tier); the "
             "rung at the default N is the default study's own run, the finer rungs stop at time.t_end = "
             f"{cfg['finer_t_end']:g} at the latest. Resolved value per point (`analysis/tier/estimate.py`, "
             "`analysis/verification/uncertainty.py`): the finest level ± the least-squares uncertainty of Eça & "
             "Hoekstra 2014 adapted to a first-order method (with four or more levels: fits of φ₀ + αh^p, αh, αh², "
             "α₁h + α₂h², the largest error among the models the data cannot reject, Fs 1.25 near order 1 with "
             "little scatter, else 3; with two or three levels Fs 3 at the formal order on the largest neighbour "
             "difference; the levels' statistical errors propagated), whose coverage is measured on synthetic "
             "ladders (`python -m analysis.verification.coverage`), + the nearest convergence case's dt error (+ the "
             "spread of two realisations where there are two). A level with several sub-grid offsets of the walls "
             "(`resolved.offsets`) is their mean, with their spread in its statistical error.", "",
             f"{len(unperiodic)} point(s) with a level that did not reach the periodic state by its t_end"
             + (": " + ", ".join(f"D={r.D:g} Wo={r.Wo:g} s={r.stiffness:g} ({r.variant})"
                                 for r in unperiodic.itertuples()) if len(unperiodic) else "") + ".",
             open_points(table), "",
             "![resolved](figures/mean_ustar_vs_wo_resolved.png)", "",
             mv.assign(default=[_pm(a, b) for a, b in zip(mv.mean_u_star_default, mv.error_u_star_default)],
                       resolved=[_pm(a, b) for a, b in zip(mv.mean_u_star, mv.error_u_star)],
                       overlap=mv.overlap.map({1: "yes", 0: "**no**", -1: "—"}),
                       realisation_2=[_pm(a, b) if np.isfinite(a) else "—" for a, b in
                                      zip(mv.replicate_mean_u_star, mv.replicate_stat_error_u_star)],
                       reproducible=mv.reproducible.map({1: "yes", 0: "**no**", -1: "one run"}),
                       sign=mv.sign_known.map({1: "known", 0: "open"}))
             [["variant", "D", "Wo", "stiffness", "levels", "offsets", "level_means", "level_offset_sd", "model",
               "order", "fs", "resolution_error", "dt_error", "stat_error", "checks", "realisation_2",
               "reproducible", "resolved", "default", "overlap", "sign"]]
             .to_markdown(index=False, floatfmt=".3g"), "",
             "`resolution_error`: the uncertainty's discretisation part; `dt_error`, `stat_error`: the terms added to "
             "it; `model`, `order`, `fs`, `checks`: the fit it came from and what the levels passed; `offsets`, "
             "`level_offset_sd`: sub-grid positions per level and their standard deviation. `default`: the default tier's value at its N (the same run as this point's first "
             "rung) with its own error. `overlap`: the two intervals overlap (no: the resolution moved the point "
             "beyond both errors). `sign`: |resolved value| exceeds its error. `realisation_2`: the finest level's "
             "second realisation (perturbed initial wall; `resolved.replicate`), its spread added to the resolved "
             "error; `reproducible` no: the two disagree beyond their statistical errors, the point is not periodic "
             "at that N and the claims it decides stay open.", ""]
    lines += noise_check(table)
    lines += replicate_note(study)
    gap = old_gap(runs)
    if len(gap):
        lines += ["### What the former tier measured", "",
                  "The former tier stopped every run after 3 beats and took the third beat's mean. On the same runs "
                  "(the default rung), that number against the periodic-state mean this tier uses:", "",
                  gap.to_markdown(index=False, floatfmt=".4f"), "",
                  f"|gap|: median {gap.gap.abs().median():.4f}, largest {gap.gap.abs().max():.4f} (D = "
                  f"{gap.loc[gap.gap.abs().idxmax(), 'D']:g}, Wo = {gap.loc[gap.gap.abs().idxmax(), 'Wo']:g}): the "
                  "size of what the former tier attributed to resolution but was run length.", ""]
    lines += ["### The claims at both tiers", "",
              tiers_table(v), "", tiers.changed_sentence(v), "",
              "Deciding numbers at the resolved tier:", ""]
    lines += [f"- {r.claim}: {r.resolved_deciding}" for r in v[v.covered].itertuples()] + [""]
    pt = tiers.paired_table(v)
    if len(pt):
        lines += ["### Paired differences", "",
                  "Each comparison of means at the resolved tier, as the difference of the points with their errors "
                  "summed (per point) and as the ladder of the difference itself (paired: at every N and sub-grid "
                  "offset the points' runs share the grid and the walls' position, so the part of the grid error "
                  "they share cancels; `analysis/tier/paired.py`). The paired difference decides where it exists; "
                  "the dt error and the realisations' spread are added unpaired.", "",
                  pt.to_markdown(index=False), "",
                  f"{int((pt['per point gives'] != pt['decided']).sum())} of {len(pt)} comparisons decide otherwise "
                  "on the paired difference than on the per-point errors.", ""]
    dec = deciding_runs(v, table, study)
    if len(dec):
        lines += ["### What would decide the claims still open at Wo <= 3", "",
                  dec.to_markdown(index=False), "",
                  "The points of each claim's comparisons left open (claims.evaluate's comparisons), one rung further, "
                  "priced by the cost model (`analysis/study/cost.py`); whether one rung decides depends on the "
                  "differences shrinking no faster than the errors.", ""]
    lines += wo10(default, study)
    lines += box_check(square)
    if "_raw" in runs:
        ct = cost_table(runs)
        lines += ["### What the tier cost", "",
                  ct.to_markdown(index=False, floatfmt=".3g"), "",
                  f"{ct.wall_h.sum():.2f} h of run time in {int(ct.runs.sum())} runs (one core each; the default "
                  "rung's runs are the default study's and were paid for there).", ""]
    return "\n".join(lines)
