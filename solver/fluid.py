"""Periodic incompressible Navier-Stokes: Peskin (2002) midpoint scheme, skew-symmetric advection,
exact spectral projection with the symbols of the finite-difference operators, on a collocated grid
(centred D⁰, as Peskin 2002) or a staggered MAC grid (compact divergence and gradient: D·G is the
5-point Laplacian, better discrete volume conservation of immersed membranes, Griffith 2012). 8 real FFTs per step: û is kept in spectral space."""
import numpy as np
from concurrent.futures import ThreadPoolExecutor

from numba import njit

from .advection import AB2, AB3, KEEP, PLAIN, advection_rhs, advection_rhs_mac, swap_mean
from .grid import FFTPlans

SCHEMES = {"midpoint": 0, "ab2": 2, "ab3": 3, "euler": 0}   # time scheme -> Adams-Bashforth order of N (0: none)
FIRST_ORDER = ("euler",)      # first order in Δt (the Ciona C code's integrator); the others are second order
# k = 0 (box-mean) Fourier mode: `free` lets it evolve with the net force, dū/dt = ΣF/(ρ Lx Ly) (+ the mean of N,
# zero for a discretely divergence-free field); `zero` removes the k = 0 mode of the right-hand side (the net
# spread force) every step, so the box-mean velocity keeps its initial value
MEAN_MODES = ("free", "zero")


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

    def __init__(self, grid, rho, mu, store_pressure=False, scheme="ab3", mean_mode="free"):
        if scheme not in SCHEMES:
            raise ValueError(f"unknown time scheme {scheme!r}; choose one of {', '.join(SCHEMES)}")
        self.grid, self.rho, self.mu = grid, float(rho), float(mu)
        self.scheme, self._order = scheme, SCHEMES[scheme]
        self._step = {"midpoint": Fluid.step_midpoint, "euler": Fluid.step_euler}.get(scheme, Fluid.step_ab)
        self._euler_dt, self._euler_tables = None, None
        self.threads = grid.threads
        self._pool = ThreadPoolExecutor(self.threads - 1) if self.threads > 1 else None
        self._rowmax = np.zeros(grid.ny)
        self._real = grid.real_dtype          # scalars passed to the grid kernels in the grid's precision           # one entry per row (y)
        self._blocks = np.linspace(0, grid.ny, self.threads + 1).astype(int)
        self.nu = self.mu / self.rho
        self.u = grid.real_array(2)          # uⁿ (physical)
        self.u_half = grid.real_array(2)     # u½ (physical)
        self.uh = grid.spectral_array(2)     # ûⁿ (unnormalised r2c of uⁿ)
        self._r = grid.real_array(2)         # real FFT input buffers (right-hand sides)
        self._c = grid.spectral_array(2)     # spectral FFT buffers
        self.ph = grid.spectral_array()
        self.store_pressure = store_pressure
        self.plans = FFTPlans(grid, self._r, self._c, {"u": self.u, "u_half": self.u_half}, threads=self.threads)
        self._scale = 1.0 / grid.cells     # 1/(nx·ny): the FFTs are unnormalised
        self._nof = np.zeros((1, 1), grid.real_dtype)
        # AB schemes: two slots of kept −N (the newest in slot _new), _count of them valid, for step _ab_dt
        self._keep = np.stack([grid.real_array(2), grid.real_array(2)]) if self._order else None
        self._new, self._count, self._ab_dt = 0, 0, None
        self._nokeep = np.zeros((2, 1, 1), grid.real_dtype)
        if self._order:   # load or compile the AB-only kernel now, not inside the timed steps
            swap_mean(self._nokeep.copy(), self._nokeep.copy(), 0, 1)
        self.max_u = 0.0
        self.inv_d2 = projection_table(grid).astype(grid.real_dtype)
        self.ax, self.ay = grid.ax.astype(grid.complex_dtype), grid.ay.astype(grid.complex_dtype)
        self._tables_dt = None
        self.mean_mode = mean_mode
        # float32 grids: the k = 0 mode (the box mean) is kept and built up in float64, ū += Δt·mean(r) with
        # mean(r) a float64 reduction of the right-hand side, and written into û and the inverse FFTs' input;
        # the complex64 k = 0 mode would sum nx·ny values and every increment ΣF Δt/(ρ Lx Ly) in float32.
        # float64 grids read the k = 0 mode of û (the same bits as before this was added).
        self._exact_mean = grid.real_dtype != np.float64
        self._mean = np.zeros(2)             # ūⁿ (float32 grids)
        self._rmean = np.zeros(2)            # the box mean of the last right-hand side r (float32 grids)

    @property
    def mean_mode(self):
        return self._mean_mode

    @mean_mode.setter
    def mean_mode(self, mode):
        if mode not in MEAN_MODES:
            raise ValueError(f"unknown fluid mean mode {mode!r}; choose one of {', '.join(MEAN_MODES)}")
        self._mean_mode, self._zero_mean = mode, mode == "zero"

    @property
    def box_mean_velocity(self):
        """The k = 0 Fourier mode of uⁿ: the box average of each component (2-vector, float64), read from û
        (O(1)); on a float32 grid the float64 box mean kept beside û (_exact_mean)."""
        if self._exact_mean:
            return self._mean.copy()
        return self.uh[:, 0, 0].real.astype(np.float64) * self._scale

    def _tables(self, dt):
        if self._tables_dt != dt:
            self._visc_half, self._grow, self._shrink = (
                t.astype(self._real) for t in viscous_tables(self.grid, dt, self.nu, self._scale))
            self._tables_dt = dt

    def set_velocity(self, u, v):
        self.u[0], self.u[1] = u, v
        self._r[0], self._r[1] = u, v
        for i in range(2):
            self.plans.forward(i)
        self.uh[...] = self._c
        if self._exact_mean:
            self._mean[:] = self.u.mean(axis=(1, 2), dtype=np.float64)      # of the field as stored
            self.uh[:, 0, 0] = self._mean / self._scale

    def _rhs(self, vel, force, mode=PLAIN, consume=False):
        has_f = force is not None
        fx, fy = (force[0], force[1]) if has_f else (self._nof, self._nof)
        g = self.grid
        kernel = advection_rhs_mac if g.staggered else advection_rhs
        if mode == PLAIN:
            k1 = k2 = self._nokeep
        else:   # newest kept −N, the older one; the new −N(uⁿ) overwrites the older
            k1, k2 = self._keep[self._new], self._keep[1 - self._new]
        self._rows(kernel, vel[0], vel[1], fx, fy, self._real(1.0 / self.rho), has_f, self._r[0], self._r[1],
                   self._real(g.h), self._rowmax,
                   k1, k2, mode, consume)
        if self._exact_mean:
            self._rmean[:] = 0.0 if self._zero_mean else self._r.mean(axis=(1, 2), dtype=np.float64)
        self.plans.forward_all()
        if self._zero_mean:      # mean_mode zero: no net force on the box (the k = 0 mode of r̂)
            self._c[:, 0, 0] = 0.0
        return self._rowmax.max()

    def _rows(self, kernel, *args):
        """kernel(*args, j0, j1) over all rows, in blocks on the pool when threads > 1."""
        b = self._blocks
        if self._pool is None:
            kernel(*args, 0, self.grid.ny)
            return
        futures = [self._pool.submit(kernel, *args, b[k], b[k + 1]) for k in range(1, self.threads)]
        kernel(*args, b[0], b[1])
        for f in futures:
            f.result()

    def half_step(self, dt, force=None, mode=PLAIN):
        """u½ from uⁿ and f½ (backward-Euler viscosity over Δt/2)."""
        self._tables(dt)
        self.max_u = self._rhs(self.u, force, mode)
        self._rows(spectral_half, self.uh, self._c, self._c, self.ax, self.ay, self.inv_d2, self._visc_half,
                   self._real(0.5 * dt))
        if self._exact_mean:                 # ū½ = ūⁿ + (Δt/2) mean(r), in float64
            self._c[:, 0, 0] = self._mean + 0.5 * dt * self._rmean
        self.plans.inverse_all("u_half")

    def full_step(self, dt, force=None):
        """uⁿ⁺¹ from uⁿ, u½ and f½ (Crank-Nicolson viscosity, advection at the midpoint). The force's last
        use: it is zeroed as it is read, ready for the next spreading."""
        self._rhs(self.u_half, force, consume=True)
        self._full(dt)
        self.plans.inverse_all("u")

    def _full(self, dt):
        self._tables(dt)
        r = self._real
        self._rows(spectral_full, self.uh, self._c, self._c, self.ph, self.store_pressure, self.ax, self.ay,
                   self.inv_d2, self._grow, self._shrink, r(dt), r(self.rho), r(self._scale))
        if self._exact_mean:                 # ūⁿ⁺¹ = ūⁿ + Δt mean(r), in float64
            self._mean += dt * self._rmean
            self.uh[:, 0, 0] = self._mean / self._scale
            self._c[:, 0, 0] = self._mean

    def step(self, dt, force=None):
        """One step of the scheme chosen at construction (SCHEMES); `force` (f½ on the grid) is left zeroed.
        Afterwards u = uⁿ⁺¹ and u_half = the velocity the structure moves with over the step (midpoint: u½;
        ab2, ab3: ½(uⁿ + uⁿ⁺¹), the same field in Stokes flow)."""
        self._step(self, dt, force)

    def step_midpoint(self, dt, force=None):
        """Peskin (2002): half step to u½, full step with N(u½). 8 real FFTs, 2 advection passes."""
        self.half_step(dt, force)
        self.full_step(dt, force)

    def step_euler(self, dt, force=None):
        """First order (the Ciona C code's integrator): ûⁿ⁺¹ = P[ûⁿ + Δt(−N(uⁿ) + fⁿ/ρ)] / (1 − Δt νL); the
        structure moves with uⁿ⁺¹ (u_half = uⁿ⁺¹). 4 real FFTs, 1 advection pass."""
        if self._euler_dt != dt:      # the full step's kernel with grow = 1, shrink = 1/(1 − Δt νL)
            e = dt * self.nu * (self.grid.lx[None, :] + self.grid.ly[:, None])
            self._euler_tables, self._euler_dt = (np.ones_like(e, self._real), (1.0 / (1.0 - e)).astype(self._real)), dt
        self.max_u = self._rhs(self.u, force, consume=True)
        r = self._real
        self._rows(spectral_full, self.uh, self._c, self._c, self.ph, self.store_pressure, self.ax, self.ay,
                   self.inv_d2, *self._euler_tables, r(dt), r(self.rho), r(self._scale))
        if self._exact_mean:                 # ūⁿ⁺¹ = ūⁿ + Δt mean(r), in float64
            self._mean += dt * self._rmean
            self.uh[:, 0, 0] = self._mean / self._scale
            self._c[:, 0, 0] = self._mean
        self.plans.inverse_all("u")
        np.copyto(self.u_half, self.u)

    def step_ab(self, dt, force=None):
        """The midpoint scheme with N at the midpoint extrapolated by Adams-Bashforth (ab2: 3/2 Nⁿ − 1/2 Nⁿ⁻¹;
        ab3: 23/12 Nⁿ − 16/12 Nⁿ⁻¹ + 5/12 Nⁿ⁻²), so the half step is not needed: 4 real FFTs, 1 advection
        pass. Viscosity (Crank-Nicolson), force and projection are those of the full step; ½(uⁿ + uⁿ⁺¹) equals
        the midpoint scheme's u½ when N = 0. The first step (and any step after Δt changes) is a midpoint step
        that keeps N(uⁿ); ab3 takes one ab2 step before it has two kept fields."""
        if self._ab_dt != dt:
            self._count, self._ab_dt = 0, dt
        if self._count == 0:
            self.half_step(dt, force, KEEP)
            self.full_step(dt, force)
        else:
            mode = AB3 if self._order == 3 and self._count >= 2 else AB2
            self.max_u = self._rhs(self.u, force, mode, consume=True)
            self._full(dt)
            self.plans.inverse_all("u_half")
            self._rows(swap_mean, self.u, self.u_half)
        self._new = 1 - self._new
        self._count = min(self._count + 1, self._order - 1)

    def history(self):
        """State beyond (û, u) the next step depends on (checkpoints): the AB history, the float64 box mean."""
        out = {"mean": self._mean.copy()} if self._exact_mean else {}
        if self._keep is None:
            return out
        return {**out, "keep": self._keep.copy(), "slots": np.array([self._new, self._count]),
                "ab_dt": np.array(np.nan if self._ab_dt is None else self._ab_dt)}

    def load_history(self, s):
        if self._exact_mean:
            self._mean[:] = s["mean"] if "mean" in s else self.uh[:, 0, 0].real * self._scale
        if self._keep is None:
            return
        self._keep[...] = s["keep"]
        self._new, self._count = (int(x) for x in s["slots"])
        dt = float(s["ab_dt"])
        self._ab_dt = None if np.isnan(dt) else dt

    def pressure(self):
        """Pressure of the last full step on the grid (requires store_pressure)."""
        return np.fft.irfft2(self.ph, s=self.grid.shape)

    def vorticity(self):
        """ω = ∂v/∂x − ∂u/∂y (collocated: at the nodes; staggered: at the cell corners ((i+½)h, (j+½)h))."""
        u, v, h = self.u[0], self.u[1], self.grid.h
        if self.grid.staggered:
            return ((np.roll(v, -1, 1) - v) - (np.roll(u, -1, 0) - u)) / h
        return ((np.roll(v, -1, 1) - np.roll(v, 1, 1)) - (np.roll(u, -1, 0) - np.roll(u, 1, 0))) / (2 * h)
