"""Lagrangian structure: point positions and named groups of points."""
import numpy as np


class Structure:
    """Points X (nb×2) built from named groups; `groups[name]` is the index array of that part."""

    def __init__(self, ds):
        self.ds = float(ds)
        self._parts = []
        self.groups = {}

    def add_group(self, name, points):
        start = sum(len(p) for _, p in self._parts)
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        self._parts.append((name, points))
        idx = np.arange(start, start + len(points))
        self.groups[name] = np.concatenate([self.groups[name], idx]) if name in self.groups else idx
        return idx

    def finalize(self):
        self.X = np.ascontiguousarray(np.concatenate([p for _, p in self._parts]), dtype=float)
        self.X0 = self.X.copy()
        self.group_names = list(self.groups)
        self.group_of_point = np.zeros(len(self.X), dtype=np.int32)
        for g, name in enumerate(self.group_names):
            self.group_of_point[self.groups[name]] = g
        return self

    @property
    def nb(self):
        return len(self.X)
