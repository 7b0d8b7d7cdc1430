"""Skew-symmetric advection right-hand sides r = f/ρ − N(u), N(u) = ½[(u·∇)u + ∇·(uu)], on the collocated
and the staggered (MAC) grid, row blocks j0 ≤ j < j1, and the Adams-Bashforth extrapolation of N.

`mode` selects what is done with N (the kept fields hold −N): PLAIN nothing; KEEP write −N(uⁿ) into k2
(start-up of the AB schemes); AB2 use 3/2 N(uⁿ) − 1/2 N(uⁿ⁻¹) (−N(uⁿ⁻¹) in k1); AB3 use
23/12 N(uⁿ) − 16/12 N(uⁿ⁻¹) + 5/12 N(uⁿ⁻²) (−N(uⁿ⁻²) in k2). Every mode but PLAIN then overwrites k2, the
oldest field, with −N(uⁿ) (each element is read before it is written).
`consume`: the force's last use in the step; it is zeroed as it is read (no separate clearing pass)."""
from numba import njit

PLAIN, KEEP, AB2, AB3 = 0, 1, 2, 3

# fastmath without nnan and ninf: the guard's max |u| must see NaN and Inf (fastmath=True lets LLVM assume
# neither exists, and a max reduction then drops them: one NaN in u gave a row maximum of 0)
FINITE_SAFE_FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


@njit(cache=True, fastmath=FINITE_SAFE_FASTMATH, nogil=True)
def abs_max_row(a, b):
    """max(|a|, |b|) over one row; Inf when the row holds an Inf, else NaN when it holds a NaN. A separate
    (never inlined) function: its flags stay its own inside the fastmath kernels that call it. Python's max
    skips a NaN whatever the flags (max(0.0, nan) is 0.0), so the row's |x| are also summed and the sum times
    0 (NaN when a NaN entered it; not foldable without nnan/ninf) is added to the maximum."""
    m = 0.0
    s = 0.0
    for i in range(a.shape[0]):
        x = abs(a[i])
        y = abs(b[i])
        m = max(m, x, y)
        s += x + y
    return m if m > 1.7976931348623157e308 else m + s * 0.0     # Inf stays Inf, a NaN anywhere gives NaN


@njit(cache=True, fastmath=True, inline="always")
def _finish_row(rxj, ryj, fxj, fyj, inv_rho, has_force, k1x, k1y, k2x, k2y, mode, consume):
    """rxj, ryj hold −N on entry; apply the mode, then add f/ρ (and zero f if `consume`)."""
    n = rxj.shape[0]
    if mode == AB3:
        for i in range(n):
            mx, my = rxj[i], ryj[i]
            rxj[i] = (23.0 * mx - 16.0 * k1x[i] + 5.0 * k2x[i]) * (1.0 / 12.0)
            ryj[i] = (23.0 * my - 16.0 * k1y[i] + 5.0 * k2y[i]) * (1.0 / 12.0)
            k2x[i] = mx
            k2y[i] = my
    elif mode == AB2:
        for i in range(n):
            mx, my = rxj[i], ryj[i]
            rxj[i] = 1.5 * mx - 0.5 * k1x[i]
            ryj[i] = 1.5 * my - 0.5 * k1y[i]
            k2x[i] = mx
            k2y[i] = my
    elif mode == KEEP:
        for i in range(n):
            k2x[i] = rxj[i]
            k2y[i] = ryj[i]
    if has_force and consume:
        for i in range(n):
            rxj[i] += fxj[i] * inv_rho
            ryj[i] += fyj[i] * inv_rho
            fxj[i] = 0.0
            fyj[i] = 0.0
    elif has_force:
        for i in range(n):
            rxj[i] += fxj[i] * inv_rho
            ryj[i] += fyj[i] * inv_rho


@njit(cache=True, fastmath=True, inline="always")
def _finish(rxj, ryj, fx, fy, inv_rho, has_force, k1, k2, mode, consume, j):
    fxj, fyj = (fx[j], fy[j]) if has_force else (fx[0], fy[0])
    r = j if mode != PLAIN else 0
    _finish_row(rxj, ryj, fxj, fyj, inv_rho, has_force, k1[0, r], k1[1, r], k2[0, r], k2[1, r], mode, consume)


@njit(cache=True, fastmath=True, inline="always")
def _adv(u0, uN, uS, v0, vN, vS, rxj, ryj, c, i, im, ip):
    uc, vc = u0[i], v0[i]
    ue, uw, un, us = u0[ip], u0[im], uN[i], uS[i]
    ve, vw, vn, vs = v0[ip], v0[im], vN[i], vS[i]
    rxj[i] = -c * (uc * (ue - uw) + vc * (un - us) + (ue * ue - uw * uw) + (vn * un - vs * us))
    ryj[i] = -c * (uc * (ve - vw) + vc * (vn - vs) + (ue * ve - uw * vw) + (vn * vn - vs * vs))


@njit(cache=True, fastmath=True, nogil=True)
def advection_rhs(u, v, fx, fy, inv_rho, has_force, rx, ry, h, rowmax, k1, k2, mode, consume, j0, j1):
    """Collocated: N with centred D⁰ (periodic in x and y: u is (ny, nx)); rowmax[j] = max |u| of both components on row j (NaN if the
    row is not finite, abs_max_row)."""
    ny, nx = u.shape
    c = 0.5 / (2.0 * h)
    for j in range(j0, j1):
        jm = j - 1 if j > 0 else ny - 1
        jp = j + 1 if j < ny - 1 else 0
        u0, uN, uS, v0, vN, vS, rxj, ryj = u[j], u[jp], u[jm], v[j], v[jp], v[jm], rx[j], ry[j]
        for i in range(1, nx - 1):
            _adv(u0, uN, uS, v0, vN, vS, rxj, ryj, c, i, i - 1, i + 1)
        _adv(u0, uN, uS, v0, vN, vS, rxj, ryj, c, 0, nx - 1, 1)
        _adv(u0, uN, uS, v0, vN, vS, rxj, ryj, c, nx - 1, nx - 2, 0)
        _finish(rxj, ryj, fx, fy, inv_rho, has_force, k1, k2, mode, consume, j)
        rowmax[j] = abs_max_row(u0, v0)


@njit(cache=True, fastmath=True, inline="always")
def _adv_mac(uc, ue, uw, un, us, vc, vn, vs, ve, vw, vse, unw, c2, c1):
    """(N_x, N_y) at one MAC node from its 12 neighbours."""
    # u-momentum at ((i+½)h, jh): advective form + divergence form (cell-centre and corner averages)
    vt = 0.5 * (vc + ve)
    vb = 0.5 * (vs + vse)
    adv = uc * (ue - uw) + 0.5 * (vt + vb) * (un - us)
    ucE = 0.5 * (uc + ue)
    ucW = 0.5 * (uw + uc)
    div = (ucE * ucE - ucW * ucW) + (vt * 0.5 * (uc + un) - vb * 0.5 * (us + uc))
    nx = c2 * adv + c1 * div
    # v-momentum at (ih, (j+½)h)
    ur = 0.5 * (uc + un)
    ul = 0.5 * (uw + unw)
    adv = 0.5 * (ur + ul) * (ve - vw) + vc * (vn - vs)
    vcN = 0.5 * (vc + vn)
    vcS = 0.5 * (vs + vc)
    div = (vcN * vcN - vcS * vcS) + (ur * 0.5 * (vc + ve) - ul * 0.5 * (vw + vc))
    return nx, c2 * adv + c1 * div


@njit(cache=True, fastmath=True, nogil=True)
def advection_rhs_mac(u, v, fx, fy, inv_rho, has_force, rx, ry, h, rowmax, k1, k2, mode, consume, j0, j1):
    """MAC (staggered) grid: u[j, i] at ((i+½)h, jh), v[j, i] at (ih, (j+½)h), arrays (ny, nx); second-order averages.
    Row views, the periodic columns apart, the mode and force and the max in their own passes."""
    ny, nx = u.shape
    c2 = 0.5 / (2.0 * h)
    c1 = 0.5 / h
    for j in range(j0, j1):
        jm = j - 1 if j > 0 else ny - 1
        jp = j + 1 if j < ny - 1 else 0
        u0, uN, uS, v0, vN, vS, rxj, ryj = u[j], u[jp], u[jm], v[j], v[jp], v[jm], rx[j], ry[j]
        for i in range(1, nx - 1):
            gx, gy = _adv_mac(u0[i], u0[i + 1], u0[i - 1], uN[i], uS[i], v0[i], vN[i], vS[i], v0[i + 1],
                              v0[i - 1], vS[i + 1], uN[i - 1], c2, c1)
            rxj[i] = -gx
            ryj[i] = -gy
        for i in (0, nx - 1):
            ip = i + 1 if i < nx - 1 else 0
            im = i - 1 if i > 0 else nx - 1
            gx, gy = _adv_mac(u0[i], u0[ip], u0[im], uN[i], uS[i], v0[i], vN[i], vS[i], v0[ip], v0[im],
                              vS[ip], uN[im], c2, c1)
            rxj[i] = -gx
            ryj[i] = -gy
        _finish(rxj, ryj, fx, fy, inv_rho, has_force, k1, k2, mode, consume, j)
        rowmax[j] = abs_max_row(u0, v0)


@njit(cache=True, fastmath=True, nogil=True)
def swap_mean(a, b, j0, j1):
    """a ← b and b ← ½(a + b), both components, rows j0 ≤ j < j1 (AB schemes: uⁿ⁺¹ into u, the structure's
    velocity ½(uⁿ + uⁿ⁺¹) into the other buffer)."""
    n = a.shape[2]
    for c in range(a.shape[0]):
        for j in range(j0, j1):
            aj, bj = a[c, j], b[c, j]
            for i in range(n):
                new = bj[i]
                bj[i] = 0.5 * (aj[i] + new)
                aj[i] = new
