"""The pump itself, drawn from runs that stored markers and fields over their last beat (`pictures:` in the
study config): the paper's electro-dynamic schematic from data (tube, muscles coloured by activation, the FHN
potential along the tube, the section flux) and the flow at the same phases (vorticity and velocity). One row
per run, one column per phase of analysis.phases."""
import numpy as np
import xarray as xr

from solver import picture

from ..phases import NAMES, choose
from .style import save, subplots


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
    """The complete beat inside the stored window, else None (the whole window: runs shorter than a beat)."""
    k = int(np.floor(tt[-1] / period + 1e-9)) - 1
    return k if k >= 0 and tt[0] <= k * period + 0.05 * period else None


def _label(ds):
    return f"D = {float(ds.attrs['scene_D']):g}, Wo = {float(ds.attrs['scene_womersley']):g}"


def schematic(paths, outputs):
    """Tube, muscles and FHN potential at the four phases; returns the (closed) figure and the phases."""
    dss = load(paths)
    fig, axes = subplots(len(dss), 4, figsize=(13, 2.9 * len(dss)), squeeze=False)
    chosen = []
    lc = None
    for r, ds in enumerate(dss):
        ph = phases(ds)
        chosen.append(ph)
        frame = picture.box(ds)
        t, u = ds.time.values, ds.u_star.values
        for c, name in enumerate(NAMES):
            ax, tp = axes[r, c], ph["times"][name]
            k = picture.nearest_index(ds.marker_time.values, tp)
            tk = float(ds.marker_time.values[k])
            v = picture.station_potential(ds, tk)
            lc = picture.draw_tube(ax, ds, k, picture.activation(v), frame=frame)
            ax.set_title(f"{_label(ds)}: {name}\nt = {tk:.2f} T, U* = {np.interp(tk, t, u):+.3f}, "
                         f"front {ph['front'][name]:.2f}", fontsize=8)
            ax.tick_params(labelsize=6)
            ins = ax.inset_axes([0.08, 0.72, 0.84, 0.25])
            ins.plot(ds.station.values, v, color="C1", lw=1)
            ins.axhline(0, color="0.7", lw=0.5)
            ins.set_ylim(-0.5, 1.5)
            ins.set_xlim(0, 1)
            ins.tick_params(labelsize=5)
            ins.set_ylabel("v", fontsize=6)
            ins.patch.set_alpha(0.6)
    if lc is not None:
        cb = fig.colorbar(lc, ax=axes, shrink=0.8, pad=0.01)
        cb.set_label("muscle activation k_e / k_m = max(v, 0)$^4$")
    fig.suptitle("The pump from the runs: walls (red), muscles coloured by activation, FHN potential v along the "
                 "section (inset, 0 = pacemaker end)", fontsize=9)
    save(fig, outputs)
    return fig, chosen


def flow(paths, outputs):
    """Vorticity (symmetric scale, 1/T) and velocity in and around the flexible section at the four phases."""
    dss = load(paths)
    fig, axes = subplots(len(dss), 4, figsize=(13, 2.9 * len(dss)), squeeze=False)
    for r, ds in enumerate(dss):
        ph = phases(ds)
        frame = picture.box(ds)
        tf = ds.field_time.values
        idx = [picture.nearest_index(tf, ph["times"][n]) for n in NAMES]
        vmax = picture.vorticity_scale(ds, idx, frame)
        speed = picture.speed_scale(ds, idx, frame)
        mesh = None
        for c, (name, j) in enumerate(zip(NAMES, idx)):
            ax = axes[r, c]
            mesh = picture.draw_flow(ax, ds, j, frame, vmax, speed)
            k = picture.nearest_index(ds.marker_time.values, tf[j])
            picture.draw_tube(ax, ds, k, frame=frame, lw=1.2)
            ax.set_title(f"{_label(ds)}: {name}, t = {tf[j]:.2f} T", fontsize=8)
            ax.tick_params(labelsize=6)
        cb = fig.colorbar(mesh, ax=axes[r, :], shrink=0.9, pad=0.01)
        cb.set_label(f"vorticity (1/T), ±{vmax:.3g}; arrows: 3 cells = |u| {speed:.2g} L/T", fontsize=7)
    fig.suptitle("Flow at the same phases: vorticity and velocity around the constriction", fontsize=9)
    save(fig, outputs)
    return fig
