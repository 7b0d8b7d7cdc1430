"""A rectangular periodic box (grid.height, same h in x and y; arrays (ny, nx)): Taylor-Green order, adjoint and
periodic spreading and interpolation, exact projection, the box-mean velocity ΣF/(ρ Lx Ly), config refusals,
and a racetrack run in a fitted box that records its distance to the periodic images."""
import netCDF4
import numpy as np
import pytest

from solver import delta
from solver.config import ConfigError, resolve
from solver.grid import Grid, fft_friendly, nearest_fft_heights
from solver.model import make_grid
from solver.run import prepare

LAYOUTS = ["staggered", "collocated"]


def tg_error(n, layout, height, t_end=0.5):
    """Taylor-Green in a 1 × height box (one wave per side: k = 2π, q = 2π/height), Δt = h/4."""
    cfg = resolve({"scene": {"type": "taylor_green"}, "grid": {"n": n, "length": 1.0, "height": height,
                                                                "layout": layout},
                   "fluid": {"mu": 0.005}, "time": {"dt": 0.25 / n, "t_end": t_end},
                   "output": {"every": 1000000}})
    scene, sim = prepare(cfg)
    assert scene.model.grid.shape == (int(round(n * height)), n)
    sim.run()
    rec = scene.recorders[0]
    rec(scene.model)
    return rec.data["error_linf"][-1]


@pytest.mark.parametrize("layout", LAYOUTS)
def test_taylor_green_second_order_in_a_rectangular_box(layout):
    """ny = n/2 (height 0.5): the exact solution's modes differ in x and y, so swapped nx/ny anywhere (symbols,
    wraps, scale) breaks the order or the error level."""
    errs = np.array([tg_error(n, layout, 0.5) for n in (32, 64, 128)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(orders >= 1.9), (errs, orders)
    assert errs[-1] < 1.5e-3, errs


def test_taylor_green_exact_solution_is_divergence_free_and_decays():
    """The non-square exact field is the one the solver should follow: zero discrete divergence at t = 0 on the MAC
    grid up to O(h²) and the kinetic energy decays at 2ν(k² + q²)."""
    from solver.scenes.taylor_green import exact
    g = Grid(64, 1.0, "staggered", height=0.5)
    u, v = exact(g, 1.0, 0.01, 0.0)
    div = (u - np.roll(u, 1, 1) + v - np.roll(v, 1, 0)) / g.h
    assert np.abs(div).max() < 0.02 * np.abs(u).max() / g.h
    u1, v1 = exact(g, 1.0, 0.01, 1.0)
    k, q = 2 * np.pi, 4 * np.pi
    assert np.sum(u1**2 + v1**2) / np.sum(u**2 + v**2) == pytest.approx(np.exp(-2 * 0.01 * (k * k + q * q)), rel=1e-12)


OFFSETS = {"collocated": np.zeros((2, 2)), "staggered": np.array([[0.5, 0.0], [0.0, 0.5]])}


def edge_points(Lx, Ly, h, rng, m=40):
    """Points near all four periodic edges (and corners), some just outside the box, plus random ones."""
    e = np.array([-0.7, -0.2, 0.0, 0.3, 0.9, 1.6]) * h
    pts = [(x, y) for x in np.r_[e, Lx - e] for y in (0.37 * Ly, 0.0, Ly - 0.4 * h)]
    pts += [(x, y) for y in np.r_[e, Ly - e] for x in (0.61 * Lx, Lx - 0.2 * h)]
    X = np.array(pts)
    return np.vstack([X, np.c_[rng.uniform(-0.2, 1.2, m) * Lx, rng.uniform(-0.2, 1.2, m) * Ly]])


@pytest.mark.parametrize("layout", sorted(OFFSETS))
@pytest.mark.parametrize("name", sorted(delta.KERNELS))
@pytest.mark.parametrize("nx,ny", [(32, 20), (24, 40)])
def test_spread_interpolate_adjoint_on_a_rectangular_grid(name, layout, nx, ny):
    """Σ_grid (S F)·u h² = Σ_points F·(J u) to round-off on (ny, nx) arrays, points at the periodic edges in x and y;
    each point spreads and interpolates exactly as its periodic images (x + Lx, y + Ly) do."""
    rng = np.random.default_rng(7)
    h = 1.0 / 32
    Lx, Ly = nx * h, ny * h
    kid, off = delta.kernel_id(name), OFFSETS[layout]
    X = edge_points(Lx, Ly, h, rng)
    nb = len(X)
    F = rng.standard_normal((nb, 2))
    u, v = rng.standard_normal((ny, nx)), rng.standard_normal((ny, nx))
    fx, fy = np.zeros((ny, nx)), np.zeros((ny, nx))
    delta.spread(X, F, fx, fy, h, kid, off)
    U = np.zeros((nb, 2))
    delta.interpolate(u, v, X, U, kid, h, off)
    lhs = np.sum(fx * u + fy * v) * h * h
    assert abs(lhs - np.sum(F * U)) < 1e-12 * max(1, abs(lhs))
    assert abs(fx.sum() * h * h - F[:, 0].sum()) < 1e-12 and abs(fy.sum() * h * h - F[:, 1].sum()) < 1e-12
    for shift in ((Lx, 0.0), (0.0, Ly), (-Lx, -Ly)):
        gx, gy = np.zeros((ny, nx)), np.zeros((ny, nx))
        delta.spread(X + shift, F, gx, gy, h, kid, off)
        np.testing.assert_allclose(gx, fx, atol=1e-9)
        np.testing.assert_allclose(gy, fy, atol=1e-9)
        V = np.zeros((nb, 2))
        delta.interpolate(u, v, X + shift, V, kid, h, off)
        np.testing.assert_allclose(V, U, atol=1e-12)
    # a field periodic on the (ny, nx) grid only: wave numbers 1 in x and 2 in y
    xs, ys = np.arange(nx) * h, np.arange(ny) * h
    w = np.cos(2 * np.pi * xs / Lx)[None, :] * np.sin(4 * np.pi * ys / Ly)[:, None]
    delta.interpolate(w, w, X, U, kid, h, np.zeros((2, 2)))
    exact = np.cos(2 * np.pi * X[:, 0] / Lx) * np.sin(4 * np.pi * X[:, 1] / Ly)
    assert np.abs(U[:, 0] - exact).max() < 0.15


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("height", [0.5, 1.5])
def test_projection_divergence_free_in_a_rectangular_box(layout, height):
    n = 32
    cfg = resolve({"scene": {"type": "taylor_green"}, "grid": {"n": n, "length": 1.0, "height": height,
                                                                "layout": layout},
                   "time": {"dt": 0.001, "t_end": 0.01}})
    scene, sim = prepare(cfg)
    g, fl = scene.model.grid, scene.model.fluid
    assert g.shape == (int(n * height), n) and fl.u.shape == (2,) + g.shape
    rng = np.random.default_rng(0)
    fl.set_velocity(rng.standard_normal(g.shape), rng.standard_normal(g.shape))
    f = g.real_array(2)
    f[...] = rng.standard_normal(f.shape)
    fl.step(0.001, f)
    u, v, h = fl.u[0], fl.u[1], g.h
    if layout == "staggered":
        div = (u - np.roll(u, 1, 1) + v - np.roll(v, 1, 0)) / h
    else:
        div = (np.roll(u, -1, 1) - np.roll(u, 1, 1) + np.roll(v, -1, 0) - np.roll(v, 1, 0)) / (2 * h)
    assert np.abs(div).max() < 1e-9 * np.abs(u).max() / h
    assert np.abs(u).max() > 0.1


class ConstantForce:
    kind, support = "constant", False

    def __init__(self, F):
        self.F0 = np.asarray(F, float)

    def add(self, X, t, F):
        F += self.F0


@pytest.mark.parametrize("layout", LAYOUTS)
def test_net_force_accelerates_the_box_mean_over_the_rectangle_area(layout):
    """mean_mode free: dū/dt = ΣF/(ρ Lx Ly) (1/(nx·ny) in the spectral scale, not 1/n²)."""
    from solver.model import IBModel
    from solver.structure import Structure
    rng = np.random.default_rng(1)
    g = Grid(32, 1.0, layout, height=0.625)
    st = Structure(ds=0.01)
    st.add_group("points", np.c_[0.3 + 0.4 * rng.random(5), 0.2 + 0.2 * rng.random(5)])
    st.finalize()
    F = rng.standard_normal((5, 2)) * 1e-3
    rho = 1.3
    m = IBModel(g, rho, 0.05, st, [ConstantForce(F)])
    m.set_dt(0.002)
    for k in range(10):
        m.step(0.002)
    expect = F.sum(0) * m.t / (rho * 1.0 * 0.625)
    assert np.allclose(m.box_mean_velocity, expect, rtol=1e-11, atol=1e-18)
    assert np.allclose(m.fluid.u.mean(axis=(1, 2)), expect, rtol=1e-10, atol=1e-17)


def test_grid_shapes_and_symbols():
    g = Grid(64, 1.0, "staggered", height=0.625)
    assert (g.nx, g.ny, g.n, g.length, g.length_x) == (64, 40, 64, 1.0, 1.0)
    assert g.length_y == 0.625 and g.shape == (40, 64) and g.spectral_shape == (40, 33)
    assert len(g.x) == 64 and len(g.y) == 40 and g.y[-1] == pytest.approx(0.625 - g.h)
    assert g.ay.shape == (40,) and g.ax.shape == (33,)
    sq = Grid(64, 1.0, "staggered")
    assert sq.ny == 64 and sq.length_y == 1.0 and sq.square
    with pytest.raises(ValueError):
        Grid(64, 1.0, height=0.63)
    assert [m for m in range(1, 30) if not fft_friendly(m)] == [11, 13, 17, 19, 22, 23, 26, 29]
    assert nearest_fft_heights(64, 1.0, 44 / 64) == (42 / 64, 45 / 64)


def racetrack(n=64, **grid):
    return {"scene": {"type": "racetrack"}, "grid": {"n": n, **grid}, "time": {"t_end": 0.05}}


def errors(raw):
    with pytest.raises(ConfigError) as e:
        resolve(raw)
    return e.value.errors


def test_height_not_a_whole_number_of_cells_is_refused():
    errs = errors(racetrack(height=0.63))
    assert len(errs) == 1 and errs[0].startswith("grid.height:"), errs
    assert "0.625 or 0.65625" in errs[0], errs        # the two nearest valid heights (41 cells is prime)


def test_height_with_a_large_prime_factor_is_refused():
    errs = errors(racetrack(height=44 / 64))          # ny = 44 = 4·11
    assert len(errs) == 1 and errs[0].startswith("grid.height:") and "prime factor" in errs[0], errs
    assert "0.65625 or 0.703125" in errs[0], errs
    assert errors({"scene": {"type": "taylor_green"}, "grid": {"n": 32, "height": 13 / 32}})[0].startswith("grid.height")


def test_racetrack_refuses_a_box_that_cuts_it():
    """Structure y extent 2(R_i + d) + pericardium_offset = 0.45, plus 0.1 of clearance: 0.5 is too low."""
    errs = errors(racetrack(height=0.5))
    assert len(errs) == 1 and errs[0].startswith("grid.height:"), errs
    assert ">= 0.55" in errs[0] and "0.5625" in errs[0], errs


def test_racetrack_fitted_box_is_accepted():
    cfg = resolve(racetrack(128, height=0.625))
    assert make_grid(cfg).shape == (80, 128)
    resolve(racetrack(64, height=0.5625))             # the smallest valid height at N = 64


def test_ellipse_must_fit_the_shorter_side():
    errs = errors({"scene": {"type": "ellipse", "a": 0.2, "b": 0.3}, "grid": {"n": 32, "height": 0.5}})
    assert len(errs) == 1 and errs[0].startswith("scene.b:") and "min(grid.length, grid.height)" in errs[0], errs
    resolve({"scene": {"type": "ellipse", "a": 0.2, "b": 0.15}, "grid": {"n": 32, "height": 0.5}})


def test_cli_exit_2_names_grid_height(run_cli):
    p, out = run_cli(racetrack(height=0.5))
    assert p.returncode == 2 and "grid.height" in p.stderr, p.stderr
    assert not out.exists()


def test_racetrack_in_a_fitted_box_runs_and_records_the_periodic_gaps(run_cli):
    """Height 0.625 at N = 64 (ny = 40): a fraction of a beat stays finite; the file records the box height and
    the gaps to the periodic images (y: 0.625 − 0.45 = 0.175), and the fields are (ny, nx)."""
    from solver.scenes.racetrack import build_structure
    raw = {**racetrack(height=0.625), "time": {"t_end": 0.1},
           "output": {"fields": ["u", "omega"], "fields_every": 100}}
    p, out = run_cli(raw)
    assert p.returncode == 0, p.stderr
    with netCDF4.Dataset(out) as ds:
        assert ds.box_height == 0.625 and ds.grid_height == 0.625
        geo = build_structure(resolve(raw))[0]
        x0, x1, y0, y1 = geo.extent()
        assert y1 - y0 == pytest.approx(0.45, abs=1e-12)
        assert ds.periodic_gap_y == pytest.approx(0.175, abs=1e-12)
        assert ds.periodic_gap_x == pytest.approx(1.0 - (x1 - x0), abs=1e-15)
        assert 0.2 <= ds.periodic_gap_x < 0.2 + 0.01 / 64     # 1 − (straight + 2 R_o), the arcs are polygons
        dims = {k: len(d) for k, d in ds.dimensions.items()}
        assert (dims["y"], dims["y_face"], dims["x_face"]) == (40, 40, 64)
        assert ds["velocity_x"].shape[1:] == (40, 64) and ds["vorticity"].shape[1:] == (40, 64)
        assert ds["y"][-1] == pytest.approx(0.625 - 1 / 64)
        u = ds["u_star"][:]
        assert len(u) > 10 and np.all(np.isfinite(u)) and np.abs(u).max() > 0
        assert np.all(np.isfinite(ds["box_mean_velocity"][:]))
        assert 0.5 * (y0 + y1) == pytest.approx(0.3125 - 0.025, abs=1e-12)   # centred at Ly/2 (pericardium below)
