"""The bifurcation map figures: U* against D per Wo with error bars; the (D, Wo) map with unresolved signs
marked; the electrophysiology behind it (pulse speed against √D, reach, pulses at the beat start)."""
import numpy as np

from .style import USTAR, save, subplots


def lines(df, tr, outputs):
    fig, ax = subplots(figsize=(6.4, 3.9))
    for k, (Wo, g) in enumerate(df.groupby("Wo")):
        g = g.sort_values("D")
        err = np.where(np.isfinite(g.error_u_star), g.error_u_star, g.stat_error_u_star.fillna(0))
        ax.errorbar(g.D, g.mean_u_star, yerr=err, marker="o", ms=4, capsize=2, color=f"C{k}", label=f"Wo = {Wo:g}")
        bad = g[g.sign_resolved == 0]
        ax.plot(bad.D, bad.mean_u_star, "o", mfc="white", color=f"C{k}", ms=4, zorder=5)
        t = tr[tr.Wo == Wo]
        if len(t) and np.isfinite(t.D_lo.iloc[0]):
            ax.axvspan(t.D_lo.iloc[0], t.D_hi.iloc[0], color=f"C{k}", alpha=0.12)
    ax.plot([], [], "o", mfc="white", color="k", label="sign not resolved")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xscale("log")
    ax.set_xlabel("FHN diffusivity D")
    ax.set_ylabel("time-averaged " + USTAR)
    ax.set_title("error bars: resolution + 95 % statistical; bands: D* bracket", fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, outputs)


def grid(df, outputs):
    fig, ax = subplots(figsize=(6.4, 3.2))
    Ds, Wos = sorted(df.D.unique()), sorted(df.Wo.unique())
    Z = np.full((len(Wos), len(Ds)), np.nan)
    for r in df.itertuples():
        Z[Wos.index(r.Wo), Ds.index(r.D)] = r.mean_u_star
    lim = np.nanmax(np.abs(Z)) if np.isfinite(Z).any() else 1.0
    im = ax.pcolormesh(np.arange(len(Ds) + 1), np.arange(len(Wos) + 1), Z, cmap="RdBu_r", vmin=-lim, vmax=lim)
    for r in df[df.sign_resolved == 0].itertuples():
        ax.plot(Ds.index(r.D) + 0.5, Wos.index(r.Wo) + 0.5, "x", color="k", ms=5)
    ax.set_xticks(np.arange(len(Ds)) + 0.5, [f"{D:g}" for D in Ds], rotation=90, fontsize=6)
    ax.set_yticks(np.arange(len(Wos)) + 0.5, [f"{w:g}" for w in Wos])
    ax.set_xlabel("D")
    ax.set_ylabel("Wo")
    ax.set_title("mean " + USTAR + " (x: sign not resolved by the error)", fontsize=8)
    fig.colorbar(im, ax=ax, label=USTAR)
    fig.tight_layout()
    save(fig, outputs)


def electro(e, outputs):
    fig, axes = subplots(1, 3, figsize=(9.0, 3.0))
    D = e.D.values
    axes[0].loglog(D, e.pulse_speed, "o-", ms=3, label="measured")
    ok = np.isfinite(e.speed_over_sqrt_D)
    if ok.any():
        c = np.nanmedian(e.speed_over_sqrt_D)
        axes[0].loglog(D, c * np.sqrt(D), "k--", lw=0.8, label=f"{c:.3g}·√D")
    axes[0].set_ylabel("pulse speed (FHN units)")
    axes[0].legend(fontsize=7)
    axes[1].semilogx(D, e.reach_fraction, "o-", ms=3)
    axes[1].set_ylabel("reach within a beat / section")
    axes[2].semilogx(D, e.pulses_at_beat_start, "o-", ms=3)
    axes[2].set_ylabel("pulses at a beat start (paced)")
    for a in axes:
        a.set_xlabel("D")
    fig.tight_layout()
    save(fig, outputs)
