"""Delta kernels: moment conditions; spreading and interpolation are adjoint."""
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


def test_interpolation_order():
    """Peskin's kernel interpolates a smooth field at O(h²), the cosine kernel at O(h)."""
    errs = {name: [] for name in delta.KERNELS}
    X = np.array([[0.3137, 0.6221], [0.5503, 0.1189]])
    for n in (32, 64, 128):
        h = 1.0 / n
        x = np.arange(n) * h
        XX, YY = np.meshgrid(x, x)
        u = np.sin(2 * np.pi * XX) * np.cos(2 * np.pi * YY)
        exact = np.sin(2 * np.pi * X[:, 0]) * np.cos(2 * np.pi * X[:, 1])
        for name in delta.KERNELS:
            U = np.zeros((2, 2))
            delta.interpolate(u, u, X, U, delta.kernel_id(name), h, OFFSETS['collocated'])
            errs[name].append(np.abs(U[:, 0] - exact).max())
    p = np.log2(np.array(errs["peskin4"][:-1]) / np.array(errs["peskin4"][1:]))
    assert np.all(p > 1.8), errs
