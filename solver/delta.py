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


@njit(cache=True, fastmath=True, inline="always")
def _quarter_sincos(t):
    """(sin θ, cos θ) for θ = πt/2, t ∈ [0, 1]: Taylor series about π/4 to order 16 (|φ| ≤ π/4, error
    < 4e-16); cheaper than two libm calls."""
    f = 0.5 * math.pi * t - 0.25 * math.pi
    q = f * f
    sf = f * (1.0 + q * (-1.0 / 6 + q * (1.0 / 120 + q * (-1.0 / 5040 + q * (1.0 / 362880 + q * (
        -1.0 / 39916800 + q * (1.0 / 6227020800 - q / 1307674368000.0)))))))
    cf = 1.0 + q * (-0.5 + q * (1.0 / 24 + q * (-1.0 / 720 + q * (1.0 / 40320 + q * (-1.0 / 3628800 + q * (
        1.0 / 479001600 + q * (-1.0 / 87178291200 + q / 20922789888000.0)))))))
    r = 0.7071067811865476
    return (sf + cf) * r, (cf - sf) * r


@njit(cache=True, fastmath=True, inline="always")
def _w4(s, kid):
    """First node i0 = ⌊s⌋ − 1 and the weights φ(s − i0 − m), m = 0..3, of a point at s (grid units).
    Cosine kernel: with θ = π(s − ⌊s⌋)/2 the four cosines are (−sin θ, cos θ, sin θ, −cos θ)."""
    fl = math.floor(s)
    i0 = int(fl) - 1
    if kid == 0:
        st, ct = _quarter_sincos(s - fl)
        return i0, 0.25 - 0.25 * st, 0.25 + 0.25 * ct, 0.25 + 0.25 * st, 0.25 - 0.25 * ct
    r = s - i0
    return i0, phi(r, kid), phi(r - 1.0, kid), phi(r - 2.0, kid), phi(r - 3.0, kid)


@njit(cache=True, fastmath=True, inline="always")
def _wrap(i, n):
    """i mod n for i within one period of [0, n) (points stay within a cell or two of the box)."""
    if i < 0:
        return i + n if i >= -n else i % n
    return i if i < n else (i - n if i < 2 * n else i % n)


@njit(cache=True, fastmath=True, inline="always")
def _gather(f, sx, sy, kid, nx, ny):
    """Σ f φ(x)φ(y) over the 4×4 stencil of (sx, sy) (grid units), periodic in x (nx) and y (ny)."""
    i0, a0, a1, a2, a3 = _w4(sx, kid)
    j0, b0, b1, b2, b3 = _w4(sy, kid)
    i0 = _wrap(i0, nx)
    j0 = _wrap(j0, ny)
    if i0 <= nx - 4 and j0 <= ny - 4:
        acc = 0.0
        for m in range(4):
            j = j0 + m
            bm = b0 if m == 0 else (b1 if m == 1 else (b2 if m == 2 else b3))
            acc += bm * (a0 * f[j, i0] + a1 * f[j, i0 + 1] + a2 * f[j, i0 + 2] + a3 * f[j, i0 + 3])
        return acc
    i1, i2, i3 = (i0 + 1) % nx, (i0 + 2) % nx, (i0 + 3) % nx
    acc = 0.0
    for m in range(4):
        r = f[(j0 + m) % ny]
        bm = b0 if m == 0 else (b1 if m == 1 else (b2 if m == 2 else b3))
        acc += bm * (a0 * r[i0] + a1 * r[i1] + a2 * r[i2] + a3 * r[i3])
    return acc


@njit(cache=True, fastmath=True, inline="always")
def _scatter(f, sx, sy, g, kid, nx, ny):
    """f += g φ(x)φ(y) over the 4×4 stencil of (sx, sy) (grid units), periodic in x (nx) and y (ny)."""
    i0, a0, a1, a2, a3 = _w4(sx, kid)
    j0, b0, b1, b2, b3 = _w4(sy, kid)
    i0 = _wrap(i0, nx)
    j0 = _wrap(j0, ny)
    if i0 <= nx - 4 and j0 <= ny - 4:
        for m in range(4):
            r = f[j0 + m]
            gm = g * (b0 if m == 0 else (b1 if m == 1 else (b2 if m == 2 else b3)))
            r[i0] += gm * a0
            r[i0 + 1] += gm * a1
            r[i0 + 2] += gm * a2
            r[i0 + 3] += gm * a3
        return
    i1, i2, i3 = (i0 + 1) % nx, (i0 + 2) % nx, (i0 + 3) % nx
    for m in range(4):
        r = f[(j0 + m) % ny]
        gm = g * (b0 if m == 0 else (b1 if m == 1 else (b2 if m == 2 else b3)))
        r[i0] += gm * a0
        r[i1] += gm * a1
        r[i2] += gm * a2
        r[i3] += gm * a3


@njit(cache=True, fastmath=True)
def spread(X, F, fx, fy, h, kid, off):
    """fx, fy += Σ_k F_k δ_h(x − X_k) (adds; caller zeroes). off[c] = (x, y) offset (units of h) of the
    nodes of component c (zero on a collocated grid, (½, 0) and (0, ½) on a MAC grid)."""
    ny, nx = fx.shape
    inv_h, inv_h2 = 1.0 / h, 1.0 / (h * h)
    for k in range(X.shape[0]):
        x, y = X[k, 0] * inv_h, X[k, 1] * inv_h
        _scatter(fx, x - off[0, 0], y - off[0, 1], F[k, 0] * inv_h2, kid, nx, ny)
        _scatter(fy, x - off[1, 0], y - off[1, 1], F[k, 1] * inv_h2, kid, nx, ny)


@njit(cache=True, fastmath=True)
def interpolate(u, v, X, U, kid, h, off):
    """U_k = Σ_x (u, v)(x) φ φ (the h² of the quadrature cancels the 1/h² of δ_h); offsets as in spread."""
    ny, nx = u.shape
    inv_h = 1.0 / h
    for k in range(X.shape[0]):
        x, y = X[k, 0] * inv_h, X[k, 1] * inv_h
        U[k, 0] = _gather(u, x - off[0, 0], y - off[0, 1], kid, nx, ny)
        U[k, 1] = _gather(v, x - off[1, 0], y - off[1, 1], kid, nx, ny)
