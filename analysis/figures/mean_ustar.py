"""Time-averaged U* against the stiffness multiplier and against Wo, with the table's own error columns.

Error bar: `error_u_star` (resolution error + 95 % CI of the mean). Where it is unknown (NaN) the marker is
hollow and the bar is the 95 % CI only; a red ring marks two realisations that disagree (`reproducible` == 0),
with the replicate's mean as a small diamond; × marks runs that were not periodic at the maximum number of beats.
Tables without these columns (older reductions) are drawn without error bars."""
import math

import pandas as pd
from matplotlib.lines import Line2D

from .style import USTAR, save, subplots

OPTIONAL = {"variant": "base", "stat_error_u_star": math.nan, "error_u_star": math.nan, "reproducible": -1,
            "replicate_mean_u_star": math.nan, "periodic_tolerance_met": 1.0}
VARIANTS = {"base": ("-", "fixed $k_m$"),
            "fixed_occlusion": ("--", r"$k_m \propto$ stiffness (fixed static occlusion)")}
MARKS = {  # gid: legend handle
    "resolution_unknown": dict(marker="o", ls="", mfc="none", color="0.3", label="resolution error unknown "
                                                                                  "(bar: 95 % CI only)"),
    "disagree": dict(marker="o", ls="", ms=9, mfc="none", mec="red", label="two realisations disagree "
                                                                           "(diamond: the other's mean)"),
    "not_periodic": dict(marker="x", ls="", color="k", label="not periodic at max beats"),
}


def table(csv):
    """(table with every optional column filled in, whether it has the error column `error_u_star`)."""
    df = pd.read_csv(csv)
    has_errors = "error_u_star" in df
    for k, v in OPTIONAL.items():
        if k not in df:
            df[k] = v
    df["variant"] = df["variant"].fillna("base")
    return df, has_errors


def caption(has_errors):
    if not has_errors:
        return "no error bars: the table has no error_u_star column"
    return ("error bars: resolution error (grid refinement) + 95 % CI of the mean over beats;\n"
            "hollow: resolution error unknown, bar = 95 % CI only")


def _series(ax, sub, x, color, ls, has_errors):
    """One D of one variant: the line, its markers and bars, and the not-periodic / disagree marks.
    Returns the set of mark gids drawn."""
    sub = sub.sort_values(x)
    y = sub.mean_u_star
    ax.plot(sub[x], y, ls=ls, lw=1.0, color=color)
    drawn = set()
    if not has_errors:
        ax.plot(sub[x], y, "o", ms=4, color=color, gid="point")
    else:
        known, unknown = sub[sub.error_u_star.notna()], sub[sub.error_u_star.isna()]
        if len(known):
            eb = ax.errorbar(known[x], known.mean_u_star, yerr=known.error_u_star, fmt="o", ms=4, capsize=2,
                             color=color)
            eb.lines[0].set_gid("point")
        if len(unknown):
            ci = unknown.stat_error_u_star
            eb = ax.errorbar(unknown[x], unknown.mean_u_star, yerr=ci if ci.notna().any() else None, fmt="o",
                             ms=4, mfc="none", capsize=2, color=color)
            eb.lines[0].set_gid("resolution_unknown")
            drawn.add("resolution_unknown")
    bad = sub[sub.periodic_tolerance_met < 1]
    if len(bad):
        ax.plot(bad[x], bad.mean_u_star, "x", color="k", ms=7, gid="not_periodic")
        drawn.add("not_periodic")
    dis = sub[sub.reproducible == 0]
    if len(dis):
        ax.plot(dis[x], dis.mean_u_star, "o", ms=9, mfc="none", mec="red", mew=1.2, gid="disagree")
        rep = dis[dis.replicate_mean_u_star.notna()]
        ax.plot(rep[x], rep.replicate_mean_u_star, "d", ms=4, color=color, mec="red", gid="replicate")
        drawn.add("disagree")
    return drawn


def _legend(ax, D_values, marks, variants=()):
    handles = [Line2D([], [], marker="o", ms=4, color=f"C{k}", label=f"D = {D:g}") for k, D in D_values]
    handles += [Line2D([], [], ls=VARIANTS[v][0], color="k", label=VARIANTS[v][1]) for v in variants]
    handles += [Line2D([], [], **MARKS[g]) for g in MARKS if g in marks]
    ax.legend(handles=handles, fontsize=7)


def _finish(ax, fig, xlabel, title, outputs):
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("time-averaged " + USTAR)
    ax.set_title(title, fontsize=7)
    fig.tight_layout()
    save(fig, outputs)
    return fig


def vs_stiffness(csv, Wo, outputs, D_values=None):
    """Mean U* against the stiffness multiplier at Wo, one colour per D; variant base solid (fixed k_m) and, when
    the table has it, variant fixed_occlusion dashed (k_m scaled with stiffness). Returns the (closed) figure."""
    df, has_errors = table(csv)
    df = df[(df.Wo == float(Wo)) & df.variant.isin(list(VARIANTS))]
    D_values = D_values or sorted(df.D.unique())
    fig, ax = subplots(figsize=(6.0, 4.0))
    drawn, marks, variants = [], set(), []
    for D in D_values:
        k = len(drawn)
        base = df[(df.D == D) & (df.variant == "base")]
        for v, (ls, _) in VARIANTS.items():
            sub = df[(df.D == D) & (df.variant == v)]
            if v != "base" and len(sub) and not (sub.stiffness == 1.0).any():
                sub = pd.concat([sub, base[base.stiffness == 1.0]])   # at stiffness 1 both are the same run
            if len(sub) > 1:
                marks |= _series(ax, sub, "stiffness", f"C{k}", ls, has_errors)
                drawn += [(k, D)] if (k, D) not in drawn else []
                variants += [v] if v not in variants else []
    ax.set_xscale("log")
    ticks = sorted(df.stiffness.unique())
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    _legend(ax, drawn, marks, variants if len(variants) > 1 else ())
    return _finish(ax, fig, "stretching and bending stiffness / reference value",
                   f"Wo = {Wo:g}\n" + caption(has_errors), outputs)


def vs_wo(csv, outputs, D_values=None):
    """Mean U* against Wo for variant base at stiffness 1, one colour per D. Returns the (closed) figure."""
    df, has_errors = table(csv)
    df = df[(df.stiffness == 1.0) & (df.variant == "base")]
    D_values = D_values or sorted(df.D.unique())
    fig, ax = subplots(figsize=(6.0, 4.0))
    drawn, marks = [], set()
    for D in D_values:
        sub = df[df.D == D]
        if len(sub) > 1:
            marks |= _series(ax, sub, "Wo", f"C{len(drawn)}", "-", has_errors)
            drawn.append((len(drawn), D))
    ax.set_xscale("log")
    _legend(ax, drawn, marks)
    return _finish(ax, fig, "Womersley number Wo", caption(has_errors), outputs)


def vs_wo_tiers(default_csv, resolved_csv, outputs):
    """Mean U* against Wo per D, the default tier (dots, thin) beside the resolved tier (squares, thick; each
    point's own levels), so a reader sees which branch the resolution moved. Returns the (closed) figure."""
    df, has_errors = table(default_csv)
    df = df[(df.stiffness == 1.0) & (df.variant == "base")]
    res = pd.read_csv(resolved_csv)
    D_values = sorted(res.D.unique())
    fig, axes = subplots(1, len(D_values), figsize=(3.0 * len(D_values), 3.4), sharey=True, squeeze=False)
    for k, (ax, D) in enumerate(zip(axes[0], D_values)):
        d, r = df[df.D == D].sort_values("Wo"), res[res.D == D].sort_values("Wo")
        d = d[d.Wo <= r.Wo.max() * 1.01] if len(r) else d
        eb = ax.errorbar(d.Wo, d.mean_u_star, yerr=d.error_u_star if has_errors else None, fmt="o-", ms=3, lw=0.8,
                         capsize=2, color="0.55", label=f"default tier (N = {','.join(map(str, sorted(set(d.N))))})")
        eb.lines[0].set_gid("default")
        eb = ax.errorbar(r.Wo * 1.06, r.mean_u_star, yerr=r.error_u_star, fmt="s-", ms=4, lw=1.4, capsize=2,
                         color=f"C{k}", label="resolved tier (own levels)")
        eb.lines[0].set_gid("resolved")
        ax.set_xscale("log")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_title(f"D = {D:g}", fontsize=8)
        ax.set_xlabel("Wo")
        ax.legend(fontsize=6)
    axes[0][0].set_ylabel("time-averaged " + USTAR)
    fig.suptitle("resolved value: the point's finest level ± its grid-convergence index (Celik et al. 2008) + dt "
                 "and statistical errors", fontsize=7)
    fig.tight_layout()
    save(fig, outputs)
    return fig
