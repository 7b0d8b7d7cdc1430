"""U*(t) at the top cross-section for a set of runs: the whole run from t* = 0, with an inset zoomed on late beats.

Runs that are not periodic (`periodic_tolerance_met` == 0) or whose Stokes layer is under one grid cell (or unknown)
are drawn dashed and say so in the legend."""
import math

import xarray as xr

from analysis.runs.beats import scalars, summary

from .style import FLAGGED, TSTAR, USTAR, save, subplots

NAMES = {"scene_D": "D", "scene_womersley": "Wo"}
INSET = [0.5, 0.55, 0.48, 0.37]     # inset position in main-axes fractions (the upper part is kept free of data)


def attr(a, key, default=math.nan):
    """Attribute `key` as a float, `default` when missing or not a number."""
    try:
        return float(a[key])
    except (KeyError, TypeError, ValueError):
        return default


def stokes_cells(a):
    """Stokes layer √(2ν/ω) in grid cells: the run's attribute, else from its fluid and grid attributes
    (older runs), else NaN."""
    s = attr(a, "stokes_layer_cells")
    if math.isnan(s):
        nu = attr(a, "fluid_mu") / attr(a, "fluid_rho")
        h = attr(a, "grid_length") / attr(a, "grid_n")
        s = math.sqrt(2 * nu / (2 * math.pi * attr(a, "scene_frequency", 1.0))) / h
    return s


def notes(a):
    """Legend notes of a run that is not periodic or whose flow is unresolved (Stokes layer < 1 cell or unknown)."""
    out = []
    if attr(a, "periodic_tolerance_met", 1.0) == 0:
        out.append("not periodic")
    s = stokes_cells(a)
    if math.isnan(s):
        out.append("Stokes layer unknown")
    elif s < 1:
        out.append(f"unresolved: Stokes layer {s:.2g} h")
    return out


def label(a, label_key, flags):
    ci = attr(a, "stat_error_u_star")
    mean = f"mean {attr(a, 'mean_u_star'):+.3f}" + ("" if math.isnan(ci) else f" ±{ci:.3f}")
    n = attr(a, "beats_used")
    beats = "" if math.isnan(n) else f" ({n:g} beats)"
    return f"{NAMES[label_key]} = {attr(a, label_key):g}{beats}: " + "; ".join([mean] + flags)


def complete_beats(ds):
    """Complete beats of a run: `beats_used`, else the whole beats in its time series."""
    n = attr(ds.attrs, "beats_used")
    if math.isnan(n):
        n = math.floor(float(ds.time.values[-1]) * attr(ds.attrs, "scene_frequency", 1.0) + 1e-2)
    return int(n)


def inset_window(dss, beats_shown=1, inset_beat=0):
    """(t0, t1) in beats of the inset: beats inset_beat … inset_beat + beats_shown − 1 (counted from 1), or
    (inset_beat = 0) the last `beats_shown` complete beats of the shortest run; clipped to the longest run."""
    start = inset_beat - 1 if inset_beat else max(0, min(complete_beats(ds) for ds in dss) - beats_shown)
    t_max = max(float(ds.time.values[-1]) * attr(ds.attrs, "scene_frequency", 1.0) for ds in dss)
    start = min(start, max(0.0, t_max - beats_shown))
    return float(start), min(float(start + beats_shown), t_max)


def window_text(t0, t1, chosen):
    whole = t0 == int(t0) and t1 == int(t1)
    which = (f"beat {t1:g}" if t1 - t0 == 1 else f"beats {t0 + 1:g}–{t1:g}") if whole else f"t* = {t0:g}–{t1:.3g}"
    return which + ("" if chosen else " (last complete of the shortest run)" if whole else " (no complete beat)")


def load(paths):
    """U*(t) of each run with its attributes and, for a solver run (it carries its `config`), the beat
    statistics of analysis.runs.beats."""
    out = []
    for p in paths:
        with xr.open_dataset(p) as ds:
            a = {**ds.attrs, **scalars(summary(ds))} if "config" in ds.attrs else dict(ds.attrs)
            out.append(ds[["u_star"]].load().assign_attrs(a))
    return out


def plot(runs, label_key, title, outputs, beats_shown=1, inset_beat=0):
    """Draw U*(t*) of `runs` (NetCDF paths), one line per run labelled by attribute `label_key`; returns the
    (closed) figure: main axes over the whole run, its inset (`ax.child_axes[0]`) over the beats shown."""
    dss = sorted(load(runs), key=lambda d: attr(d.attrs, label_key))
    t0, t1 = inset_window(dss, beats_shown, inset_beat)
    fig, ax = subplots(figsize=(7.0, 4.8))
    ins = ax.inset_axes(INSET)
    t_end, lo, hi = 0.0, 0.0, 0.0
    for k, ds in enumerate(dss):
        t = ds.time.values * attr(ds.attrs, "scene_frequency", 1.0)
        u = ds.u_star.values
        flags = notes(ds.attrs)
        ls = FLAGGED if flags else "-"
        ax.plot(t, u, lw=0.7, ls=ls, color=f"C{k}", label=label(ds.attrs, label_key, flags))
        sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
        ins.plot(t[sel], u[sel], lw=0.9, ls=ls, color=f"C{k}")
        t_end, lo, hi = max(t_end, float(t[-1])), min(lo, float(u.min())), max(hi, float(u.max()))
    for a in (ax, ins):
        a.axhline(0, color="k", lw=0.5)
    ax.set_xlim(0.0, t_end)
    pad = 0.05 * (hi - lo or 1.0)
    ax.set_ylim(lo - pad, hi + pad + (hi - lo + 2 * pad) * 1.0)   # free upper half for the inset
    ins.set_xlim(t0, t1)
    ins.tick_params(labelsize=6)
    ins.set_title(window_text(t0, t1, inset_beat), fontsize=7)
    ax.indicate_inset_zoom(ins, edgecolor="0.4")
    ax.set_xlabel(TSTAR + " (whole run)")
    ax.set_ylabel(USTAR)
    ci = any(not math.isnan(attr(ds.attrs, "stat_error_u_star")) for ds in dss)
    ax.set_title(title + "\n" + ("mean ±95 % CI over the averaged beats; " if ci else "")
                 + "dashed: not periodic or flow unresolved", fontsize=8)
    ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(0.0, -0.13), frameon=False)
    fig.tight_layout()
    save(fig, outputs)
    return fig
