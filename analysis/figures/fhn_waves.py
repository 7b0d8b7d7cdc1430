"""FHN travelling waves for several D (fhn_cable runs: no fluid, no structure)."""
import json

import numpy as np
import xarray as xr

from .style import save, subplots


def plot(runs, outputs, times=(0.05, 0.2, 0.4, 0.6, 0.8)):
    dss = sorted((xr.open_dataset(p) for p in runs), key=lambda d: float(d.attrs["scene_D"]))
    fig, axes = subplots(len(dss), 1, figsize=(6.4, 1.9 * len(dss)), sharex=True, squeeze=False)
    for ax, ds in zip(axes[:, 0], dss):
        section = float(ds.attrs["scene_fhn_length"])
        e0 = float(json.loads(ds.attrs["scene_fhn_excitable"])[0])
        x = e0 + ds.s.values / section
        for k, t in enumerate(times):
            i = int(np.argmin(np.abs(ds.time.values - t)))
            ax.plot(x, ds.v.values[i], color=f"C{k}", label=f"$t^*$ = {ds.time.values[i]:.2f}")
        reach = float(np.nanmax(ds.reach.values))
        ax.set_title(f"D = {float(ds.attrs['scene_D']):g}: max reach {reach:.0f} FHN lengths "
                     f"({100 * reach / section:.0f} % of the section) in {ds.time.values[-1]:.1f} beat",
                     fontsize=9)
        ax.set_ylabel("v")
        ax.set_ylim(-0.4, 1.4)
    axes[0, 0].legend(fontsize=7, ncol=len(times), loc="upper right")
    axes[-1, 0].set_xlabel("position along the flexible section (fraction)")
    fig.tight_layout()
    save(fig, outputs)
