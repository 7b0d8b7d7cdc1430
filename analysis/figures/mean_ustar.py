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


def resolution_errors(convergence_csv, n_default):
    """{D: |mean U*(default N) − mean U*(finest N)|} from the convergence table (N path)."""
    c = pd.read_csv(convergence_csv)
    c = c[c.path == "N"]
    out = {}
    for case, g in c.groupby("case"):
        D = float(case.split(",")[0].split("=")[1])
        row = g[g.N == n_default]
        if len(row):
            out[D] = float(row.err_mean_vs_finest.iloc[0])
    return out


def _table(csv, errors=None):
    """The table with an `err` column: the resolution error of the convergence case with the nearest D."""
    df = pd.read_csv(csv)
    if errors:
        keys = np.array(sorted(errors))
        nearest = [keys[np.argmin(np.abs(np.log(keys) - np.log(D)))] for D in df.D]
        df["err"] = [errors[k] for k in nearest]
    else:
        df["err"] = 0.0
    return df


def _caption(errors, n_default):
    if not errors:
        return ""
    return (f"error bars: resolution error |U*(N={n_default}) − U*(finest N)| of the nearest convergence case\n("
            + ", ".join(f"D={D:g}: {e:.3f}" for D, e in sorted(errors.items())) + ")")


def vs_stiffness(csv, Wo, outputs, D_values=None, errors=None, n_default=128):
    df = _table(csv, errors)
    df = df[df.Wo == float(Wo)]
    D_values = D_values or sorted(df.D.unique())
    fig, ax = subplots(figsize=(6.0, 3.8))
    _lines(ax, df, "stiffness", D_values)
    ax.set_xscale("log")
    ticks = sorted(df.stiffness.unique())
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("stretching and bending stiffness / reference value")
    ax.set_ylabel("time-averaged " + USTAR)
    ax.set_title(f"Wo = {Wo:g}" + ("\n" + _caption(errors, n_default) if errors else ""), fontsize=7)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, outputs)


def vs_wo(csv, outputs, D_values=None, errors=None, n_default=128):
    df = _table(csv, errors)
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
    if errors:
        ax.set_title(_caption(errors, n_default), fontsize=7)
    ax.set_ylabel("time-averaged " + USTAR)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, outputs)
