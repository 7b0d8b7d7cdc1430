"""Closed elastic membrane of springs (an ellipse, or a circle when a = b) in a periodic box."""
import numpy as np

from ..schema import Spec
from ..forces import Springs
from ..model import IBModel, box_lengths, make_grid
from ..simulation import Recorder
from ..structure import Structure
from .scene import Scene

SCHEMA = {
    "a": Spec("number", 0.3, "semi-axis along x", lo=0, lo_open=True, units="L"),
    "b": Spec("number", 0.2, "semi-axis along y", lo=0, lo_open=True, units="L"),
    "stiffness": Spec("number", 1.0, "membrane stiffness K: per-link spring constant k = K/ds (zero rest length: tension = K·link/ds)",
                      lo=0, lo_open=True, units="M L T-2"),
    "rest_length": Spec("number", 0.0, "rest length as a fraction of the initial link length", lo=0, hi=1),
    "spacing": Spec("number", 0.5, "target point spacing as a fraction of h", lo=0.05, hi=2.0),
}


def check(cfg):
    s, L = cfg["scene"], min(box_lengths(cfg))
    side = "grid.length" if cfg["grid"].get("height", "auto") == "auto" else "min(grid.length, grid.height)"
    return [f"scene.{k}: must be < {0.45 * L:.4g} (0.45 × {side}) to fit the box (got {s[k]})"
            for k in ("a", "b") if s[k] >= 0.45 * L]


def polygon_area(P):
    x, y = P[:, 0], P[:, 1]
    return 0.5 * np.abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def ellipse_points(a, b, c, ds):
    """Points equally spaced in arclength along the ellipse (perimeter quadrature on a fine polygon)."""
    th = np.linspace(0, 2 * np.pi, 20001)
    P = np.stack([a * np.cos(th), b * np.sin(th)], 1)
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
    n = max(int(np.ceil(s[-1] / ds)), 8)
    si = np.linspace(0, s[-1], n, endpoint=False)
    ti = np.interp(si, s, th)
    return np.stack([c[0] + a * np.cos(ti), c[1] + b * np.sin(ti)], 1)


def build(cfg):
    grid = make_grid(cfg)
    sc, fl = cfg["scene"], cfg["fluid"]
    ox, oy = cfg["grid"]["offset"]                # the structure's sub-grid position, in cells
    c = (0.5 * grid.length_x + ox * grid.h, 0.5 * grid.length_y + oy * grid.h)
    P = ellipse_points(sc["a"], sc["b"], c, sc["spacing"] * grid.h)
    st = Structure(ds=sc["spacing"] * grid.h)
    idx = st.add_group("membrane", P)
    st.finalize()
    nb = len(idx)
    link = np.linalg.norm(P[(np.arange(nb) + 1) % nb] - P, axis=1)
    k_link = sc["stiffness"] / st.ds
    springs = Springs(idx, np.roll(idx, -1), k_link, sc["rest_length"] * link, name="membrane_springs")
    model = IBModel(grid, fl["rho"], fl["mu"], st, [springs], kernel=fl["kernel"], store_pressure=True,
                    scheme=cfg["time"]["scheme"])
    area0 = polygon_area(P)
    R = np.sqrt(sc["a"] * sc["b"])

    Xg, Yg = np.meshgrid(grid.x, grid.y)          # pressure nodes; inside / outside masks built once
    rg = np.hypot(Xg - c[0], Yg - c[1])
    if grid.square:
        far = rg < 0.45 * grid.length
    else:                # a rectangular box: within 0.45 of each side from the centre (an ellipse of the box's aspect)
        far = np.hypot((Xg - c[0]) / grid.length_x, (Yg - c[1]) / grid.length_y) < 0.45
    inside, outside = rg < 0.5 * R, (rg > 1.5 * R) & far

    def sample(m):
        X = m.X
        r = np.linalg.norm(X - np.array(c), axis=1)
        p = m.fluid.pressure()
        dp = p[inside].mean() - p[outside].mean()
        return {"area": polygon_area(X), "area_change": polygon_area(X) / area0 - 1,
                "x_extent": X[:, 0].max() - X[:, 0].min(), "y_extent": X[:, 1].max() - X[:, 1].min(),
                "radius_spread": (r.max() - r.min()) / R, "pressure_jump": dp}
    meta = {"area": ((), "L2", "enclosed area"), "area_change": ((), "1", "relative enclosed-area change"),
            "x_extent": ((), "L", "membrane extent along x"), "y_extent": ((), "L", "membrane extent along y"),
            "radius_spread": ((), "1", "(max r - min r)/sqrt(ab)"),
            "pressure_jump": ((), "M T-2", "mean pressure inside minus outside")}
    rec = Recorder("time", cfg["output"]["every"], sample, meta)

    def finish(sim):
        return {"n_points": nb, "reference_radius": R, "link_stiffness": k_link, "discrete_laplace_jump": 2 * k_link * np.sin(np.pi / nb)}
    return Scene(model, "relaxing elastic ellipse", [rec], finish=finish,
                 u_scale=velocity_scale(sc, springs, P, fl["rho"]))


def velocity_scale(sc, springs, P, rho):
    """Peak speed of the relaxation: mode-2 frequency of a membrane of tension T (ω₂² = 3T/(ρR³), Lamb)
    times the shape amplitude |a − b|/2 (an upper bound: viscosity only slows it); 0 for a circle."""
    L = np.linalg.norm(P[springs.b] - P[springs.a], axis=1)
    T = float(np.mean(springs.stiffness * np.abs(L - springs.rest)))
    R = np.sqrt(sc["a"] * sc["b"])
    return np.sqrt(3.0 * T / (rho * R**3)) * 0.5 * abs(sc["a"] - sc["b"])
