"""Largest stable fixed dt against the stiffness multiplier, per Wo, with the auto step and the estimate."""
from .style import save, subplots


def plot(bis, outputs):
    fig, ax = subplots(figsize=(6.0, 4.0))
    for k, (Wo, g) in enumerate(bis.groupby("Wo")):
        g = g.sort_values("stiffness")
        ax.loglog(g.stiffness, g.largest_stable_dt, "o-", color=f"C{k}", label=f"largest stable dt, Wo = {Wo:g}")
        ax.loglog(g.stiffness, g.dt, "s--", color=f"C{k}", ms=3, label=f"dt auto, Wo = {Wo:g}")
        ax.loglog(g.stiffness, g.limit_combined, ":", color=f"C{k}", label=f"estimate 2/√λmax, Wo = {Wo:g}")
    ax.set_xlabel("stiffness multiplier")
    ax.set_ylabel("time step (beats)")
    ax.legend(fontsize=6)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    save(fig, outputs)
