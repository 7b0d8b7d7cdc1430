"""U*(t) at the top cross-section for a set of runs (the final beats of each)."""
import xarray as xr

from .style import TSTAR, USTAR, save, subplots


def plot(runs, label_key, title, outputs, beats_shown=3):
    fig, ax = subplots(figsize=(7.0, 3.6))
    dss = sorted((xr.open_dataset(p) for p in runs), key=lambda d: float(d.attrs[label_key]))
    for k, ds in enumerate(dss):
        n = int(ds.attrs["beats_used"])
        t, u = ds.time.values, ds.u_star.values
        first = max(0, n - beats_shown)
        sel = t >= first
        name = {"scene_D": "D", "scene_womersley": "Wo"}[label_key]
        ax.plot(t[sel] - first, u[sel], lw=0.8, color=f"C{k}",
                label=f"{name} = {float(ds.attrs[label_key]):g} (beats {first}-{n}, mean {float(ds.attrs['mean_u_star']):+.3f})")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel(TSTAR + " within the final beats shown")
    ax.set_ylabel(USTAR)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, outputs)
