"""Navier-Stokes core against the exact Taylor-Green vortex: second order in space and time."""
import numpy as np
import pytest

from solver.config import resolve
from solver.run import prepare


LAYOUTS = ["staggered", "collocated"]


def tg_error(n, layout, t_end=1.0, precision="float64"):
    cfg = resolve({"scene": {"type": "taylor_green"},
                   "grid": {"n": n, "length": 2 * np.pi, "layout": layout, "precision": precision},
                   "fluid": {"mu": 0.05}, "time": {"dt": float(2 * np.pi / n / 2), "t_end": t_end},
                   "output": {"every": 1000000}})
    scene, sim = prepare(cfg)
    assert scene.model.fluid.u.dtype == np.dtype(precision)
    sim.run()
    rec = scene.recorders[0]
    rec(scene.model)
    return rec.data["error_linf"][-1]


@pytest.mark.parametrize("layout", LAYOUTS)
def test_taylor_green_second_order(layout):
    errs = [tg_error(n, layout) for n in (32, 64, 128)]
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders >= 1.9), (errs, orders)
    assert errs[1] < 1e-4  # numerics.md (collocated): 7.25e-5 at N = 64


@pytest.mark.parametrize("layout", LAYOUTS)
def test_kinetic_energy_decays_at_viscous_rate(layout):
    cfg = resolve({"scene": {"type": "taylor_green"}, "grid": {"n": 64, "length": 2 * np.pi, "layout": layout},
                   "fluid": {"mu": 0.05}, "time": {"dt": 0.02, "t_end": 1.0}, "output": {"every": 5}})
    scene, sim = prepare(cfg)
    sim.run()
    ke = np.array(scene.recorders[0].data["kinetic_energy"])
    t = np.array(scene.recorders[0].t)
    expected = ke[0] * np.exp(-4 * 0.05 * t)   # E ~ F² = e^{-4νt} for k = 1
    assert np.max(np.abs(ke / expected - 1)) < 2e-3


@pytest.mark.parametrize("layout", LAYOUTS)
def test_divergence_free_after_step(layout):
    cfg = resolve({"scene": {"type": "taylor_green"}, "grid": {"n": 32, "length": 1.0, "layout": layout},
                   "time": {"dt": 0.001, "t_end": 0.01}})
    scene, sim = prepare(cfg)
    fl = scene.model.fluid
    rng = np.random.default_rng(0)
    fl.set_velocity(rng.standard_normal((32, 32)), rng.standard_normal((32, 32)))
    f = scene.model.grid.real_array(2)
    f[...] = rng.standard_normal(f.shape)
    fl.step(0.001, f)
    u, v, h = fl.u[0], fl.u[1], scene.model.grid.h
    if layout == "staggered":   # compact MAC divergence at the cell centres
        div = (u - np.roll(u, 1, 1) + v - np.roll(v, 1, 0)) / h
    else:                       # centred D0 (the unprojected k ∈ {0, N/2} modes are in its kernel)
        div = (np.roll(u, -1, 1) - np.roll(u, 1, 1) + np.roll(v, -1, 0) - np.roll(v, 1, 0)) / (2 * h)
    assert np.abs(div).max() < 1e-9 * np.abs(u).max() / h


@pytest.mark.parametrize("layout", LAYOUTS)
def test_two_threads_give_the_serial_result(layout):
    """grid.threads = 2 (row blocks on a worker thread, batched FFTW plans on 2 threads) changes only
    round-off: an IB racetrack run agrees with the serial one to 1e-12 relative."""
    X, U = {}, {}
    for threads in (1, 2):
        cfg = resolve({"scene": {"type": "racetrack"}, "grid": {"n": 64, "layout": layout, "threads": threads},
                       "time": {"t_end": 0.02}})
        scene, sim = prepare(cfg)
        sim.run()
        X[threads], U[threads] = scene.model.X.copy(), scene.model.fluid.u.copy()
    assert np.abs(X[2] - X[1]).max() < 1e-12
    assert np.abs(U[2] - U[1]).max() < 1e-12 * max(1.0, np.abs(U[1]).max())
    assert np.abs(U[1]).max() > 0


@pytest.mark.parametrize("layout", ["staggered", "collocated"])
def test_spectral_steps_match_the_projection_and_viscous_factors_mode_by_mode(layout):
    """The table-driven kernels against P w = w − conj(a)(a·w)/|a|² and the backward-Euler (Δt/2) and
    Crank-Nicolson factors written out in numpy, on random spectra."""
    from solver.fluid import projection_table, spectral_full, spectral_half, viscous_tables
    from solver.grid import Grid
    g = Grid(32, 1.0, layout)
    rng = np.random.default_rng(3)
    shape = (2,) + g.spectral_shape
    uh = rng.normal(size=shape) + 1j * rng.normal(size=shape)
    rh = rng.normal(size=shape) + 1j * rng.normal(size=shape)
    dt, nu, scale, rho = 0.01, 0.3, 1.0 / g.n**2, 2.0
    a, b = g.ax[None, :], g.ay[:, None]
    L = g.lx[None, :] + g.ly[:, None]
    d2 = np.abs(a) ** 2 + np.abs(b) ** 2

    def project(w):
        q = np.where(d2 > 0, (a * w[0] + b * w[1]) / np.where(d2 > 0, d2, 1.0), 0.0)
        return np.stack([w[0] - np.conj(a) * q, w[1] - np.conj(b) * q]), q

    inv_d2 = projection_table(g)
    half, grow, shrink = viscous_tables(g, dt, nu, scale)
    out = np.zeros_like(uh)
    spectral_half(uh, rh, out, g.ax, g.ay, inv_d2, half, 0.5 * dt, 0, g.n)
    expect, _ = project(uh + 0.5 * dt * rh)
    np.testing.assert_allclose(out, expect * scale / (1 - 0.5 * dt * nu * L), rtol=1e-12, atol=1e-14)
    w, q = project((1 + 0.5 * dt * nu * L) * uh + dt * rh)
    ph, u_new = np.zeros(g.spectral_shape, complex), uh.copy()
    spectral_full(u_new, rh, out, ph, True, g.ax, g.ay, inv_d2, grow, shrink, dt, rho, scale, 0, g.n)
    np.testing.assert_allclose(u_new, w / (1 - 0.5 * dt * nu * L), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out, u_new * scale, rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(ph, -rho * q / dt, rtol=1e-12, atol=1e-12)


def _sheared_vortices(fl, steps, dt):
    """Run a periodic flow whose advection is not a gradient (the Taylor-Green test does not see the time
    error of N): ψ = sin x sin y + ½ cos(2x + y) + 0.3 sin(x − 2y), projected on the discrete grid."""
    g = fl.grid
    xu, yu = np.meshgrid(*g.component_coords(0))
    xv, yv = np.meshgrid(*g.component_coords(1))
    u = np.sin(xu) * np.cos(yu) - 0.5 * np.sin(2 * xu + yu) - 0.6 * np.cos(xu - 2 * yu)
    v = -np.cos(xv) * np.sin(yv) + np.sin(2 * xv + yv) - 0.3 * np.cos(xv - 2 * yv)
    fl.set_velocity(u, v)
    a, b = g.ax[None, :], g.ay[:, None]
    q = (a * fl.uh[0] + b * fl.uh[1]) * fl.inv_d2
    fl.uh[0] -= np.conj(a) * q
    fl.uh[1] -= np.conj(b) * q
    for c in range(2):
        fl.u[c] = np.fft.irfft2(fl.uh[c], s=g.shape)
    for _ in range(steps):
        fl.step(dt)
    return fl.u.copy()


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("scheme", ["midpoint", "ab2", "ab3"])
def test_nonlinear_flow_second_order_in_time(scheme, layout):
    """Every time scheme is second order in Δt on a flow with strong advection (max |u| ≈ 1.8, ν = 0.01,
    T = 1, N = 32 fixed; reference Δt = T/512). A first-order extrapolation of N (say Nⁿ alone) fails."""
    from solver.fluid import Fluid
    from solver.grid import Grid
    g = Grid(32, 2 * np.pi, layout)
    run = lambda k: _sheared_vortices(Fluid(g, 1.0, 0.01, scheme=scheme), k, 1.0 / k)
    ref = run(512)
    errs = np.array([np.abs(run(k) - ref).max() for k in (16, 32, 64)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(orders > 1.85), (errs, orders)
    assert errs[0] < 1e-2 * np.abs(ref).max()


@pytest.mark.parametrize("layout", LAYOUTS)
def test_euler_is_first_order_in_time(layout):
    """The first-order scheme (the Ciona C code's: explicit advection, backward-Euler viscosity) on the same
    strongly advected flow: its error halves with Δt (order 1 ± 0.2), where every other scheme's quarters."""
    from solver.fluid import Fluid
    from solver.grid import Grid
    g = Grid(32, 2 * np.pi, layout)
    run = lambda k: _sheared_vortices(Fluid(g, 1.0, 0.01, scheme="euler"), k, 1.0 / k)
    ref = run(2048)
    errs = np.array([np.abs(run(k) - ref).max() for k in (32, 64, 128)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(np.abs(orders - 1.0) < 0.2), (errs, orders)


def test_euler_kernel_is_the_backward_euler_projection_mode_by_mode():
    """The first-order step's kernel (spectral_full with grow = 1, shrink = 1/(1 − Δt νL)):
    ûⁿ⁺¹ = P[ûⁿ + Δt r̂]/(1 − Δt νL), in place and scaled into the inverse buffer."""
    from solver.fluid import projection_table, spectral_full
    from solver.grid import Grid
    g = Grid(16, 2 * np.pi, "collocated")
    rng = np.random.default_rng(0)
    shape = (2,) + g.spectral_shape
    uh = rng.normal(size=shape) + 1j * rng.normal(size=shape)
    rh = rng.normal(size=shape) + 1j * rng.normal(size=shape)
    dt, nu, scale = 0.01, 0.3, 1.0 / g.cells
    L = g.lx[None, :] + g.ly[:, None]
    a, b = g.ax[None, :], g.ay[:, None]
    inv_d2 = projection_table(g)
    w = uh + dt * rh
    q = (a * w[0] + b * w[1]) * inv_d2
    expect = np.stack([w[0] - np.conj(a) * q, w[1] - np.conj(b) * q]) / (1 - dt * nu * L)
    out, new = np.zeros_like(uh), uh.copy()
    spectral_full(new, rh, out, np.zeros(g.spectral_shape, complex), False, g.ax, g.ay, inv_d2, np.ones_like(L),
                  1.0 / (1.0 - dt * nu * L), dt, 1.0, scale, 0, g.n)
    np.testing.assert_allclose(new, expect, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out, expect * scale, rtol=1e-12, atol=1e-16)
