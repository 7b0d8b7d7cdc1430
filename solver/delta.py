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
    iw = i0 % n
    for m in range(4):
        w[m] = phi(s - (i0 + m), kid)
        idx[m] = iw
        iw += 1
        if iw == n:
            iw = 0


@njit(cache=True, fastmath=True, inline="always")
def _cos_set(i0, c, sn, n, idx, w):
    """Cosine-kernel weights from cos/sin of a = π(s − i0)/2: cos(π(r0 − m)/2) = (c, s, −c, −s)."""
    w[0] = 0.25 + 0.25 * c
    w[1] = 0.25 + 0.25 * sn
    w[2] = 0.25 - 0.25 * c
    w[3] = 0.25 - 0.25 * sn
    i = i0 % n                       # one integer modulo, then wrap by comparison
    for m in range(4):
        idx[m] = i
        i += 1
        if i == n:
            i = 0


@njit(cache=True, fastmath=True, inline="always")
def _weights_pair(xk, h, n, kid, off0, off1, idx0, w0, idx1, w1):
    """Weights of one coordinate for the two velocity components (offsets off0, off1 ∈ {0, ½} in units of h).
    Cosine kernel: one sincos serves both (a half-cell shift is a rotation by π/4)."""
    if kid != 0:
        _weights(xk - off0 * h, h, n, kid, idx0, w0)
        _weights(xk - off1 * h, h, n, kid, idx1, w1)
        return
    s = xk / h
    i0 = int(math.floor(s)) - 1
    a = 0.5 * math.pi * (s - i0)
    c = math.cos(a)
    sn = math.sin(a)
    r = 0.7071067811865476
    if s - math.floor(s) >= 0.5:           # s − ½ keeps the stencil start: angle a − π/4
        ih, ch, sh = i0, (c + sn) * r, (sn - c) * r
    else:                                  # the stencil starts one node earlier: angle a + π/4
        ih, ch, sh = i0 - 1, (c - sn) * r, (sn + c) * r
    if off0 == 0.0:
        _cos_set(i0, c, sn, n, idx0, w0)
    else:
        _cos_set(ih, ch, sh, n, idx0, w0)
    if off1 == 0.0:
        _cos_set(i0, c, sn, n, idx1, w1)
    else:
        _cos_set(ih, ch, sh, n, idx1, w1)


@njit(cache=True, fastmath=True)
def spread(X, F, fx, fy, h, kid, off):
    """fx, fy += Σ_k F_k δ_h(x − X_k) (adds; caller zeroes). off[c] = (x, y) offset (units of h) of the
    nodes of component c (zero on a collocated grid, (½, 0) and (0, ½) on a MAC grid)."""
    n = fx.shape[0]
    inv_h2 = 1.0 / (h * h)
    ix0, ix1, iy0, iy1 = np.empty(4, np.int64), np.empty(4, np.int64), np.empty(4, np.int64), np.empty(4, np.int64)
    wx0, wx1, wy0, wy1 = np.empty(4), np.empty(4), np.empty(4), np.empty(4)
    for k in range(X.shape[0]):
        _weights_pair(X[k, 0], h, n, kid, off[0, 0], off[1, 0], ix0, wx0, ix1, wx1)
        _weights_pair(X[k, 1], h, n, kid, off[0, 1], off[1, 1], iy0, wy0, iy1, wy1)
        gx = F[k, 0] * inv_h2
        gy = F[k, 1] * inv_h2
        for b in range(4):
            j0 = iy0[b]
            j1 = iy1[b]
            gb0 = gx * wy0[b]
            gb1 = gy * wy1[b]
            for a in range(4):
                fx[j0, ix0[a]] += gb0 * wx0[a]
                fy[j1, ix1[a]] += gb1 * wx1[a]


@njit(cache=True, fastmath=True)
def interpolate(u, v, X, U, kid, h, off):
    """U_k = Σ_x (u, v)(x) φ φ (the h² of the quadrature cancels the 1/h² of δ_h); offsets as in spread."""
    n = u.shape[0]
    ix0, ix1, iy0, iy1 = np.empty(4, np.int64), np.empty(4, np.int64), np.empty(4, np.int64), np.empty(4, np.int64)
    wx0, wx1, wy0, wy1 = np.empty(4), np.empty(4), np.empty(4), np.empty(4)
    for k in range(X.shape[0]):
        _weights_pair(X[k, 0], h, n, kid, off[0, 0], off[1, 0], ix0, wx0, ix1, wx1)
        _weights_pair(X[k, 1], h, n, kid, off[0, 1], off[1, 1], iy0, wy0, iy1, wy1)
        su = 0.0
        sv = 0.0
        for b in range(4):
            j0 = iy0[b]
            j1 = iy1[b]
            bu = 0.0
            bv = 0.0
            for a in range(4):
                bu += u[j0, ix0[a]] * wx0[a]
                bv += v[j1, ix1[a]] * wx1[a]
            su += bu * wy0[b]
            sv += bv * wy1[b]
        U[k, 0] = su
        U[k, 1] = sv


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
