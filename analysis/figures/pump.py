"""The pump itself, drawn from runs that stored markers and fields over their last beat (`pictures:` in the
study config): the paper's electro-dynamic schematic from data (tube, muscles coloured by activation, the FHN
potential along the tube, the section flux) and the flow at the same phases (vorticity and velocity). One row
per run, one column per phase of analysis.runs.phases."""
import numpy as np
import xarray as xr

from analysis.runs.phases import NAMES, choose
from solver import picture

from .style import plt, save, subplots


def load(paths):
    """Runs sorted by D (descending: the travelling wave first)."""
    dss = [xr.open_dataset(p) for p in paths]
    return sorted(dss, key=lambda d: -float(d.attrs["scene_D"]))


def phases(ds):
    """The four phase times of the complete beat inside the stored window (the whole window when the run is
    shorter than a beat), from the station potentials there."""
    t, tm = ds.cable_time.values, ds.marker_time.values
    sel = (t >= tm[0] - 1e-12) & (t <= tm[-1] + 1e-12)
    period = 1.0 / float(ds.attrs.get("scene_frequency", 1.0))
    tt = t[sel]
    return choose(tt, ds.v.values[sel], ds.station.values, ds.pacemaker_region.values.astype(bool), period,
                  beat=_window_beat(tt, period))


def _window_beat(tt, period):
    """The beat that the stored window covers (the one holding its midpoint) when the window spans most of it,
    else None (the whole window: runs shorter than a beat)."""
    k = int(np.floor(0.5 * (tt[0] + tt[-1]) / period))
    return k if tt[-1] - tt[0] >= 0.9 * period else None


def _label(ds):
    return f"D = {float(ds.attrs['scene_D']):g}, Wo = {float(ds.attrs['scene_womersley']):g}"


def schematic(paths, outputs):
    """Tube, muscles and FHN potential at the four phases; returns the (closed) figure and the phases."""
    dss = load(paths)
    fig = plt.figure(figsize=(13, 3.6 * len(dss)), constrained_layout=True)
    grid = fig.add_gridspec(2 * len(dss), 4, height_ratios=[0.55, 1.6] * len(dss))
    chosen, lc = [], None
    for r, ds in enumerate(dss):
        ph = phases(ds)
        chosen.append(ph)
        frame = picture.box(ds)
        t, u = ds.time.values, ds.u_star.values
        tm = ds.marker_time.values
        for c, name in enumerate(NAMES):
            k = picture.nearest_index(tm, ph["times"][name])
            v = picture.station_potential(ds, tm[k])
            act = picture.activation(v)
            top, ax = fig.add_subplot(grid[2 * r, c]), fig.add_subplot(grid[2 * r + 1, c])
            top.plot(ds.station.values, v, color="C1", lw=1)
            top.axhline(0, color="0.7", lw=0.5)
            top.axvline(ph["front"][name], color="C3", lw=0.8, ls=":")
            top.set(xlim=(0, 1), ylim=(-0.5, 1.5))
            top.tick_params(labelsize=6)
            top.set_ylabel("v", fontsize=7)
            what = f"{name} (least activation: mean k_e/k_m {act.mean():.2f})" if name == "rest" else name
            top.set_title(f"{_label(ds)}: {what}\nt = {tm[k]:.2f} T, U* = {np.interp(tm[k], t, u):+.3f}, "
                          f"pulse front {ph['front'][name]:.2f}", fontsize=8)
            lc = picture.draw_tube(ax, ds, k, act, frame=frame)
            ax.tick_params(labelsize=6)
    if lc is not None:
        cb = fig.colorbar(lc, ax=fig.axes, shrink=0.6, pad=0.01)
        cb.set_label("muscle activation k_e / k_m = max(v, 0)$^4$")
    fig.suptitle("The pump from the runs: flexible walls (red), muscles coloured by activation; above each panel "
                 "the FHN potential v along the section (0: pacemaker end; dotted: the newest pulse's front)",
                 fontsize=9)
    save(fig, outputs)
    return fig, chosen


def flow(paths, outputs):
    """Vorticity (symmetric scale per run, 1/T; T = 1/f, one beat) and velocity in and around the flexible section
    at the four phases."""
    dss = load(paths)
    fig, axes = subplots(len(dss), 4, figsize=(13, 2.6 * len(dss)), squeeze=False, constrained_layout=True)
    for r, ds in enumerate(dss):
        ph = phases(ds)
        frame = picture.box(ds)
        tf = ds.field_time.values
        idx = [picture.nearest_index(tf, ph["times"][n]) for n in NAMES]
        vmax = picture.vorticity_scale(ds, idx, frame, q=97.0)      # a common scale per run; the firing
        speed = picture.speed_scale(ds, idx, frame, q=97.0)         # squeeze saturates it
        mesh = None
        for c, (name, j) in enumerate(zip(NAMES, idx)):
            ax = axes[r, c]
            mesh = picture.draw_flow(ax, ds, j, frame, vmax, speed)
            k = picture.nearest_index(ds.marker_time.values, tf[j])
            picture.draw_tube(ax, ds, k, frame=frame, lw=1.2, muscles=False)
            ax.set_title(f"{_label(ds)}: {name}, t = {tf[j]:.2f} T, U* = "
                         f"{np.interp(tf[j], ds.time.values, ds.u_star.values):+.3f}", fontsize=8)
            ax.tick_params(labelsize=6)
        cb = fig.colorbar(mesh, ax=axes[r, :], shrink=0.9, pad=0.01)
        cb.set_label(f"vorticity ω (1/T), ±{vmax:.3g}\narrow of 3 cells: |u| = {speed:.2g} L/T", fontsize=7)
    fig.suptitle("Flow at the same phases: vorticity and velocity around the constriction", fontsize=9)
    save(fig, outputs)
    return fig
