"""Periodic incompressible Navier-Stokes: Peskin (2002) midpoint scheme, skew-symmetric advection,
exact spectral projection with the symbols of the finite-difference operators, on a collocated grid
(centred D⁰, as Peskin 2002) or a staggered MAC grid (compact divergence and gradient: D·G is the
5-point Laplacian, better discrete volume conservation of immersed membranes, Griffith 2012). 8 real FFTs per step: û is kept in spectral space."""
import numpy as np
from concurrent.futures import ThreadPoolExecutor

from numba import njit

from .grid import FFTPlans


@njit(cache=True, fastmath=True, inline="always")
def _store(fx, fy, inv_rho, has_force, rx, ry, j, i, nx, ny):
    """r = f/ρ − N at one node (f omitted for a fluid without structure)."""
    if has_force:
        rx[j, i] = fx[j, i] * inv_rho - nx
        ry[j, i] = fy[j, i] * inv_rho - ny
    else:
        rx[j, i] = -nx
        ry[j, i] = -ny


@njit(cache=True, fastmath=True, inline="always")
def _adv(u, v, fx, fy, inv_rho, has_force, rx, ry, c, j, jm, jp, i, im, ip):
    uc = u[j, i]
    vc = v[j, i]
    ue, uw, un, us = u[j, ip], u[j, im], u[jp, i], u[jm, i]
    ve, vw, vn, vs = v[j, ip], v[j, im], v[jp, i], v[jm, i]
    nx = c * (uc * (ue - uw) + vc * (un - us) + (ue * ue - uw * uw) + (vn * un - vs * us))
    ny = c * (uc * (ve - vw) + vc * (vn - vs) + (ue * ve - uw * vw) + (vn * vn - vs * vs))
    _store(fx, fy, inv_rho, has_force, rx, ry, j, i, nx, ny)
    return max(abs(uc), abs(vc))


@njit(cache=True, fastmath=True, nogil=True)
def advection_rhs(u, v, fx, fy, inv_rho, has_force, rx, ry, h, rowmax, j0, j1):
    """r = f/ρ − N(u), N(u) = ½[u·D⁰u + D⁰·(uu)] (centred, periodic) on rows j0 ≤ j < j1; rowmax[j] = max |u|
    of both components on row j."""
    n = u.shape[0]
    c = 0.5 / (2.0 * h)
    for j in range(j0, j1):
        jm = j - 1 if j > 0 else n - 1
        jp = j + 1 if j < n - 1 else 0
        m = _adv(u, v, fx, fy, inv_rho, has_force, rx, ry, c, j, jm, jp, 0, n - 1, 1)
        for i in range(1, n - 1):
            m = max(m, _adv(u, v, fx, fy, inv_rho, has_force, rx, ry, c, j, jm, jp, i, i - 1, i + 1))
        rowmax[j] = max(m, _adv(u, v, fx, fy, inv_rho, has_force, rx, ry, c, j, jm, jp, n - 1, n - 2, 0))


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
def advection_rhs_mac(u, v, fx, fy, inv_rho, has_force, rx, ry, h, rowmax, j0, j1):
    """MAC (staggered) grid: u[j, i] at ((i+½)h, jh), v[j, i] at (ih, (j+½)h). Skew-symmetric
    N = ½[(u·∇)u + ∇·(uu)] with second-order averages, rows j0 ≤ j < j1; rowmax as in advection_rhs.
    Row views, the periodic columns apart, the force and the max in their own passes."""
    n = u.shape[0]
    c2 = 0.5 / (2.0 * h)
    c1 = 0.5 / h
    for j in range(j0, j1):
        jm = j - 1 if j > 0 else n - 1
        jp = j + 1 if j < n - 1 else 0
        u0, uN, uS, v0, vN, vS, rxj, ryj = u[j], u[jp], u[jm], v[j], v[jp], v[jm], rx[j], ry[j]
        for i in range(1, n - 1):
            nx, ny = _adv_mac(u0[i], u0[i + 1], u0[i - 1], uN[i], uS[i], v0[i], vN[i], vS[i], v0[i + 1],
                              v0[i - 1], vS[i + 1], uN[i - 1], c2, c1)
            rxj[i] = -nx
            ryj[i] = -ny
        for i in (0, n - 1):
            ip = i + 1 if i < n - 1 else 0
            im = i - 1 if i > 0 else n - 1
            nx, ny = _adv_mac(u0[i], u0[ip], u0[im], uN[i], uS[i], v0[i], vN[i], vS[i], v0[ip], v0[im],
                              vS[ip], uN[im], c2, c1)
            rxj[i] = -nx
            ryj[i] = -ny
        if has_force:
            fxj, fyj = fx[j], fy[j]
            for i in range(n):
                rxj[i] += fxj[i] * inv_rho
                ryj[i] += fyj[i] * inv_rho
        m = 0.0
        for i in range(n):
            m = max(m, abs(u0[i]), abs(v0[i]))
        rowmax[j] = m


@njit(cache=True, fastmath=True, nogil=True)
def spectral_half(uh, rh, out_inv, ax, ay, inv_d2, visc, half_dt, j0, j1):
    """û½ = P[ûⁿ + (Δt/2) r̂] / (1 − (Δt/2)ν L), written (× scale) into the inverse-FFT buffer only.
    ax, ay: complex 1D symbols of the divergence (collocated i·sin(θ)/h, staggered (1 − e^{−iθ})/h; the
    gradient is −conj of it). P w = w − conj(a)·(a·w)/|a|²; inv_d2 = 1/|a|² (0 for the unprojected a = 0
    modes) and visc = scale/(1 − (Δt/2)νL) are tables (projection_table, viscous_tables). Rows j0 ≤ j < j1."""
    nx = uh.shape[2]
    for j in range(j0, j1):
        b = ay[j]
        bc = b.conjugate()
        for i in range(nx):
            a = ax[i]
            wx = uh[0, j, i] + half_dt * rh[0, j, i]
            wy = uh[1, j, i] + half_dt * rh[1, j, i]
            q = (a * wx + b * wy) * inv_d2[j, i]
            d = visc[j, i]
            out_inv[0, j, i] = (wx - a.conjugate() * q) * d
            out_inv[1, j, i] = (wy - bc * q) * d


@njit(cache=True, fastmath=True, nogil=True)
def spectral_full(uh, rh, out_inv, ph, store_p, ax, ay, inv_d2, grow, shrink, dt, rho, scale, j0, j1):
    """ûⁿ⁺¹ = P[(1 + (Δt/2)νL)ûⁿ + Δt r̂½] / (1 − (Δt/2)νL), in place in uh; p̂ = −ρ q/Δt from the projection.
    grow = 1 + (Δt/2)νL and shrink = 1/(1 − (Δt/2)νL) are tables (viscous_tables). Rows j0 ≤ j < j1."""
    nx = uh.shape[2]
    c = -rho / dt
    for j in range(j0, j1):
        b = ay[j]
        bc = b.conjugate()
        for i in range(nx):
            a = ax[i]
            e = grow[j, i]
            wx = e * uh[0, j, i] + dt * rh[0, j, i]
            wy = e * uh[1, j, i] + dt * rh[1, j, i]
            q = (a * wx + b * wy) * inv_d2[j, i]
            if store_p:
                ph[j, i] = c * q
            d = shrink[j, i]
            wx = (wx - a.conjugate() * q) * d
            wy = (wy - bc * q) * d
            uh[0, j, i] = wx
            uh[1, j, i] = wy
            out_inv[0, j, i] = wx * scale
            out_inv[1, j, i] = wy * scale


def projection_table(grid):
    """1/|a|² on the spectral grid (0 where a = 0: the mean mode, and the Nyquist modes of the collocated
    centred divergence, are left unprojected)."""
    d2 = np.abs(grid.ax[None, :]) ** 2 + np.abs(grid.ay[:, None]) ** 2
    out = np.zeros_like(d2)
    np.divide(1.0, d2, out=out, where=d2 > 0.0)
    return out


def viscous_tables(grid, dt, nu, scale):
    """(scale/(1 − (Δt/2)νL), 1 + (Δt/2)νL, 1/(1 − (Δt/2)νL)): the half step's (backward Euler over Δt/2)
    and the full step's (Crank-Nicolson) factors."""
    e = 0.5 * dt * nu * (grid.lx[None, :] + grid.ly[:, None])
    return scale / (1.0 - e), 1.0 + e, 1.0 / (1.0 - e)


class Fluid:
    """Fluid state (û in spectral space, u in physical space) and the two half-steps of the scheme.
    With grid.threads = T > 1 the grid kernels run on T row blocks (a pool of T − 1 worker threads; the
    kernels release the GIL) and the FFTs are batched plans on T FFTW threads."""

    def __init__(self, grid, rho, mu, store_pressure=False):
        self.grid, self.rho, self.mu = grid, float(rho), float(mu)
        self.threads = grid.threads
        self._pool = ThreadPoolExecutor(self.threads - 1) if self.threads > 1 else None
        self._rowmax = np.zeros(grid.n)
        self._blocks = np.linspace(0, grid.n, self.threads + 1).astype(int)
        self.nu = self.mu / self.rho
        self.u = grid.real_array(2)          # uⁿ (physical)
        self.u_half = grid.real_array(2)     # u½ (physical)
        self.uh = grid.spectral_array(2)     # ûⁿ (unnormalised r2c of uⁿ)
        self._r = grid.real_array(2)         # real FFT input buffers (right-hand sides)
        self._c = grid.spectral_array(2)     # spectral FFT buffers
        self.ph = grid.spectral_array()
        self.store_pressure = store_pressure
        self.plans = FFTPlans(grid, self._r, self._c, {"u": self.u, "u_half": self.u_half}, threads=self.threads)
        self._scale = 1.0 / grid.n**2
        self._nof = np.zeros((1, 1))
        self.max_u = 0.0
        self.inv_d2 = projection_table(grid)
        self._tables_dt = None

    def _tables(self, dt):
        if self._tables_dt != dt:
            self._visc_half, self._grow, self._shrink = viscous_tables(self.grid, dt, self.nu, self._scale)
            self._tables_dt = dt

    def set_velocity(self, u, v):
        self.u[0], self.u[1] = u, v
        self._r[0], self._r[1] = u, v
        for i in range(2):
            self.plans.forward(i)
        self.uh[...] = self._c

    def _rhs(self, vel, force):
        has_f = force is not None
        fx, fy = (force[0], force[1]) if has_f else (self._nof, self._nof)
        g = self.grid
        kernel = advection_rhs_mac if g.staggered else advection_rhs
        self._rows(kernel, vel[0], vel[1], fx, fy, 1.0 / self.rho, has_f, self._r[0], self._r[1], g.h, self._rowmax)
        self.plans.forward_all()
        return self._rowmax.max()

    def _rows(self, kernel, *args):
        """kernel(*args, j0, j1) over all rows, in blocks on the pool when threads > 1."""
        b = self._blocks
        if self._pool is None:
            kernel(*args, 0, self.grid.n)
            return
        futures = [self._pool.submit(kernel, *args, b[k], b[k + 1]) for k in range(1, self.threads)]
        kernel(*args, b[0], b[1])
        for f in futures:
            f.result()

    def half_step(self, dt, force=None):
        """u½ from uⁿ and f½ (backward-Euler viscosity over Δt/2)."""
        g = self.grid
        self._tables(dt)
        self.max_u = self._rhs(self.u, force)
        self._rows(spectral_half, self.uh, self._c, self._c, g.ax, g.ay, self.inv_d2, self._visc_half, 0.5 * dt)
        self.plans.inverse_all("u_half")

    def full_step(self, dt, force=None):
        """uⁿ⁺¹ from uⁿ, u½ and f½ (Crank-Nicolson viscosity, advection at the midpoint)."""
        g = self.grid
        self._rhs(self.u_half, force)
        self._tables(dt)
        self._rows(spectral_full, self.uh, self._c, self._c, self.ph, self.store_pressure, g.ax, g.ay, self.inv_d2,
                   self._grow, self._shrink, dt, self.rho, self._scale)
        self.plans.inverse_all("u")

    def step(self, dt, force=None):
        self.half_step(dt, force)
        self.full_step(dt, force)

    def pressure(self):
        """Pressure of the last full step on the grid (requires store_pressure)."""
        return np.fft.irfft2(self.ph, s=self.grid.shape)

    def vorticity(self):
        """ω = ∂v/∂x − ∂u/∂y (collocated: at the nodes; staggered: at the cell corners ((i+½)h, (j+½)h))."""
        u, v, h = self.u[0], self.u[1], self.grid.h
        if self.grid.staggered:
            return ((np.roll(v, -1, 1) - v) - (np.roll(u, -1, 0) - u)) / h
        return ((np.roll(v, -1, 1) - np.roll(v, 1, 1)) - (np.roll(u, -1, 0) - np.roll(u, 1, 0))) / (2 * h)

    def fft_time_probe(self, repeats=50):
        """Median seconds of the 8 real FFTs of one step (4 r2c + 4 c2r), each execute timed alone."""
        import time
        samples = []
        for _ in range(repeats):
            total = 0.0
            for k in range(2):
                for i in range(2):
                    t0 = time.perf_counter()
                    self.plans.forward(i)
                    total += time.perf_counter() - t0
                self._c[...] = self.uh * self._scale
                for i in range(2):
                    t0 = time.perf_counter()
                    self.plans.inverse("u_half", i)
                    total += time.perf_counter() - t0
            samples.append(total)
        return float(np.median(samples))
