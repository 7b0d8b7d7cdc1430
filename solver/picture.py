"""Pictures of the pump from a run file that stored markers (`output.markers`) and, optionally, fields
(`output.fields: [u, v, omega]`): the flexible section's walls, its muscles coloured by their activation
max(v, 0)⁴ (= k_e/k_m), the vorticity and velocity around the constriction; and `python -m solver movie`.

Used by the movie command and by analysis/figures/pump.py. Times are in beats (racetrack: 1 time unit)."""
import numpy as np

ACTIVATION_MAX = 1.314 ** 4      # (k_e/k_m) at the FHN peak potential v_peak = 1.314
WALLS = ("flexible_outer", "flexible_inner")
HELD = ("rigid_outer", "rigid_inner", "pericardium")


class NoMarkers(ValueError):
    """The run did not store Lagrangian positions."""


def groups(ds):
    """Point indices of each structure group (in the order the scene added them)."""
    if "group" not in ds:
        raise NoMarkers("the run stored no markers: set output.markers: true (and output.markers_every, "
                        "output.keep_last) and run it again")
    g = ds.group.values.astype(str)
    return {name: np.nonzero(g == name)[0] for name in np.unique(g)}


def box(ds, margin=None):
    """(x0, x1, y0, y1) around the flexible walls over every stored frame, with `margin` (default one tube
    diameter, from the config) on each side."""
    gr = groups(ds)
    idx = np.concatenate([gr[w] for w in WALLS])
    X, Y = ds.X.values[:, idx], ds.Y.values[:, idx]
    if margin is None:
        margin = float(ds.attrs.get("scene_diameter", 0.1))
    return X.min() - margin, X.max() + margin, Y.min() - margin, Y.max() + margin


def nearest_index(times, t):
    """Index of the sample of `times` nearest to t."""
    return int(np.argmin(np.abs(np.asarray(times) - t)))


def station_potential(ds, t):
    """FHN potential at the muscle stations at time t (linear in time between the stored samples)."""
    tc, v = ds.cable_time.values, ds.v.values
    return np.array([np.interp(t, tc, v[:, j]) for j in range(v.shape[1])])


def activation(v):
    """Muscle activation k_e/k_m = max(v, 0)⁴."""
    return np.clip(v, 0, None) ** 4


def draw_tube(ax, ds, k, act=None, cmap="inferno_r", frame=None, lw=1.6, muscles=True):
    """Walls of marker frame k (flexible walls as lines, held parts as dots inside `frame`), and the muscles
    as segments across the tube coloured by `act` (per station; none: grey; muscles=False: not drawn).
    Returns the muscles' LineCollection (for a colour bar), or None."""
    from matplotlib.collections import LineCollection
    gr = groups(ds)
    X, Y = ds.X.values[k], ds.Y.values[k]
    x0, x1, y0, y1 = frame or box(ds)
    for name in HELD:
        if name in gr:
            i = gr[name]
            mx, my = inside(X[i], Y[i], (x0, x1, y0, y1))
            ax.plot(X[i][mx & my], Y[i][mx & my], ".", ms=1.5, color="0.35" if name != "pericardium" else "C0")
    for name in WALLS:
        i = gr[name]
        ax.plot(X[i], Y[i], "-", color="C3", lw=lw)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    if not muscles:
        return None
    fo, fi = gr["flexible_outer"], gr["flexible_inner"]
    seg = np.stack([np.c_[X[fi], Y[fi]], np.c_[X[fo], Y[fo]]], axis=1)
    lc = LineCollection(seg, cmap=cmap, linewidths=0.9)
    if act is None:
        lc.set_color("0.6")
    else:
        lc.set_array(np.asarray(act, float))
        lc.set_clim(0, ACTIVATION_MAX)
    ax.add_collection(lc)
    return lc


def inside(xs, ys, frame):
    """Masks of the coordinates xs, ys inside frame (x0, x1, y0, y1)."""
    return (xs >= frame[0]) & (xs <= frame[1]), (ys >= frame[2]) & (ys <= frame[3])


def vorticity_coords(ds):
    """(x, y) coordinates of the stored vorticity (corners on the MAC grid, nodes on the collocated one)."""
    w = ds.vorticity
    return w[w.dims[2]].values, w[w.dims[1]].values


def node_velocity(ds, j):
    """Velocity of field frame j at the grid nodes (MAC faces averaged onto the nodes)."""
    u, v = ds.velocity_x.values[j], ds.velocity_y.values[j]
    if "x_face" in ds.velocity_x.dims:
        u = 0.5 * (u + np.roll(u, 1, axis=1))       # x-faces i - ½, i + ½ around node i
        v = 0.5 * (v + np.roll(v, 1, axis=0))
    return u, v


def draw_flow(ax, ds, j, frame, vmax, speed=None, every=3, cmap="RdBu_r"):
    """Vorticity of field frame j inside `frame` (symmetric colour scale ±vmax) with velocity arrows on every
    `every`-th node, `every` cells long at |u| = speed (default: this frame's largest speed in the frame).
    Returns the QuadMesh (for a colour bar)."""
    xs, ys = vorticity_coords(ds)
    ix, iy = inside(xs, ys, frame)
    mesh = ax.pcolormesh(xs[ix], ys[iy], ds.vorticity.values[j][np.ix_(iy, ix)], cmap=cmap, vmin=-vmax, vmax=vmax,
                         shading="nearest", rasterized=True)
    if "velocity_x" in ds and "velocity_y" in ds:
        u, v = node_velocity(ds, j)
        xn, yn = ds.x.values, ds.y.values
        mx, my = inside(xn, yn, frame)
        jx, jy = np.nonzero(mx)[0][::every], np.nonzero(my)[0][::every]
        uu, vv = u[np.ix_(jy, jx)], v[np.ix_(jy, jx)]
        h = xn[1] - xn[0]
        speed = speed or float(np.hypot(uu, vv).max()) or 1.0
        ax.quiver(xn[jx], yn[jy], uu, vv, color="k", width=0.0025, scale_units="xy", angles="xy",
                  scale=speed / (every * h), alpha=0.75)
    return mesh


def speed_scale(ds, frames, frame, q=99.0):
    """The q-th percentile of the node speed inside `frame` over `frames` (a common arrow scale)."""
    ix, iy = inside(ds.x.values, ds.y.values, frame)
    vals = [np.hypot(*(c[np.ix_(iy, ix)] for c in node_velocity(ds, j))) for j in frames]
    return float(np.percentile(np.stack(vals), q)) or 1.0


def vorticity_scale(ds, frames, frame, q=99.0):
    """A symmetric colour limit for the vorticity: the q-th percentile of |ω| inside `frame` over `frames`."""
    ix, iy = inside(*vorticity_coords(ds), frame)
    w = ds.vorticity.values
    vals = np.abs(np.stack([w[j][np.ix_(iy, ix)] for j in frames]))
    return float(np.percentile(vals, q)) or 1.0
