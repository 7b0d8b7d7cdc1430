"""Racetrack heart-tube geometry: two concentric racetrack walls, a flexible bottom straight section,
a pericardium (two lines + end caps) around it, muscle pairs joining facing flexible points."""
import numpy as np


def _segment(p0, p1, ds, include_end=False):
    n = max(1, int(np.ceil(np.linalg.norm(np.subtract(p1, p0)) / ds)))
    s = np.linspace(0, 1, n + 1) if include_end else np.arange(n) / n
    return np.asarray(p0) + s[:, None] * (np.asarray(p1) - np.asarray(p0))


def _arc(centre, R, th0, th1, ds):
    n = max(2, int(np.ceil(abs(th1 - th0) * R / ds)))
    th = th0 + (th1 - th0) * np.arange(n) / n
    return np.stack([centre[0] + R * np.cos(th), centre[1] + R * np.sin(th)], 1)


def wall_loop(c, R, half, x_flex, ds, full=False):
    """Closed counter-clockwise racetrack of radius R: bottom straight (with the flexible stations x_flex
    used exactly), right half circle, top straight, left half circle. `full`: the flexible stations span the
    whole bottom straight (no rigid stubs; the right half circle starts after the last station). Returns
    (points, flexible mask, end-tether mask) in loop order."""
    y = c[1] - R
    xl, xr = c[0] - half, c[0] + half
    left = np.empty((0, 2)) if full else _segment((xl, y), (x_flex[0], y), ds)
    right = _segment((x_flex[-1], y), (xr, y), ds)[1:]
    flex = np.stack([x_flex, np.full_like(x_flex, y)], 1)
    bend = _arc((xr, c[1]), R, -np.pi / 2, np.pi / 2, ds)
    pts = [left, flex, right, bend[1:] if full else bend,
           _segment((xr, c[1] + R), (xl, c[1] + R), ds),
           _arc((xl, c[1]), R, np.pi / 2, 3 * np.pi / 2, ds)]
    P = np.concatenate(pts)
    flexible = np.zeros(len(P), bool)
    flexible[len(left) + 1: len(left) + len(flex) - 1] = True     # the two end stations are tethered
    tether_end = np.zeros(len(P), bool)
    tether_end[[len(left), len(left) + len(flex) - 1]] = True
    return P, flexible, tether_end


def polygon_area(P):
    x, y = P[:, 0], P[:, 1]
    return 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


class Geometry:
    """All positions and index sets of the racetrack (no forces). Lengths in box units. `box`: the side of the
    square box, or (Lx, Ly) of a rectangular one; the racetrack is centred at (Lx/2, Ly/2). `full`: the
    flexible section spans the whole bottom straight (flexible = straight; its end stations are the straight's
    ends); `caps`: where the pericardium's caps sit on each rigid stub, 0 at the flexible section's end ... 1 at
    the half circle (with `full` both are the straight's ends); `shift`: (x, y) moved from the box centre, in box
    units (grid.offset × h: the sub-grid position of every point, the section included)."""

    def __init__(self, box, d, R_i, straight, flexible, offset, ds, caps=0.5, full=False, shift=(0.0, 0.0)):
        Lx, Ly = (box, box) if np.isscalar(box) else box
        self.box = (float(Lx), float(Ly))
        c = (0.5 * Lx + shift[0], 0.5 * Ly + shift[1])
        self.c, self.d, self.R_i, self.R_o = c, d, R_i, R_i + d
        self.half, self.flexible_length, self.offset, self.ds = 0.5 * straight, flexible, offset, ds
        self.caps, self.full = caps, bool(full)
        m = max(4, int(np.ceil(flexible / ds)))
        self.x_flex = c[0] - 0.5 * flexible + flexible * np.arange(m + 1) / m
        if full:                                  # the end stations exactly at the straight's ends
            self.x_flex[0], self.x_flex[-1] = c[0] - self.half, c[0] + self.half
        self.ds_flex = flexible / m
        self.outer, self.outer_flex, self.outer_end = wall_loop(c, self.R_o, self.half, self.x_flex, ds, full)
        self.inner, self.inner_flex, self.inner_end = wall_loop(c, R_i, self.half, self.x_flex, ds, full)
        self.pericardium = self._pericardium(ds)
        self.stations = (self.x_flex[1:-1] - self.x_flex[0]) / flexible   # muscle stations, section fraction
        ys = c[1] + R_i + (np.arange(self._section_points()) + 0.5) * d / self._section_points()
        self.section = np.stack([np.full_like(ys, c[0]), ys], 1)         # top cross-section, strictly inside

    def _section_points(self):
        return max(8, int(round(self.d / self.ds)))

    def _pericardium(self, ds):
        """Lines `offset` below the outer flexible wall and above the inner one, closed by end caps on the
        rigid straight stubs between the flexible section and the half circles, at the fraction `caps` of
        each stub from the flexible end (0.5: the stubs' midpoints)."""
        c, y_o, y_i = self.c, self.c[1] - self.R_o, self.c[1] - self.R_i
        stub = self.caps * (self.half - 0.5 * self.flexible_length)
        xa, xb = c[0] - 0.5 * self.flexible_length - stub, c[0] + 0.5 * self.flexible_length + stub
        lo, hi = y_o - self.offset, y_i + self.offset
        parts = [_segment((xa, lo), (xb, lo), ds, include_end=True),
                 _segment((xa, hi), (xb, hi), ds, include_end=True)]
        for x in (xa, xb):
            parts.append(_segment((x, lo), (x, y_o), ds)[1:])                # cap below the outer wall
            parts.append(_segment((x, hi), (x, y_i), ds)[1:])                # cap above the inner wall
        self.cap_x = (xa, xb)
        return np.concatenate(parts)

    def extent(self):
        """(xmin, xmax, ymin, ymax) of everything built."""
        allp = np.concatenate([self.outer, self.inner, self.pericardium])
        return allp[:, 0].min(), allp[:, 0].max(), allp[:, 1].min(), allp[:, 1].max()

    def periodic_gaps(self):
        """(gap_x, gap_y): box length minus the structure's extent in x and y, the distance from the structure
        to its nearest periodic image in that direction."""
        x0, x1, y0, y1 = self.extent()
        return self.box[0] - (x1 - x0), self.box[1] - (y1 - y0)
