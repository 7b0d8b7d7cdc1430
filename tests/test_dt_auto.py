"""dt: auto from the linearised IB operator: the power iteration finds the largest eigenvalue, and `auto`
completes and sits between 0.5 and 0.8 of the largest stable dt on a matrix of membranes and racetracks
(auto ≤ 0.8·largest: 1.25·auto is stable; auto ≥ 0.5·largest: 2·auto blows up), in the square box and (a subset)
in a fitted rectangular box (grid.height)."""
import numpy as np
import pytest

from analysis.verification.stability import attempt, rubber_band
from solver.config import resolve
from solver.dt_estimate import LinearisedIB, largest_eigenvalue
from solver.run import prepare

ellipse = rubber_band


def racetrack(n=64, t_end=0.25, **scene):
    return {"scene": {"type": "racetrack", "D": 100.0, "womersley": 1.0, **scene}, "grid": {"n": n},
            "time": {"t_end": t_end}, "output": {"every": 50}}


CASES = {
    "ellipse-64-staggered": ellipse(64),
    "ellipse-128-staggered": ellipse(128),
    "ellipse-64-collocated": ellipse(64, "collocated"),
    "ellipse-128-collocated": ellipse(128, "collocated"),
    "ellipse-64-spacing-0.25": ellipse(64, spacing=0.25, t_end=1.0),
    "ellipse-64-spacing-1.0-peskin4": {**ellipse(64, spacing=1.0, t_end=1.0), "fluid": {"mu": 0.01, "kernel": "peskin4"}},
    "ellipse-64-viscous": ellipse(64, mu=1.0, t_end=8.0, a=0.29, b=0.31),
    "racetrack-64-Wo1": racetrack(),
    "racetrack-64-Wo30-stiff100": racetrack(womersley=30.0, stiffness=100.0),
    "racetrack-64-Wo0.1-spacing1": racetrack(womersley=0.1, spacing=1.0),
}


# the same structural limit holds for every time scheme (the structure's velocity ½(uⁿ + uⁿ⁺¹) of ab2 and ab3
# is the midpoint's u½ in Stokes flow): the default (ab3) runs the whole matrix, the others two cases of it
for _scheme in ("midpoint", "ab2"):
    CASES[f"ellipse-64-staggered-{_scheme}"] = {**ellipse(64), "time": {"t_end": 1.5, "scheme": _scheme}}
    CASES[f"racetrack-64-Wo30-stiff100-{_scheme}"] = {**racetrack(womersley=30.0, stiffness=100.0),
                                                      "time": {"t_end": 0.25, "scheme": _scheme}}


# the same matrix in a fitted rectangular box (grid.height 0.625 at N = 64: 64 × 40 cells; the structure's periodic
# images 0.175 away in y for the racetrack): a subset (the racetracks, and a smaller band in both layouts that fits
# 0.45 × the shorter side)
def fitted(raw, height=0.625):
    return {**raw, "grid": {**raw["grid"], "height": height}}


for _name in ("racetrack-64-Wo1", "racetrack-64-Wo30-stiff100", "racetrack-64-Wo0.1-spacing1"):
    CASES[f"{_name}-height0.625"] = fitted(CASES[_name])
for _layout in ("staggered", "collocated"):
    CASES[f"ellipse-64-{_layout}-0.25x0.15-height0.625"] = fitted(ellipse(64, _layout, a=0.25, b=0.15))


def with_dt(raw, dt):
    return {**raw, "time": {**raw["time"], "dt": float(dt)}}


@pytest.mark.parametrize("name", sorted(CASES))
def test_auto_between_half_and_0p8_of_largest_stable(name):
    raw = CASES[name]
    auto = attempt(raw)
    assert auto["completed"] == 1, auto["reason"]
    assert attempt(with_dt(raw, 1.25 * auto["dt"]))["completed"] == 1, "auto is below 0.8 of the limit"
    bad = attempt(with_dt(raw, 2.0 * auto["dt"]))
    assert bad["completed"] == 0 and "blow-up" in bad["reason"], "auto is below half of the limit"


def test_ellipse_case_has_the_measured_auto_step():
    """The rubber band that blew up with the old Gershgorin coefficients (auto 5.77e-3, stable at 5e-3):
    auto is now 0.69 of the bisected limit 5.72e-3 at N = 64."""
    r = attempt({**ellipse(64), "time": {"t_end": 0.01}})
    assert r["limit_combined"] == pytest.approx(5.61e-3, rel=0.02)


def test_power_iteration_matches_dense_eigenvalue():
    cfg = resolve({"scene": {"type": "ellipse", "a": 0.1, "b": 0.15, "spacing": 1.0}, "grid": {"n": 32}})
    scene, _ = prepare(cfg)
    m = scene.model
    op = LinearisedIB(m)
    nb = m.structure.nb
    A = np.zeros((2 * nb, 2 * nb))
    E, Y, Z = np.zeros((nb, 2)), np.zeros((nb, 2)), np.zeros((nb, 2))
    for k in range(2 * nb):
        E[...] = 0.0
        E.flat[k] = 1.0
        op.stiffness(E, m.forces, Y)
        A[:, k] = op.mobility(Y, Z).ravel()
    dense = np.max(np.linalg.eigvals(A).real)
    lam, _ = largest_eigenvalue(op, m.forces, np.random.default_rng(1).standard_normal((nb, 2)))
    assert lam == pytest.approx(dense, rel=1e-3)
