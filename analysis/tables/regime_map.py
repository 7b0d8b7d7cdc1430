"""The bifurcation map: mean U* against D on a log grid per Wo, with errors; where the sign changes (or the
flow reaches half of its D = 100 value), as a bracketing interval; whether the change is a jump or a crossover;
and how it lines up with the electrophysiology (D_reach: the pulse first spans the section within a beat)."""
import math

import numpy as np
import pandas as pd

from analysis.tables.markdown import md_table
from analysis.tables.reduce import run_row
from analysis.verification import errors

SHARP_SHARE = 0.5      # a jump is "sharp" if one neighbouring pair differs beyond both errors and carries at
                       # least this share of the curve's whole range over D


def table(runs, convergence_csv=None, n_default=128, fine_csv=None):
    """Rows of the map's runs with resolution and statistical errors attached."""
    df = pd.DataFrame([run_row(p)[0] for p in runs]).sort_values(["Wo", "D"]).reset_index(drop=True)
    out = errors.attach(df, errors.load_convergence(convergence_csv, fine_csv), n_default)
    out["sign_resolved"] = (out.mean_u_star.abs() > out.error_u_star).astype(int)
    return out


def _brackets(D, y, e):
    """Intervals [D_i, D_j] between consecutive points whose y is resolved (|y| > e) and of opposite sign."""
    ok = [i for i in range(len(D)) if np.isfinite(e[i]) and abs(y[i]) > e[i]]
    return [(D[i], D[j]) for i, j in zip(ok[:-1], ok[1:]) if np.sign(y[i]) != np.sign(y[j])]


def transition(g, ref_D=100.0):
    """For one Wo (rows sorted by D): the sign change(s) of mean U* as bracketing intervals, or, without one,
    where it crosses half of its value at ref_D; and whether the change is sharp or a smooth crossover."""
    D, m, e = g.D.values, g.mean_u_star.values, g.error_u_star.values
    out = {"Wo": float(g.Wo.iloc[0]), "points": len(g)}
    br = _brackets(D, m, e)
    if br:
        out.update(kind="sign change", level=0.0)
    else:
        ref = g[g.D == ref_D]
        level = 0.5 * float(ref.mean_u_star.iloc[0]) if len(ref) else math.nan
        br = _brackets(D, m - level, e) if np.isfinite(level) else []
        out.update(kind=f"half of U*(D = {ref_D:g})" if br else "none resolved", level=level)
    out["D_lo"], out["D_hi"] = (br[0] if br else (math.nan, math.nan))
    out["crossings"] = len(br)
    span = np.nanmax(m) - np.nanmin(m) if len(m) else math.nan
    jumps = [(abs(m[k + 1] - m[k]), D[k], D[k + 1]) for k in range(len(D) - 1)
             if np.isfinite(e[k] + e[k + 1]) and abs(m[k + 1] - m[k]) > e[k] + e[k + 1]]
    big = [j for j in jumps if j[0] >= SHARP_SHARE * span and br and br[0][0] <= j[1] and j[2] <= br[0][1]]
    if br and big:
        j = max(big)
        out.update(sharp=1, jump=j[0], jump_D_lo=j[1], jump_D_hi=j[2])
    else:
        out.update(sharp=0, jump=max(jumps)[0] if jumps else 0.0, jump_D_lo=math.nan, jump_D_hi=math.nan)
    return out


def transitions(df):
    return pd.DataFrame([transition(g.sort_values("D")) for _, g in df.groupby("Wo")])


def _interval(lo, hi):
    return f"[{lo:g}, {hi:g}]" if np.isfinite(lo) else "not located"


def section(df, tr, electro=None, d_reach=None):
    """Markdown of the report section 'Where the bifurcation is', every sentence computed from the tables."""
    out = ["## Where the bifurcation is (`snakemake regime_map`)", "",
           "![regime map](figures/regime_map_lines.png)", "", "![regime map grid](figures/regime_map_grid.png)", "",
           "![electrophysiology](figures/regime_map_electro.png)", "",
           f"Mean U* ± error (resolution + 95 % statistical) against D at {len(set(df.D))} values of D "
           f"({df.D.min():g} … {df.D.max():g}) for Wo = " + ", ".join(f"{w:g}" for w in sorted(set(df.Wo)))
           + f" ({len(df)} runs, N = {','.join(map(str, sorted(set(df.N))))}). D* brackets the sign change between "
           "the nearest points whose sign is resolved (|U*| > error); without a resolved sign change, the crossing "
           "of half the D = 100 value. Sharp: one neighbouring pair differs beyond both errors and carries ≥ "
           f"{SHARP_SHARE:.0%} of the curve's range.", ""]
    out += ["D_reach (the pulse first reaches the far end of the section within one beat, cable alone): "
            + (_interval(*d_reach) if d_reach is not None else "not bracketed by the electrophysiology D grid") + ".",
            ""]
    for r in tr.itertuples():
        g = df[df.Wo == r.Wo].sort_values("D")
        unresolved = int((g.sign_resolved == 0).sum())
        text = (f"- Wo = {r.Wo:g}: U* runs from {g.mean_u_star.iloc[0]:+.3f} at D = {g.D.iloc[0]:g} to "
                f"{g.mean_u_star.iloc[-1]:+.3f} at D = {g.D.iloc[-1]:g}; {unresolved} of {len(g)} points have an "
                f"unresolved sign. D* ({r.kind}) in {_interval(r.D_lo, r.D_hi)}"
                + (f" ({r.crossings} crossings)" if r.crossings > 1 else "") + "; "
                + (f"a sharp jump of {r.jump:.3f} between D = {r.jump_D_lo:g} and {r.jump_D_hi:g}" if r.sharp else
                   "a smooth crossover (no single step beyond the errors carries half the change)"))
        if d_reach is not None and np.isfinite(r.D_lo):
            overlap = r.D_lo <= d_reach[1] and d_reach[0] <= r.D_hi
            text += f"; D* and D_reach {'overlap' if overlap else 'do not overlap'}"
        out.append(text + ".")
    out.append("")
    cols = ["Wo", "kind", "D_lo", "D_hi", "crossings", "sharp", "jump", "jump_D_lo", "jump_D_hi"]
    out += [md_table(tr, cols), ""]
    if electro is not None and len(electro):
        out += ["Electrophysiology on the same D grid (and finer), rule `regime_map_table`:", "",
                md_table(electro, [c for c in electro.columns if c not in ("counts_at_beat_starts",)]), ""]
    return "\n".join(out)
