"""Structural Δt limit of the explicit IB scheme, estimated from the configuration itself.

Linearise one step of the scheme about the initial state (spreading S and interpolation J frozen at X⁰, no
advection, no viscosity, forces F = −K X with K the structure's stiffness, node force per displacement). The
Lagrangian velocity w = J u then obeys w' = w − Δt·M·K·X½ with M = J P S / ρ (P the discrete projection), and
a mode of M K with eigenvalue λ and z = Δt√λ evolves by a 2×2 map of trace 2 − z² and determinant 1: stable
iff z ≤ 2, so Δt* = 2/√λ_max(M K). Viscosity gives no lasting relief in this scheme: coupling one
structural mode to one fluid mode with viscous number e = ½Δt ν|L| (backward-Euler half step,
Crank-Nicolson full step) keeps the limit at z = 2.00 for every e from 0 to 100, because the
Crank-Nicolson factor (1 − e)/(1 + e) does not damp the fluid's memory. Measured (ellipse at N = 128, 8
time units): the bisected limit is 1.02, 1.00 and 0.90 × Δt* at μ = 10⁻⁴, 10⁻² and 1 (tests/test_dt_auto.py
holds the matrix).

λ_max comes from a power iteration on M K (Rayleigh quotient in the K inner product: a lower bound that
converges quadratically); each iteration is one linearised force evaluation (central differences), one
spread, 4 real FFTs, one spectral projection and one interpolation — about half a fluid step. Springs that
are re-stiffened during the run (muscles) enter at their `max_stiffness`."""
import contextlib

import numpy as np

from . import delta
from .fluid import projection_table, spectral_half
from .grid import FFTPlans
from .forces import ForceSet


class LinearisedIB:
    """K and M = J P S/ρ of a model as operators on Lagrangian vectors (nb×2), using the model's own FFT plans
    and buffers (call before the first step: u_half and the FFT scratch are overwritten)."""

    def __init__(self, model, eps=1e-7):
        self.m, g = model, model.grid
        self.X0 = model.X.copy()
        self.eps = eps * g.h
        # float64 buffers, plans and tables of its own (the fluid's scratch buffers when it is float64 itself):
        # the estimate is made in double whatever grid.precision
        f64, c128, fl = np.float64, np.complex128, model.fluid
        self.f = g.real_array(2, f64)
        self.zero = g.spectral_array(2, c128)
        self.visc = np.full(g.spectral_shape, fl._scale)
        if g.real_dtype == f64:
            self.r, self.c, self.out, self.plans, self.inv_d2 = fl._r, fl._c, fl.u_half, fl.plans, fl.inv_d2
        else:
            self.r, self.c, self.out = g.real_array(2, f64), g.spectral_array(2, c128), g.real_array(2, f64)
            self.plans = FFTPlans(g, self.r, self.c, {"u_half": self.out})
            self.inv_d2 = projection_table(g)
        self.F1, self.F2 = np.zeros_like(self.X0), np.zeros_like(self.X0)
        self._sets = {}

    def forces(self, X, models, out):
        key = tuple(id(f) for f in models)
        if key not in self._sets:
            self._sets[key] = ForceSet(models, len(X))
        out[...] = 0.0
        self._sets[key].add(X, self.m.t, out)

    def stiffness(self, V, models, out):
        """out = K V by central differences of the force (−dF/dX)."""
        s = self.eps / max(np.abs(V).max(), 1e-300)
        self.forces(self.X0 + s * V, models, self.F1)
        self.forces(self.X0 - s * V, models, self.F2)
        np.subtract(self.F2, self.F1, out=out)
        out /= 2.0 * s
        return out

    def mobility(self, G, out):
        """out = J P S G / ρ."""
        m, g, fl = self.m, self.m.grid, self.m.fluid
        self.f[...] = 0.0
        delta.spread(self.X0, G, self.f[0], self.f[1], g.h, m.kid, g.offsets)
        np.multiply(self.f, 1.0 / fl.rho, out=self.r)
        self.plans.forward(0)
        self.plans.forward(1)
        # spectral_half with half_dt = 1 and ν = 0: P[0 + r̂]·scale
        spectral_half(self.zero, self.c, self.c, g.ax, g.ay, self.inv_d2, self.visc, 1.0, 0, g.ny)
        self.plans.inverse("u_half", 0)
        self.plans.inverse("u_half", 1)
        delta.interpolate(self.out[0], self.out[1], self.X0, out, m.kid, g.h, g.offsets)
        return out


def largest_eigenvalue(op, models, V, iterations=400, tol=1e-5):
    """(λ_max of M K, eigenvector) by power iteration from V (modified in place)."""
    Y, Z = np.zeros_like(V), np.zeros_like(V)
    lam_old = 0.0
    for _ in range(iterations):
        op.stiffness(V, models, Y)
        op.mobility(Y, Z)
        vy = float(np.vdot(V, Y))
        lam = float(np.vdot(Y, Z)) / vy if vy > 0 else 0.0
        norm = np.linalg.norm(Z)
        if norm == 0.0 or not np.isfinite(lam):
            return 0.0, V
        V[...] = Z / norm
        if abs(lam - lam_old) <= tol * abs(lam):
            break
        lam_old = lam
    return lam, V


@contextlib.contextmanager
def peak_stiffness(models, zero=()):
    """Springs that are re-stiffened during the run (muscles) at their `max_stiffness`, the models in `zero`
    at stiffness 0, restored on exit."""
    saved = [(f, f.stiffness.copy()) for f in models if hasattr(f, "max_stiffness") or f in zero]
    for f, _ in saved:
        f.stiffness[...] = 0.0 if f in zero else f.max_stiffness
    try:
        yield
    finally:
        for f, k in saved:
            f.stiffness[...] = k


def structural_dt(model, seed=0):
    """{'_combined': Δt*, <model carrying most of the dominant mode's energy>: Δt*, '_eigenvalue': λ} or {}."""
    models = [f for f in model.forces]
    with peak_stiffness(models):
        op = LinearisedIB(model)
        V = np.random.default_rng(seed).standard_normal(op.X0.shape)
        lam, V = largest_eigenvalue(op, models, V)
        if lam <= 0.0:
            return {}
        dt = 2.0 / np.sqrt(lam)
        shares = {f.name: float(np.vdot(V, op.stiffness(V, [f], np.zeros_like(V)))) for f in models}
    dominant = max(shares, key=shares.get)
    return {"_combined": float(dt), dominant: float(dt), "_eigenvalue": float(lam)}
