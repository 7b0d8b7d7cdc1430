"""Regularised delta kernels (registry by name) and numba spreading / interpolation over Lagrangian points.

Both kernels have support |r| < 2 (4×4 stencil). Spreading takes node forces F_k (force density × ds) and
adds f(x) = Σ_k F_k δ_h(x − X_k); interpolation is U_k = Σ_x u(x) δ_h(x − X_k) h², its adjoint."""
import math

import numpy as np
from numba import njit

KERNELS = {"cosine": 0, "peskin4": 1}


def kernel_id(name):
    if name not in KERNELS:
        raise ValueError(f"unknown delta kernel {name!r}; choose one of {sorted(KERNELS)}")
    return KERNELS[name]


@njit(cache=True, fastmath=True)
def phi(r, kid):
    a = abs(r)
    if a >= 2.0:
        return 0.0
    if kid == 0:
        return 0.25 * (1.0 + math.cos(0.5 * math.pi * r))
    if a <= 1.0:
        return (3.0 - 2.0 * a + math.sqrt(1.0 + 4.0 * a - 4.0 * a * a)) * 0.125
    return (5.0 - 2.0 * a - math.sqrt(-7.0 + 12.0 * a - 4.0 * a * a)) * 0.125


def phi_numpy(r, name):
    """Vectorised kernel for tests and plots."""
    kid = kernel_id(name)
    return np.array([phi(float(x), kid) for x in np.ravel(r)]).reshape(np.shape(r))


@njit(cache=True, fastmath=True)
def _weights(xk, h, n, kid, idx, w):
    s = xk / h
    i0 = int(math.floor(s)) - 1
    if kid == 0:   # cosine kernel: cos(π(r0 − m)/2) = (c, s, −c, −s) for m = 0..3, one sincos per axis
        a = 0.5 * math.pi * (s - i0)
        c = 0.25 * math.cos(a)
        sn = 0.25 * math.sin(a)
        w[0] = 0.25 + c
        w[1] = 0.25 + sn
        w[2] = 0.25 - c
        w[3] = 0.25 - sn
        for m in range(4):
            idx[m] = (i0 + m) % n
        return
    for m in range(4):
        i = i0 + m
        w[m] = phi(s - i, kid)
        idx[m] = i % n


@njit(cache=True, fastmath=True)
def spread(X, F, fx, fy, h, kid, off):
    """fx, fy += Σ_k F_k δ_h(x − X_k) (adds; caller zeroes). off[c] = (x, y) offset (units of h) of the
    nodes of component c (zero on a collocated grid, (½, 0) and (0, ½) on a MAC grid)."""
    n = fx.shape[0]
    inv_h2 = 1.0 / (h * h)
    ix = np.empty(4, np.int64)
    iy = np.empty(4, np.int64)
    wx = np.empty(4)
    wy = np.empty(4)
    for c in range(2):
        f = fx if c == 0 else fy
        ox = off[c, 0] * h
        oy = off[c, 1] * h
        for k in range(X.shape[0]):
            _weights(X[k, 0] - ox, h, n, kid, ix, wx)
            _weights(X[k, 1] - oy, h, n, kid, iy, wy)
            g = F[k, c] * inv_h2
            for b in range(4):
                j = iy[b]
                gb = g * wy[b]
                for a in range(4):
                    f[j, ix[a]] += gb * wx[a]


@njit(cache=True, fastmath=True)
def interpolate(u, v, X, U, kid, h, off):
    """U_k = Σ_x (u, v)(x) φ φ (the h² of the quadrature cancels the 1/h² of δ_h); offsets as in spread."""
    n = u.shape[0]
    ix = np.empty(4, np.int64)
    iy = np.empty(4, np.int64)
    wx = np.empty(4)
    wy = np.empty(4)
    for c in range(2):
        g = u if c == 0 else v
        ox = off[c, 0] * h
        oy = off[c, 1] * h
        for k in range(X.shape[0]):
            _weights(X[k, 0] - ox, h, n, kid, ix, wx)
            _weights(X[k, 1] - oy, h, n, kid, iy, wy)
            s = 0.0
            for b in range(4):
                j = iy[b]
                sb = 0.0
                for a in range(4):
                    sb += g[j, ix[a]] * wx[a]
                s += sb * wy[b]
            U[k, c] = s


@njit(cache=True, fastmath=True)
def zero_footprint(X, fx, fy, h):
    """Zero the 5×5 neighbourhood of every point (covers the 4×4 stencils of both staggered components;
    cheaper than zeroing the grid)."""
    n = fx.shape[0]
    for k in range(X.shape[0]):
        i0 = int(math.floor(X[k, 0] / h)) - 2
        j0 = int(math.floor(X[k, 1] / h)) - 2
        for b in range(5):
            j = (j0 + b) % n
            for a in range(5):
                i = (i0 + a) % n
                fx[j, i] = 0.0
                fy[j, i] = 0.0
