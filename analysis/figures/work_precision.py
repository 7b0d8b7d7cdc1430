"""Work-precision: error (log) against wall seconds per beat (log; `x` column, default wall_time_s), one line per
case and refinement path."""
import numpy as np

from .style import save, subplots


def plot(df, err_mean, err_wave, outputs, title, x="wall_time_s", xlabel="wall time (s)"):
    fig, axes = subplots(1, 2, figsize=(9.0, 3.8))
    for k, ((case, path), g) in enumerate(df.groupby(["case", "path"], sort=False)):
        g = g.sort_values(x)
        for ax, col in zip(axes, (err_mean, err_wave)):
            y = g[col].replace(0, np.nan)
            ax.loglog(g[x], y, "o-", color=f"C{k}", label=f"{case}, refine {path}")
    axes[0].set_ylabel("error of the mean" if "richardson" in err_mean else err_mean)
    axes[1].set_ylabel("relative error of the waveform" if "l2" in err_wave else err_wave)
    for ax in axes:
        ax.set_xlabel(xlabel)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=6)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    save(fig, outputs)
