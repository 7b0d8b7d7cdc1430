"""`python -m solver draw CONFIG --out geometry.png`: the racetrack geometry as in the paper's figure
(stiff parts black, flexible red, pericardium blue, muscles grey, measuring cross-section green)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .model import box_lengths  # noqa: E402
from .scenes.racetrack import build_structure  # noqa: E402

COLOURS = {"rigid_outer": "k", "rigid_inner": "k", "flexible_outer": "r", "flexible_inner": "r",
           "pericardium": "b", "membrane": "r"}


def draw(cfg, out):
    if cfg["scene"]["type"] != "racetrack":
        raise SystemExit("draw: only scene.type = racetrack has a geometry figure")
    fig = figure(cfg)
    fig.savefig(out, dpi=150)
    plt.close(fig)
    return out


def figure(cfg):
    """The geometry figure of a racetrack config, in the config's own lengths (the box is 0 ≤ x ≤ grid.length,
    0 ≤ y ≤ its height: positions are not divided by the box side)."""
    geo, st, idx = build_structure(cfg)
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    fo, fi = st.groups["flexible_outer"], st.groups["flexible_inner"]
    for a, b in zip(fi, fo):
        ax.plot(st.X[[a, b], 0], st.X[[a, b], 1], color="0.6", lw=0.5, zorder=1)
    for name, ix in st.groups.items():
        ax.plot(st.X[ix, 0], st.X[ix, 1], ".", ms=2, color=COLOURS.get(name, "k"), zorder=2,
                label={"rigid_outer": "stiff (target points)", "flexible_outer": "flexible (springs + beams)",
                       "pericardium": "pericardium (target points)"}.get(name))
    ax.plot(geo.section[:, 0], geo.section[:, 1], "g-", lw=2, label="measuring cross-section", zorder=3)
    ax.plot([], [], color="0.6", lw=0.8, label="muscle springs")
    Lx, Ly = box_lengths(cfg)
    ax.set_xlim(0, Lx)
    ax.set_ylim(0, Ly)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(f"racetrack heart tube: {st.nb} points, {len(fo)} muscles, N = {cfg['grid']['n']}")
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    return fig
