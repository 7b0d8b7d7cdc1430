"""Lagrangian force models (registry). All forces are node forces (force density × ds), derived as −∇E.

Each model: `add(X, t, F)` adds its forces into F, `energy(X)` the stored energy. The dt policy
(dt_estimate.py) linearises `add` itself, so a new model needs no stability coefficient."""
import numpy as np
from numba import njit


@njit(cache=True, fastmath=True)
def spring_forces(X, a, b, k, rest, F):
    for s in range(a.shape[0]):
        i, j = a[s], b[s]
        dx = X[j, 0] - X[i, 0]
        dy = X[j, 1] - X[i, 1]
        L = np.sqrt(dx * dx + dy * dy)
        c = k[s] * (1.0 - rest[s] / L) if L > 0.0 else 0.0
        F[i, 0] += c * dx
        F[i, 1] += c * dy
        F[j, 0] -= c * dx
        F[j, 1] -= c * dy


@njit(cache=True, fastmath=True)
def beam_forces(X, a, b, c, k, cx, cy, F):
    for s in range(a.shape[0]):
        i, j, m = a[s], b[s], c[s]
        rx = X[i, 0] - 2.0 * X[j, 0] + X[m, 0] - cx[s]
        ry = X[i, 1] - 2.0 * X[j, 1] + X[m, 1] - cy[s]
        F[i, 0] -= k[s] * rx
        F[i, 1] -= k[s] * ry
        F[j, 0] += 2.0 * k[s] * rx
        F[j, 1] += 2.0 * k[s] * ry
        F[m, 0] -= k[s] * rx
        F[m, 1] -= k[s] * ry


@njit(cache=True, fastmath=True)
def target_forces(X, idx, k, Y, F, support):
    for s in range(idx.shape[0]):
        i = idx[s]
        if support:
            F[i, 0] = 0.0
            F[i, 1] = 0.0
        F[i, 0] += k[s] * (Y[s, 0] - X[i, 0])
        F[i, 1] += k[s] * (Y[s, 1] - X[i, 1])


@njit(cache=True, fastmath=True)
def axis_target_forces(X, idx, k, Y, axis, F):
    for s in range(idx.shape[0]):
        i = idx[s]
        F[i, axis] += k[s] * (Y[s] - X[i, axis])


class Springs:
    """Hookean springs between point pairs (a, b): E = ½ k (|X_b − X_a| − R)². `stiffness` may be reset
    every step (muscles)."""
    kind = "springs"
    def __init__(self, a, b, stiffness, rest, name="springs"):
        self.a = np.ascontiguousarray(a, dtype=np.int64)
        self.b = np.ascontiguousarray(b, dtype=np.int64)
        self.stiffness = np.ascontiguousarray(np.broadcast_to(stiffness, self.a.shape), dtype=float).copy()
        self.rest = np.ascontiguousarray(np.broadcast_to(rest, self.a.shape), dtype=float).copy()
        self.name = name
        self.max_stiffness = self.stiffness.copy()

    def add(self, X, t, F):
        spring_forces(X, self.a, self.b, self.stiffness, self.rest, F)

    def energy(self, X):
        L = np.linalg.norm(X[self.b] - X[self.a], axis=1)
        return 0.5 * np.sum(self.stiffness * (L - self.rest) ** 2)



class Beams:
    """Discrete bending on triples (a, b, c): E = ½ k |X_a − 2X_b + X_c − C|², C the preferred
    second difference (curvature × ds²), k = bending rigidity / ds³."""
    kind = "beams"
    def __init__(self, a, b, c, stiffness, curvature=None, name="beams"):
        self.a, self.b, self.c = (np.ascontiguousarray(v, dtype=np.int64) for v in (a, b, c))
        self.stiffness = np.ascontiguousarray(np.broadcast_to(stiffness, self.a.shape), dtype=float).copy()
        C = np.zeros((self.a.size, 2)) if curvature is None else np.asarray(curvature, float)
        self.cx, self.cy = np.ascontiguousarray(C[:, 0]), np.ascontiguousarray(C[:, 1])
        self.name = name

    def add(self, X, t, F):
        beam_forces(X, self.a, self.b, self.c, self.stiffness, self.cx, self.cy, F)

    def energy(self, X):
        r = X[self.a] - 2 * X[self.b] + X[self.c] - np.stack([self.cx, self.cy], 1)
        return 0.5 * np.sum(self.stiffness * np.sum(r**2, axis=1))



class Targets:
    """Target points: F = k (Y − X). `motion(t) -> Y` (optional) moves the targets.
    `support=True`: the points belong to a rigid support that takes the load of the structure attached to
    it (its reaction cancels the springs' and beams' forces there), so only the target force reaches the
    fluid; the model is then applied after all others (IBModel orders it last)."""
    kind = "targets"
    def __init__(self, idx, stiffness, Y, motion=None, name="targets", support=False):
        self.idx = np.ascontiguousarray(idx, dtype=np.int64)
        self.stiffness = np.ascontiguousarray(np.broadcast_to(stiffness, self.idx.shape), dtype=float).copy()
        self.Y = np.ascontiguousarray(Y, dtype=float).copy()
        self.motion, self.name, self.support = motion, name, bool(support)

    def add(self, X, t, F):
        if self.motion is not None:
            self.Y[...] = self.motion(t)
        target_forces(X, self.idx, self.stiffness, self.Y, F, self.support)

    def energy(self, X):
        return 0.5 * np.sum(self.stiffness * np.sum((X[self.idx] - self.Y) ** 2, axis=1))



class AxisTargets:
    """Tethers along one axis: F_axis = k (Y − X_axis), E = ½ k (X_axis − Y)²; the other component is free
    (the racetrack's axial tethers hold flexible-wall points at their x and let them move in y)."""
    kind = "axis_targets"
    def __init__(self, idx, stiffness, Y, axis=0, name="axis_targets"):
        self.idx = np.ascontiguousarray(idx, dtype=np.int64)
        self.stiffness = np.ascontiguousarray(np.broadcast_to(stiffness, self.idx.shape), dtype=float).copy()
        self.Y = np.ascontiguousarray(np.broadcast_to(Y, self.idx.shape), dtype=float).copy()
        self.axis, self.name = int(axis), name

    def add(self, X, t, F):
        axis_target_forces(X, self.idx, self.stiffness, self.Y, self.axis, F)

    def energy(self, X):
        return 0.5 * np.sum(self.stiffness * (X[self.idx, self.axis] - self.Y) ** 2)



class ForceSet:
    """The total node force of several models. Models attached to a rigid support (Targets with
    support=True) see the support points at their targets Y, so the support takes their load
    conservatively, and the support points feel only their target force."""

    def __init__(self, models, nb):
        self.supports = [m for m in models if getattr(m, "support", False)]
        self.models = [m for m in models if m not in self.supports]
        self._X = np.zeros((nb, 2)) if self.supports else None

    def add(self, X, t, F):
        Xs = X
        if self.supports:
            Xs = self._X
            Xs[...] = X
            for s in self.supports:
                if s.motion is not None:
                    s.Y[...] = s.motion(t)
                Xs[s.idx] = s.Y
        for m in self.models:
            m.add(Xs, t, F)
        for s in self.supports:
            s.add(X, t, F)


FORCES = {"springs": Springs, "beams": Beams, "targets": Targets, "axis_targets": AxisTargets}
