"""Force models: −∇E by finite differences, zero net force, target law."""
import numpy as np
import pytest

from solver.forces import FORCES, Beams, Springs, Targets


def make(kind, rng, nb=12):
    if kind == "springs":
        return Springs(np.arange(nb), np.roll(np.arange(nb), -1), rng.uniform(1, 3, nb), rng.uniform(0, 0.1, nb))
    if kind == "beams":
        i = np.arange(nb - 2)
        return Beams(i, i + 1, i + 2, rng.uniform(1, 3, nb - 2), curvature=rng.normal(0, 0.01, (nb - 2, 2)))
    return Targets(np.arange(0, nb, 2), rng.uniform(1, 3, nb // 2), rng.uniform(0, 1, (nb // 2, 2)))


def forces_at_random_points(kind, seed):
    """(model, positions, its forces there) for a random configuration of 12 points."""
    rng = np.random.default_rng(seed)
    m = make(kind, rng)
    X = rng.uniform(0, 1, (12, 2))
    F = np.zeros_like(X)
    m.add(X, 0.0, F)
    return m, X, F


@pytest.mark.parametrize("kind", sorted(FORCES))
def test_force_is_minus_energy_gradient(kind):
    m, X, F = forces_at_random_points(kind, 2)
    eps = 1e-6
    G = np.zeros_like(X)
    for k in range(12):
        for d in range(2):
            Xp, Xm = X.copy(), X.copy()
            Xp[k, d] += eps
            Xm[k, d] -= eps
            G[k, d] = -(m.energy(Xp) - m.energy(Xm)) / (2 * eps)
    assert np.allclose(F, G, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("kind", ["springs", "beams"])
def test_internal_forces_sum_to_zero(kind):
    m, X, F = forces_at_random_points(kind, 3)
    assert np.abs(F.sum(axis=0)).max() < 1e-12
    # and zero net torque for springs (central forces)
    if kind == "springs":
        assert abs(np.sum(X[:, 0] * F[:, 1] - X[:, 1] * F[:, 0])) < 1e-12


def test_target_law_and_motion():
    Y = np.array([[0.5, 0.5]])
    t = Targets([0], 4.0, Y, motion=lambda time: Y + np.array([[time, 0.0]]))
    X = np.array([[0.4, 0.7]])
    F = np.zeros_like(X)
    t.add(X, 0.25, F)
    assert np.allclose(F, 4.0 * (np.array([[0.75, 0.5]]) - X))


def test_spring_rest_length():
    s = Springs([0], [1], 2.0, 0.5)
    X = np.array([[0.0, 0.0], [0.5, 0.0]])
    F = np.zeros_like(X)
    s.add(X, 0, F)
    assert np.allclose(F, 0)
    X[1, 0] = 0.7
    F[...] = 0
    s.add(X, 0, F)
    assert np.allclose(F[0], [2.0 * 0.2, 0]) and np.allclose(F[1], [-0.4, 0])


def test_rigid_support_is_conservative_and_takes_the_load():
    """ForceSet with a support: F = −∇E, E = E_springs(X with the support points at Y) + E_targets(X); the
    support points feel their targets only (the springs' pull on them goes into the support)."""
    from solver.forces import ForceSet
    rng = np.random.default_rng(5)
    nb = 12
    springs = Springs(np.arange(nb), np.roll(np.arange(nb), -1), rng.uniform(1, 3, nb), rng.uniform(0, 0.1, nb))
    sup = Targets(np.array([0, 5]), rng.uniform(1, 3, 2), rng.uniform(0, 1, (2, 2)), support=True)
    fs = ForceSet([sup, springs], nb)
    X = rng.uniform(0, 1, (nb, 2))

    def energy(X):
        Xs = X.copy()
        Xs[sup.idx] = sup.Y
        return springs.energy(Xs) + sup.energy(X)
    F = np.zeros_like(X)
    fs.add(X, 0.0, F)
    G = np.zeros_like(X)
    for k in range(X.size):
        e = np.zeros_like(X)
        e.flat[k] = 1e-6
        G.flat[k] = -(energy(X + e) - energy(X - e)) / 2e-6
    assert np.allclose(F, G, atol=1e-6)
    only = np.zeros_like(X)
    Targets(sup.idx, sup.stiffness, sup.Y).add(X, 0.0, only)
    assert np.allclose(F[sup.idx], only[sup.idx])
