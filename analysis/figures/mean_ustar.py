"""Time-averaged U* against the stiffness multiplier and against Wo (from the table)."""
import numpy as np
import pandas as pd

from .style import USTAR, save, subplots


def _lines(ax, df, x, D_values):
    """One errorbar line of mean U* against column x per D; returns the rows drawn."""
    drawn = []
    for k, D in enumerate(D_values):
        sub = df[df.D == D].sort_values(x)
        if len(sub) > 1:
            ax.errorbar(sub[x], sub["mean_u_star"], yerr=sub["err"], marker="o", ms=4, capsize=2, color=f"C{k}",
                        label=f"D = {D:g}")
            drawn.append(sub)
    return drawn


def _table(csv, error=0.0):
    df = pd.read_csv(csv)
    df["err"] = np.abs(df["mean_u_star"]) * error
    return df


def vs_stiffness(csv, Wo, outputs, D_values=None, error=0.0):
    df = _table(csv, error)
    df = df[df.Wo == float(Wo)]
    D_values = D_values or sorted(df.D.unique())
    fig, ax = subplots(figsize=(6.0, 3.8))
    _lines(ax, df, "stiffness", D_values)
    ax.set_xscale("log")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("stretching and bending stiffness / reference value")
    ax.set_ylabel("time-averaged " + USTAR)
    ax.set_title(f"Wo = {Wo:g}; error bars: convergence-study error ({100 * error:.0f} %)" if error else
                 f"Wo = {Wo:g}", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, outputs)


def vs_wo(csv, outputs, D_values=None, error=0.0):
    df = _table(csv, error)
    df = df[df.stiffness == 1.0]
    D_values = D_values or sorted(df.D.unique())
    fig, ax = subplots(figsize=(6.0, 3.8))
    for sub in _lines(ax, df, "Wo", D_values):
        bad = sub[sub.periodic_tolerance_met < 1]
        ax.plot(bad.Wo, bad.mean_u_star, "x", color="k", ms=7)
    ax.plot([], [], "x", color="k", label="not periodic at max beats")
    ax.set_xscale("log")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("Womersley number Wo")
    ax.set_ylabel("time-averaged " + USTAR)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, outputs)
