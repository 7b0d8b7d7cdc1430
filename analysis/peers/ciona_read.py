"""Readers of the two codes' output for analysis/peers/ciona_compare.py: one `Frames` per code, in one
tube frame, so that every measure (analysis/peers/ciona_measures.py) is one function applied identically to both.

Tube frame: `a` along the straights, `c` across them; the flexible straight is the one at small c, the rigid
(top) straight the one at large c, the activation wave runs +a along the flexible straight (−a along the top).

* the C program (its output directory): its first coordinate (d1, grid row i of `velu`/`velv`, value
  u[i·N + j] at (i·h, j·h)) is c, its second (d2, column j) is a, so the along-tube velocity is its `v`;
  the markers file holds per frame the outer wall (d1, d2), the inner wall (d12, d22) and the time;
* heartpump (a run NetCDF of the mirror config, collocated layout): x is a, y is c, the along-tube velocity is
  `velocity_x` on the nodes (x_i, y_j) = (i·h, j·h); the walls are the groups rigid_/flexible_outer|inner."""
import dataclasses
import math
import os
import re

import numpy as np

from analysis.peers import ciona_model as cm

C_FILES = {"velv": "velv_valveless_test", "markers": "markers_valveless_test"}


class BadInput(Exception):
    """Input that cannot be compared: the message names the file and what is wrong (the CLI exits 2)."""


@dataclasses.dataclass
class Frames:
    """One code's frames. along: (K, n_a, n_c) along-tube velocity on the nodes (i·h, j·h) of a periodic box;
    outer, inner: (K, P, 2) whole-wall points (a, c); flex_outer, flex_inner: (K, S, 2) the facing points of the
    flexible straight that move across the tube, in the wave's direction; straight: (a of its start, length)."""
    code: str
    t: np.ndarray
    along: np.ndarray
    h: float
    outer: np.ndarray
    inner: np.ndarray
    flex_outer: np.ndarray
    flex_inner: np.ndarray
    straight: tuple
    d: float
    f: float
    dt: float
    timing: dict
    notes: list = dataclasses.field(default_factory=list)


def read_blocks(path, width):
    """The whitespace-separated numbers of a C output file as rows of `width` values (whole rows only: a file
    still being written may end in a partial line, which is dropped)."""
    if not os.path.isfile(path):
        raise BadInput(f"{path}: missing (the C program writes it in its run directory)")
    with open(path) as fh:
        text = fh.read()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    try:
        vals = np.array(text.split(), dtype=float)
    except ValueError as e:
        raise BadInput(f"{path}: not a file of numbers ({e})") from None
    return vals[: len(vals) // width * width].reshape(-1, width)


def first_row_width(path):
    """Number of values on the first non-blank line of a file (the C's grid size N for velu/velv)."""
    with open(path) as fh:
        for line in fh:
            if line.strip():
                return len(line.split())
    raise BadInput(f"{path}: empty (no frame written yet)")


def first_frame_lines(path):
    """Lines of the first frame of a C output file (frames: a blank line, then the frame's lines), or None when
    that frame is not yet complete (no blank line after it)."""
    count, started = 0, False
    with open(path) as fh:
        for line in fh:
            if line.strip():
                started, count = True, count + 1
            elif started:
                return count
    return None


def elapsed_seconds(path):
    """Elapsed wall clock seconds of a `/usr/bin/time -v` log, or None (no file, no such line)."""
    if not os.path.isfile(path):
        return None
    m = re.search(r"Elapsed \(wall clock\) time[^\n]*?:\s+((?:\d+:)?\d+:[\d.]+)\s*$", open(path).read(), re.M)
    if not m:
        return None
    parts = [float(x) for x in m.group(1).split(":")]
    return sum(x * 60 ** k for k, x in enumerate(reversed(parts)))


def read_c(c_dir, n, beats=2.0):
    """Frames of the C program's run directory at grid size n (BadInput on a missing file, a grid size or wall
    point count that is not the one of Layout(n), or no complete frame)."""
    lay = cm.Layout(n)
    velv, mk = (os.path.join(c_dir, C_FILES[k]) for k in ("velv", "markers"))
    for p in (velv, mk):
        if not os.path.isfile(p):
            raise BadInput(f"{p}: missing (the C program writes it in its run directory)")
    width = first_row_width(velv)
    if width != n:
        raise BadInput(f"{velv}: rows of {width} values, a grid of N = {width}, but --n is {n}")
    wi = first_frame_lines(mk)
    if wi is not None and wi != lay.wi:
        raise BadInput(f"{mk}: frames of {wi} wall points, but the C's count at N = {n} is WI = {lay.wi} "
                       "(2 floor(Ltube/ds) + 2 floor(pi R2/ds))")
    rows = read_blocks(mk, 5)
    mk_frames = rows[: len(rows) // lay.wi * lay.wi].reshape(-1, lay.wi, 5)     # whole frames only
    vel = read_blocks(velv, n)
    vel = vel[: len(vel) // n * n].reshape(-1, n, n)
    k = min(len(vel), len(mk_frames))
    if k == 0:
        raise BadInput(f"{c_dir}: no complete frame in {C_FILES['velv']} and {C_FILES['markers']}")
    mk_frames, vel = mk_frames[:k], vel[:k]
    notes = []
    t = mk_frames[:, 0, 4]
    if t[-1] < (beats - 1.5 / 50) / cm.FREQUENCY:
        notes.append(f"C run incomplete: last frame at {t[-1] * cm.FREQUENCY:.3f} beats of {beats:g}")
    outer, inner = mk_frames[:, :, [1, 0]], mk_frames[:, :, [3, 2]]          # (a, c) = (d2, d1)
    free = slice(2, lay.nact - 1)        # its across-tube targets are removed from points 2 … Nact − 2
    steps = round(beats * cm.STEPS_PER_BEAT)
    wall = elapsed_seconds(os.path.join(c_dir, "time.log"))
    timing = {"wall_s": wall, "steps": steps, "ms_per_step": None if wall is None else 1e3 * wall / steps,
              "source": "time.log (Elapsed wall clock) / steps" if wall else "no time.log"}
    return Frames("C", t, np.ascontiguousarray(vel.transpose(0, 2, 1)), lay.h, outer, inner, outer[:, free],
                  inner[:, free], (lay.corner, lay.straight_length), cm.DIAMETER, cm.FREQUENCY, lay.dt, timing,
                  notes)


def read_heartpump(path):
    """Frames of a heartpump run NetCDF that stored velocity_x and the markers (collocated layout)."""
    import json

    import xarray as xr
    if not os.path.isfile(path):
        raise BadInput(f"{path}: missing (a heartpump run of the mirror config)")
    try:
        ds = xr.open_dataset(path)
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: not a NetCDF file ({e})") from None
    with ds:
        need = [v for v in ("velocity_x", "X", "Y", "group") if v not in ds.variables]
        if need or "config" not in ds.attrs:
            raise BadInput(f"{path}: not a run with fields and markers (missing {need or ['config attribute']}; "
                           "output.fields [u], output.markers: true)")
        cfg = json.loads(ds.attrs["config"])
        if cfg["grid"]["layout"] != "collocated":
            raise BadInput(f"{path}: grid.layout {cfg['grid']['layout']!r}; the comparison reads collocated nodes")
        tf, tm = ds.field_time.values, ds.marker_time.values
        if len(tf) != len(tm) or not np.allclose(tf, tm):
            raise BadInput(f"{path}: fields and markers are stored at different times (fields_every = markers_every)")
        sc, h = cfg["scene"], cfg["grid"]["length"] / cfg["grid"]["n"]
        along = np.ascontiguousarray(ds.velocity_x.values.astype(float).transpose(0, 2, 1))   # (K, x, y)
        P = np.stack([ds.X.values, ds.Y.values], -1)
        g = ds.group.values.astype(str)
        pick = lambda *names: P[:, np.isin(g, names)]                                          # noqa: E731
        shift = [float(o) * h for o in cfg["grid"].get("offset", (0.0, 0.0))]   # grid.offset: walls moved by it
        a0 = 0.5 * cfg["grid"]["length"] - 0.5 * sc["straight_length"] + shift[0]
        attrs = ds.attrs
        wall = float(attrs["wall_time_s"]) + float(attrs.get("startup_s", 0.0))
        timing = {"wall_s": wall, "steps": int(attrs["steps"]), "ms_per_step": 1e3 * wall / int(attrs["steps"]),
                  "source": "run attributes (wall_time_s + startup_s) / steps: the time loop with its first step "
                            "and the scene build, as the C's whole-process wall includes its start-up (only the "
                            "interpreter's own start is outside)"}
        own = (ds.time.values, ds.u_star.values) if "u_star" in ds.variables else None
        fr = Frames("heartpump", tm, along, h, pick("rigid_outer", "flexible_outer"),
                    pick("rigid_inner", "flexible_inner"), pick("flexible_outer"), pick("flexible_inner"),
                    (a0, sc["straight_length"]), sc["diameter"], sc["frequency"], float(attrs["dt"]), timing)
        fr.own_u_star = own
        if "v" in ds.variables:
            fr.fhn = (ds.cable_time.values, ds.station.values, ds.v.values)
    if not math.isclose(fr.d, cm.DIAMETER, rel_tol=1e-9):
        fr.notes.append(f"heartpump run's diameter {fr.d:g} is not the C model's {cm.DIAMETER:g}")
    return fr
