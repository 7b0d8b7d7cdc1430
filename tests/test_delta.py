"""Delta kernels: moment conditions; spreading and interpolation are adjoint; each kernel's interpolation order."""
import numpy as np
import pytest

from solver import delta


@pytest.mark.parametrize("name", sorted(delta.KERNELS))
@pytest.mark.parametrize("shift", [0.0, 0.13, 0.5, 0.77])
def test_moment_conditions(name, shift):
    r = np.arange(-3, 4) - shift
    w = delta.phi_numpy(r, name)
    assert abs(w.sum() - 1) < 1e-12
    assert abs(w[::2].sum() - 0.5) < 1e-12 and abs(w[1::2].sum() - 0.5) < 1e-12
    if name == "peskin4":
        assert abs((r * w).sum()) < 1e-12          # first moment: O(h²) interpolation
        assert abs((w**2).sum() - 3 / 8) < 1e-12
    else:
        assert abs((w**2).sum() - 3 / 8) < 0.02    # cosine kernel: Σφ² ≈ 3/8, non-zero first moment


def test_cosine_first_moment_nonzero():
    r = np.arange(-3, 4) - 0.25
    assert abs((r * delta.phi_numpy(r, "cosine")).sum()) > 1e-3


OFFSETS = {"collocated": np.zeros((2, 2)), "staggered": np.array([[0.5, 0.0], [0.0, 0.5]])}


@pytest.mark.parametrize("layout", sorted(OFFSETS))
@pytest.mark.parametrize("name", sorted(delta.KERNELS))
def test_spread_interpolate_adjoint(name, layout):
    rng = np.random.default_rng(1)
    n, h = 32, 1.0 / 32
    kid = delta.kernel_id(name)
    X = rng.uniform(-0.2, 1.2, (50, 2))     # includes points outside [0, 1): periodic wrap
    F = rng.standard_normal((50, 2))
    u, v = rng.standard_normal((n, n)), rng.standard_normal((n, n))
    fx, fy = np.zeros((n, n)), np.zeros((n, n))
    delta.spread(X, F, fx, fy, h, kid, OFFSETS[layout])
    U = np.zeros((50, 2))
    delta.interpolate(u, v, X, U, kid, h, OFFSETS[layout])
    lhs = np.sum(fx * u + fy * v) * h * h
    rhs = np.sum(F * U)
    assert abs(lhs - rhs) < 1e-12 * max(1, abs(lhs))
    assert abs(fx.sum() * h * h - F[:, 0].sum()) < 1e-12   # total force conserved


# interpolation order of each kernel in the registry: a new kernel must state its order here
ORDER = {"cosine": 1, "peskin4": 2}


def test_every_kernel_has_an_expected_order():
    assert set(ORDER) == set(delta.KERNELS)


def interpolation_errors(name, levels, points=64, seed=3):
    """Max error of interpolating u = sin 2πx cos 2πy at `points` random points, per grid N in `levels`. Many
    points, so the max samples every sub-cell position: the cosine kernel's O(h) term h·Σ rφ(r)·∇u depends on the
    position within the cell (its first moment vanishes at 0 and ½ cell, peaks at 0.021), and a few points can
    miss it."""
    X = np.random.default_rng(seed).uniform(0, 1, (points, 2))
    exact = np.sin(2 * np.pi * X[:, 0]) * np.cos(2 * np.pi * X[:, 1])
    errs = []
    for n in levels:
        x = np.arange(n) / n
        u = np.cos(2 * np.pi * x)[:, None] * np.sin(2 * np.pi * x)[None, :]     # u[j, i] = u(x_i, y_j)
        U = np.zeros((points, 2))
        delta.interpolate(u, u, X, U, delta.kernel_id(name), 1.0 / n, OFFSETS["collocated"])
        errs.append(np.abs(U[:, 0] - exact).max())
    return np.array(errs)


@pytest.mark.parametrize("name", sorted(delta.KERNELS))
def test_interpolation_order(name):
    """Peskin's kernel interpolates a smooth field at O(h²), the cosine kernel at O(h) (its first moment is not
    zero). The cosine kernel's O(h²) smoothing term hides its first order on coarse grids (≈ 20 h² against
    ≈ 0.12 h here, equal at N ≈ 170; N = 32, 64, 128 give 1.80, 1.76), so the orders are measured at N = 512,
    1024, 2048 (cosine 1.12, 1.04; peskin4 2.00, 2.02)."""
    errs = interpolation_errors(name, (512, 1024, 2048))
    p = np.log2(errs[:-1] / errs[1:])
    assert np.all(np.abs(p - ORDER[name]) < 0.25), (name, errs, p)
