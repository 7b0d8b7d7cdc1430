"""The least-squares uncertainty of a grid ladder (analysis/verification/uncertainty.py) and its coverage bench
(analysis/verification/coverage.py): the fits recover known sequences, the small-ladder rule by hand, and the
stated error holds the known limit in >= 95 % of draws on a reduced matrix, where the former rule (Celik's GCI
with the levels' statistical errors summed beside it) does not."""
import math

import numpy as np
import pandas as pd
import pytest

from analysis.verification import coverage
from analysis.verification.gci import gci
from analysis.verification.uncertainty import _fit, _weights, estimate

NS = np.array([432.0, 288.0, 192.0, 128.0])            # finest first, ratio 1.5
H = NS[0] / NS


@pytest.mark.parametrize("p", [0.7, 1.0, 1.3, 2.2])
def test_the_free_order_fit_recovers_a_power_law(p):
    phi = 0.1 + 2.0 * H**p
    for weighted in (False, True):
        f = _fit("free", H, phi, weighted, np.zeros(4))
        assert f["order"] == pytest.approx(p, abs=1e-4) and f["phi0"] == pytest.approx(0.1, abs=1e-5)
        assert f["epsilon"] == pytest.approx(2.0, abs=1e-4)            # |phi_fit(h1) - phi0| = 2 h1^p, h1 = 1


def test_fixed_order_fits_and_their_scatter_by_hand():
    phi = 0.1 + H - 0.05 * H**2                                         # exactly the h + h^2 model
    f = _fit("h+h2", H, phi, False, np.zeros(4))
    assert f["phi0"] == pytest.approx(0.1) and f["sigma"] == pytest.approx(0.0, abs=1e-12)
    g = _fit("h", H, phi, False, np.zeros(4))
    A = np.column_stack([np.ones(4), H])
    coef = np.linalg.lstsq(A, phi, rcond=None)[0]
    resid = phi - A @ coef
    assert g["phi0"] == pytest.approx(coef[0])
    assert g["sigma"] == pytest.approx(math.sqrt(np.sum(resid**2) / (4 - 2)))   # Eça & Hoekstra: n - n_par
    nw = _weights(H, True)
    assert nw.sum() == pytest.approx(4.0) and nw[0] / nw[-1] == pytest.approx(H[-1] / H[0])   # ∝ 1/h


def test_noise_propagates_to_the_fitted_limit():
    """The 95 % noise of phi0 from level noise sd: for the h fit, the least-squares formula by hand."""
    sd = np.full(4, 0.01)
    f = _fit("h", H, 0.1 + H, False, sd)
    A = np.column_stack([np.ones(4), H])
    cov = np.linalg.inv(A.T @ A) * 0.01**2
    assert f["phi0_noise95"] == pytest.approx(1.96 * math.sqrt(cov[0, 0]))


def test_two_or_three_levels_take_fs_3_at_the_formal_order_on_the_largest_difference():
    e = estimate([128, 192, 288], [-0.056, -0.021, -0.016], [0.001, 0.002, 0.001])
    # by hand: largest neighbour difference 0.035, ratio 1.5: 3 * 0.035 / 0.5; the noise of all three levels
    assert e["model"] == "formal" and e["fs"] == 3.0
    assert e["error"] == pytest.approx(3 * 0.035 / 0.5 + math.sqrt(0.001**2 + 0.002**2 + 0.001**2))
    assert e["value"] == -0.016
    with pytest.raises(ValueError, match="at least two"):
        estimate([128], [0.1])


def test_a_first_order_ladder_gets_fs_1_25_and_a_band_near_the_gci():
    phi = 0.1 + 0.3 * H
    e = estimate(NS, phi)
    g = gci(NS[::-1], phi[::-1])
    assert e["fs"] == 1.25 and e["order"] == pytest.approx(1.0, abs=1e-3)
    assert e["error"] == pytest.approx(g["band"], rel=1e-3)         # clean first-order data: E&H reduces to the GCI


def test_a_second_order_fit_does_not_narrow_the_band_unless_the_data_reject_first_order():
    """Noisy h^2 data that a first-order fit still explains: the band is at least the h fit's."""
    rng = np.random.default_rng(3)
    phi = H**2 / abs(H[1]**2 - H[0]**2) + rng.normal(0, 1.0, 4)
    e = estimate(NS, phi, 1.96 * 1.0)
    first = min((_fit("h", H, phi, w, np.full(4, 1.0)) for w in (False, True)), key=lambda f: f["sigma"])
    assert e["epsilon"] >= first["epsilon"] - 1e-12


REDUCED = {"shapes": ("p=0.5", "p=1", "p=2", "turn inside", "apparent 3"), "noises": (0.0, 0.3, 1.0),
           "levels": (4,), "ratios": (1.25, 1.5)}


@pytest.mark.slow
def test_coverage_on_the_reduced_matrix():
    """Four levels: every shape, noise and ratio holds the limit in >= 95 % of draws, also at the tier's own
    noise (10x the finest true difference); three levels: every monotone shape does."""
    df = pd.concat([coverage.bench(draws=150, seed=7, **REDUCED),
                    coverage.bench(("p=1", "turn inside", "apparent 3"), (10.0,), (4,), (1.5,), 150, 7),
                    coverage.bench(("p=0.5", "p=1", "apparent 3"), (0.0, 0.3, 1.0), (3,), (1.5,), 150, 7)])
    low = df[df.coverage < coverage.GOAL]
    assert not len(low), low.to_string()


def test_three_levels_cannot_see_a_turn_inside_the_ladder():
    """The limit of any three-level rule (why the tier needs four levels): a ladder turning between its levels
    at ratio 1.25 looks converged, and the error misses the limit (measured coverage 0 without noise)."""
    ns, phi = coverage.truth("turn inside", 3, 1.25)
    e = estimate(ns, phi)
    assert abs(phi[0]) > e["error"]
    ns4, phi4 = coverage.truth("turn inside", 4, 1.25)
    assert abs(phi4[0]) <= estimate(ns4, phi4)["error"]            # one more level sees it


def old_rule(ns, obs, stat):
    """The former tier's error: Celik's GCI band + the statistical errors of the levels it used."""
    g = gci(ns, obs)
    return g["band"] + stat * g["levels_used"]


def test_the_bench_rejects_the_former_rule():
    """The same cells through the former rule: the apparent-order-3 ladder at three levels and noisy
    first-order ladders fall below 95 %, so the bench can tell a procedure that does not cover."""
    rng = np.random.default_rng(7)
    ns, phi = coverage.truth("apparent 3", 3, 1.5)
    assert abs(phi[0]) > old_rule(ns[::-1], phi[::-1], 0.0)               # noise-free: never covers
    ns, phi = coverage.truth("p=1", 4, 1.5)
    hits = []
    for _ in range(400):
        obs = phi + rng.normal(0, 0.1, 4)                  # noise 10 % of the finest difference
        hits.append(abs(obs[0]) <= old_rule(ns[::-1], obs[::-1], 1.96 * 0.1))
    assert np.mean(hits) < 0.9                             # measured 0.82
