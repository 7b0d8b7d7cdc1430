"""results/report.md: figures with the rule that made them, the table, the measured trends against the
paper's claims (stated from the data), and the verification sections when they were run."""
import os

import numpy as np
import pandas as pd

from analysis.tables.markdown import md_table
from analysis.verdicts import claims

FIGURE_RULES = {
    "fhn_waves": ("fig_fhn_waves", "FHN travelling waves for each D (fhn_cable runs: no fluid, no structure)."),
    "geometry": ("fig_geometry", "Racetrack geometry: stiff parts black, flexible red, pericardium blue, "
                                 "muscle springs grey, measuring cross-section green."),
    "mean_ustar_vs_stiffness": ("fig_mean_ustar", "Time-averaged U* against the stiffness multiplier."),
    "mean_ustar_vs_wo": ("fig_mean_ustar", "Time-averaged U* against Wo for each D."),
    "work_precision": ("convergence_table", "Error against wall time, refinement in N and in dt."),
    "work_precision_fhn": ("convergence_table", "FHN cable alone: front-speed error against wall time."),
    "stability": ("stability_table", "Largest stable fixed dt (bisection) against stiffness, with dt auto."),
    "pump_schematic": ("fig_pump", "The paper's electro-dynamic schematic from data: the flexible section at four "
                                   "phases of the last beat chosen from the pulse position (analysis/runs/phases.py), "
                                   "muscles coloured by activation, the FHN potential along the tube (above each panel)."),
    "pump_flow": ("fig_pump", "Vorticity and velocity at the same phases, cropped to the flexible section."),
}


def _rule(name):
    if name.startswith("ustar_time"):
        return "fig_ustar_time", f"U*(t) at the top cross-section, {name.split('_')[-1]}, lines for Wo."
    if name.startswith("ustar_diff"):
        return "fig_ustar_diff", f"U*(t) at the top cross-section, {name.split('_')[-1]}, lines for D."
    return FIGURE_RULES[name]


def _lead(g):
    """(best row, runner-up row, True if the best leads by more than the two errors) of a group by mean U*."""
    g = g.sort_values("mean_u_star", ascending=False)
    best, second = g.iloc[0], g.iloc[1]
    err = best.get("error_u_star", np.nan) + second.get("error_u_star", np.nan)
    return best, second, bool(np.isfinite(err) and best.mean_u_star - second.mean_u_star > err)


def trends(df):
    """Claims of the paper, each answered from the table."""
    out = []
    base = df[df.stiffness == 1.0]
    wo_values = sorted(base.Wo.unique())
    winners = []
    for Wo in wo_values:
        g = base[base.Wo == Wo]
        if len(g) > 1:
            best, second, decided = _lead(g)
            winners.append((Wo, best, second, decided))
    if winners:
        n100 = sum(1 for _, b, _, ok in winners if b.D == max(base.D) and ok)
        out.append("- *Paper: D = 100 gives the most bulk flow.* Largest mean U* per Wo (± error_u_star; the "
                   "lead over the runner-up beyond both errors or not): "
                   + ", ".join(f"Wo = {Wo:g} -> D = {b.D:g} ({_pm(b.mean_u_star, b.get('error_u_star', np.nan))}; "
                               f"{'beyond' if ok else 'within'} the errors of D = {s.D:g})"
                               for Wo, b, s, ok in winners)
                   + f". The largest D leads beyond the errors at {n100} of {len(winners)} Wo values.")
    for D in sorted(base.D.unique()):
        g = base[base.D == D].sort_values("Wo")
        if len(g) > 2:
            best, second, ok = _lead(g)
            out.append(f"- D = {D:g}: mean U* is largest at Wo = {best.Wo:g} "
                       f"({_pm(best.mean_u_star, best.get('error_u_star', np.nan))}, "
                       f"{'beyond' if ok else 'within'} the errors of Wo = {second.Wo:g}); "
                       f"range {g.mean_u_star.min():+.3f} … {g.mean_u_star.max():+.3f} over Wo = "
                       f"{g.Wo.min():g} … {g.Wo.max():g}.")
    if len(base.D.unique()) > 1:
        lo, hi = base[base.D == base.D.min()], base[base.D == base.D.max()]
        m = pd.merge(lo, hi, on="Wo", suffixes=("_lo", "_hi"))
        if len(m):
            ratio = np.abs(m.mean_u_star_hi) / np.maximum(np.abs(m.mean_u_star_lo), 1e-12)
            out.append(f"- *Paper: the maximum for D = 100 is near Wo ≈ 0.8; D = 0.1 gives little bulk flow "
                       f"regardless of Wo.* |U*(D = {base.D.max():g})| / |U*(D = {base.D.min():g})| per Wo: "
                       + ", ".join(f"{w:g}: {r:.2g}" for w, r in zip(m.Wo, ratio)) + ".")
    st = df[df.stiffness != 1.0]
    if len(st):
        Wo = st.Wo.iloc[0]
        g = df[df.Wo == Wo]
        for D in sorted(st.D.unique()):
            s = g[g.D == D].sort_values("stiffness")
            if len(s) > 1:
                out.append(f"- Stiffness sweep, D = {D:g}, Wo = {Wo:g}: mean U* from {s.mean_u_star.min():+.3f} to "
                           f"{s.mean_u_star.max():+.3f} (at stiffness {s.loc[s.mean_u_star.idxmax()].stiffness:g}).")
        out.append("  *Paper: a non-linear dependence on stiffness, without considerably more flow.*")
    out.append(f"- Leakage: the enclosed tube area drifted by at most {100 * df.area_drift.abs().max():.2f} % "
               f"over a run (median {100 * df.area_drift.abs().median():.2f} %).")
    nonper = df[df.periodic_tolerance_met < 1]
    out.append(f"- {len(df) - len(nonper)} of {len(df)} runs reached the periodic-state tolerance; "
               + ("not periodic at the maximum beat count: " + ", ".join(
                   f"(D {r.D:g}, Wo {r.Wo:g}, s {r.stiffness:g})" for r in nonper.itertuples()) if len(nonper) else
                  "all did."))
    return out


def verification(paths):
    out = []
    conv = paths.get("convergence")
    if conv and os.path.exists(conv):
        df = pd.read_csv(conv)
        out += ["## Error against run time (`snakemake convergence`)", "",
                "![work precision](figures/work_precision.png)", "", "Rule `convergence_table`.", "",
                md_table(df, ["case", "path", "level", "N", "dt", "threads", "wall_time_s", "seconds_per_beat", "mean_u_star",
                              "err_mean_vs_richardson", "rel_l2_ustar_vs_finest", "observed_order"]), ""]
        fine = paths.get("convergence_fine")
        if fine and os.path.exists(fine):
            out += ["N = 512 added to the Wo = 1 cases (`snakemake convergence_fine`, opt-in):", "",
                    md_table(pd.read_csv(fine), ["case", "N", "dt", "wall_time_s", "seconds_per_beat", "mean_u_star",
                                                 "err_mean_vs_finest", "err_mean_vs_richardson", "observed_order",
                                                 "richardson_mean"]), ""]
        fhn = paths.get("convergence_fhn")
        if fhn and os.path.exists(fhn):
            out += ["![work precision FHN](figures/work_precision_fhn.png)", "",
                    md_table(pd.read_csv(fhn), ["case", "path", "dx", "dt", "wall_time_s", "front_speed",
                                                "err_vs_richardson", "observed_order"]), ""]
    st = paths.get("stability")
    if st and os.path.exists(st):
        df = pd.read_csv(st)
        out += ["## Stability on stiff and extreme cases (`snakemake stability`)", "",
                "![stability](figures/stability.png)", "", "Rules `stability_case`, `stability_bisect`, "
                "`stability_table`.", "",
                f"{int(df.completed.sum())} of {len(df)} cases completed with dt: auto; the others stopped "
                "cleanly with the guard's message (no result file).", "",
                md_table(df.assign(reason=df.reason.str.slice(0, 70)),
                         ["stiffness", "Wo", "D", "completed", "dt", "max_cfl", "area_drift", "max_occlusion",
                          "reason"]), ""]
        bis = paths.get("stability_bisection")
        if bis and os.path.exists(bis):
            b = pd.read_csv(bis)
            out += [md_table(b, ["stiffness", "Wo", "spacing", "dt", "limit_combined", "largest_stable_dt",
                                 "auto_over_largest_stable", "estimate_over_largest_stable", "dt_binding"]), "",
                    f"dt auto runs at {b.auto_over_largest_stable.min():.2f}–{b.auto_over_largest_stable.max():.2f} "
                    "of the largest stable fixed step found by bisection; the structural estimate "
                    "2/√λmax(J P S K/ρ) is at "
                    f"{b.estimate_over_largest_stable.min():.2f}–{b.estimate_over_largest_stable.max():.2f} of it.", ""]
            for s, g in b.groupby("stiffness"):
                binding = ", ".join(sorted(set(g.dt_binding.dropna().astype(str)))) or "none"
                out.append(f"- stiffness ×{s:g}: binding limit {binding}; largest stable dt "
                           f"{g.largest_stable_dt.min():.3g}–{g.largest_stable_dt.max():.3g} over Wo and spacing "
                           f"(estimate/measured {g.estimate_over_largest_stable.mean():.2f}).")
            out.append("")
        mem = paths.get("stability_membrane")
        if mem and os.path.exists(mem):
            b = pd.read_csv(mem)
            out += ["Membrane (the rubber band: 0.2 × 0.4 ellipse, 2N points at 0.969 h, zero-rest springs, "
                    "rule `stability_membrane`):", "",
                    md_table(b, ["N", "layout", "dt", "limit_combined", "largest_stable_dt", "auto_over_largest_stable",
                                 "estimate_over_largest_stable", "dt_binding"]), ""]
    return out


def _pm(m, e):
    return f"{m:+.3f} ± {e:.3f}" if np.isfinite(e) else f"{m:+.3f} ± ?"


def statistics(df):
    """Wo >= 10 (and every other non-periodic run): mean ± 95 % interval, the second realisation, the verdict."""
    b = df[(df.variant == "base") & ((df.reproducible >= 0) | (df.periodic_tolerance_met < 1))]
    if not len(b):
        return []
    t = b.assign(mean=[_pm(m, e) for m, e in zip(b.mean_u_star, b.stat_error_u_star)],
                 replicate=[_pm(m, e) if np.isfinite(m) else "—" for m, e in
                            zip(b.replicate_mean_u_star, b.replicate_stat_error_u_star)],
                 reproducible=b.reproducible.map({1: "yes", 0: "**no**", -1: "one run"}))
    return ["## Statistics where the flow is not periodic", "",
            "Mean U* ± its statistical error (95 % batch-means half-width over the beats after the transient, "
            "or the periodicity residual; `stat_method`); a second "
            "realisation from a perturbed initial wall for every Wo ≥ "
            "the configured threshold. Reproducible: the two intervals overlap.", "",
            md_table(t, ["D", "Wo", "stiffness", "mean", "replicate", "reproducible", "beats_in_mean", "stat_method",
                         "resolution_error", "stokes_layer_cells", "grid_reynolds_max"]), "",
            replicated_sentence(b), ""]


def replicated_sentence(df):
    """How many of the table's replicated base points (reproducible 0 or 1) are not reproducible, naming the
    Wo values they are at (the points a second realisation was run for)."""
    b = df[df.variant == "base"] if "variant" in df else df
    rep = b[b.reproducible >= 0]
    wo = ", ".join(f"{w:g}" for w in sorted(set(rep.Wo)))
    return (f"Second realisations (from a perturbed wall) of this table's points at Wo = {wo}: "
            f"{int((rep.reproducible == 0).sum())} of {len(rep)} are not reproducible.")


def stimulus(df, stim_csv=None):
    """Stimulus against wave: per D at the stiffness-1 Wo of the pacemaker_only runs, the pacemaker's shares of
    the impulse, of the occlusion and of the net flow, and the stimulus' margin over its firing thresholds."""
    out = ["## The stimulus against the propagated wave", ""]
    pm = df[df.variant == "pacemaker_only"]
    if len(pm):
        rows = []
        for r in pm.itertuples():
            full = df[(df.variant == "base") & (df.D == r.D) & (df.Wo == r.Wo) & (df.stiffness == r.stiffness)]
            if not len(full):
                continue
            f = full.iloc[0]
            rows.append({"D": r.D, "Wo": r.Wo, "peak_v_pacemaker": f.peak_v_pacemaker, "peak_v_wave": f.peak_v_wave,
                         "max_occlusion_pacemaker": f.max_occlusion_pacemaker, "max_occlusion_wave": f.max_occlusion_wave,
                         "impulse_share_pacemaker": f.impulse_share_pacemaker,
                         "occlusion_share_pacemaker": f.occlusion_share_pacemaker,
                         "mean_u_star_all": _pm(f.mean_u_star, f.error_u_star),
                         "mean_u_star_pacemaker_only": _pm(r.mean_u_star, r.error_u_star),
                         "flow_share_pacemaker": r.mean_u_star / f.mean_u_star if f.mean_u_star else np.nan})
        out += ["Peak activation potential (k_e/k_m)^¼, largest occlusion and the pacemaker region's shares of the "
                "last beat's muscle impulse and occlusion integral ∫Σ max(0, 1 − diameter/d) dt, from the full runs; "
                "the flow share is mean U* with only the pacemaker-region muscles contracting (variant "
                "`pacemaker_only`) over mean U* with all of them (not additive: the flows interact).", "",
                md_table(pd.DataFrame(rows), ["D", "Wo", "peak_v_pacemaker", "peak_v_wave", "max_occlusion_pacemaker",
                                              "max_occlusion_wave", "impulse_share_pacemaker",
                                              "occlusion_share_pacemaker", "mean_u_star_all",
                                              "mean_u_star_pacemaker_only", "flow_share_pacemaker"]), ""]
    if stim_csv and os.path.exists(stim_csv):
        st = pd.read_csv(stim_csv)
        out += ["Why this stimulus: the smallest amplitude (at the configured duration) and the shortest duration "
                "(at the configured amplitude) that start a pulse leaving the pacemaker, on the racetrack's cable "
                "alone (rule `stimulus_table`):", "",
                md_table(st, ["D", "stimulus", "duration", "fires", "threshold_amplitude", "amplitude_margin",
                              "threshold_duration", "duration_margin", "peak_v_pacemaker"]), "",
                f"The paper's stimulus fires at {int(st.fires.sum())} of {len(st)} D values, with an amplitude margin "
                f"of {st.amplitude_margin.min():.2g}–{st.amplitude_margin.max():.2g}× and a duration margin of "
                f"{st.duration_margin.min():.2g}–{st.duration_margin.max():.2g}×"
                + (f" (smallest at D = {st.D[st.amplitude_margin.idxmin()]:g})" if st.amplitude_margin.notna().any()
                   else "") + "; it is kept for that reliability, and its cost, the pacemaker squeeze at v ≈ 1.3, "
                "is measured above.", ""]
    return out


def claims_section(df):
    return ["## The paper's claims, decided from the data", "",
            "Each claim is a rule on the table (`analysis/verdicts/claims.py`): supported or contradicted when the "
            "difference exceeds the combined errors (resolution + statistical), unresolved otherwise.", "",
            claims.markdown(df), ""]


def write(table_csv, figure_names, out_path, verification_paths=None, stimulus_csv=None, sections=()):
    df = pd.read_csv(table_csv)
    if "variant" not in df:
        df["variant"] = "base"
    base = df[df.variant == "base"]
    lines = ["# heartpump report", "",
             "Generated by `snakemake` (rule `report`). U* = U/(d f) at the top cross-section, positive in the "
             "direction of the activation wave; means are over the averaging window (`stat_method`: the final "
             "beats of a periodic run, else batch means over every beat after the transient) and include "
             "the stimulus spike at the start of each beat (`mean_u_star_no_spike` drops it). Every mean carries "
             "`error_u_star` = resolution error of the nearest convergence case + the statistical error "
             "`stat_error_u_star` (the 95 % batch-means half-width `ci95_u_star`, or for a periodic run the "
             "periodicity residual `residual_u_star`).", ""]
    lines += claims_section(df)
    first = [p for p in sections if os.path.basename(p) == "resolved.md"]   # the resolved tier: beside the claims
    for path in first:
        lines += [open(path).read().strip(), ""]
    sections = [p for p in sections if p not in first]
    if "pump_schematic" in figure_names:
        lines += ["### The mechanism the claims are about, drawn from the runs", "",
                  "The paper's schematic (Fig. electro_schematic: the tube at rest, the pacemaker firing, the action "
                  "potential travelling and contracting the tube) drawn from the `pictures:` runs, one row per D: the "
                  "panel titles give the time, U* and the position of the pulse front (0: pacemaker end, 1: far "
                  "end of the section), so the two rows show how far the wave that claims a-c are about travels "
                  "in a beat at each D.", "",
                  "![pump_schematic](figures/pump_schematic.png)", "",
                  "![pump_flow](figures/pump_flow.png)", ""]
    lines += ["## Measured trends against the paper's claims", ""] + trends(base) + [""]
    lines += statistics(df) + stimulus(df, stimulus_csv)
    for path in sections:                       # e.g. results/regime_map.md from `snakemake regime_map`
        lines += [open(path).read().strip(), ""]
    lines += ["## Figures", ""]
    for name in figure_names:
        rule, caption = _rule(name)
        lines += [f"### {name}", "", f"![{name}](figures/{name}.png)", "", f"{caption} Rule `{rule}`.", ""]
    lines += ["## Table (`results/tables/mean_velocity.csv`, rule `reduce`)", "",
              md_table(df, ["variant", "D", "Wo", "stiffness", "N", "mean_u_star", "stat_error_u_star", "resolution_error",
                            "error_u_star", "reproducible", "std_u_star", "peak_forward_u_star",
                            "peak_backward_u_star", "net_volume_per_beat", "beats_used", "periodic_tolerance_met",
                            "fhn_periodic", "active_pulses_last", "max_occlusion", "area_drift", "cells_across_tube",
                            "grid_reynolds_max", "stokes_layer_cells", "hf_power_fraction", "forward_peaks",
                            "backward_peaks", "backflow_fraction", "wall_time_s"]), "",
              "`periodic_tolerance_met`: the beat-averaged U* repeated; `fhn_periodic`: the FHN cable state repeated "
              "between the last two beat starts; `grid_reynolds_max` = max|u|·h/ν.", ""]
    lines += verification(verification_paths or {})
    with open(out_path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
