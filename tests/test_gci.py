"""The grid-convergence index (Celik et al. 2008): every branch on synthetic sequences, the validation that a
coarser estimate must pass, and sequences at the default ratio 1.5 that it rejects."""
import math

import numpy as np
import pytest

from analysis.verification.gci import FORMAL_ORDER, FS_OTHER, FS_THREE, gci

NS = [128, 192, 288, 432]          # the default ladder: ratio 1.5


def power(limit, c, p, ns=NS):
    return [limit + c / n**p for n in ns]


@pytest.mark.parametrize("p", [0.6, 1.0, 1.7, 2.9])
def test_power_law_recovers_order_limit_and_is_validated(p):
    m = power(0.1, 5.0 * 128**p / 100, p)                    # finest-level error a few 1e-3
    g = gci(NS, m)
    assert g["order"] == pytest.approx(p, abs=1e-9) and g["extrapolated"] == pytest.approx(0.1, abs=1e-12)
    assert g["fs"] == FS_THREE and g["validated"] is True and g["levels_used"] == 3
    assert g["band"] == pytest.approx(FS_THREE * abs(m[-1] - m[-2]) / (1.5**p - 1), rel=1e-9)
    assert abs(m[-1] - 0.1) < g["band"] < 2 * abs(m[-1] - 0.1)   # the band holds the limit, 1.25x its distance


def test_three_levels_are_never_validated():
    g = gci(NS[:3], power(0.0, 1.0, 1.0, NS[:3]))
    assert g["fs"] == FS_THREE and g["validated"] is None and "not validated" in g["checks"]


def test_two_levels_use_fs_3_at_the_formal_order():
    g = gci([128, 192], [-0.057, -0.021])
    assert g["fs"] == FS_OTHER and math.isnan(g["order"])
    assert g["band"] == pytest.approx(3.0 * 0.036 / (1.5**FORMAL_ORDER - 1))      # 0.216: six times the difference
    assert gci([128, 256], [-0.057, -0.021])["band"] == pytest.approx(3.0 * 0.036)  # ratio 2: three times


def test_oscillatory_levels_get_fs_3():
    g = gci(NS[:3], [0.128, 0.130, 0.116])
    assert g["monotone"] is False and g["fs"] == FS_OTHER
    assert g["band"] == pytest.approx(3.0 * 0.014 / 0.5)


@pytest.mark.parametrize("m", [[1.0, 0.5, 0.5 - 0.5 / 1.5**3.5],          # order 3.5 > 3
                               [0.0, 0.010, 0.0182],                        # order 0.49 < 0.5
                               [0.0, 0.010, 0.022]])                        # growing differences: diverging
def test_implausible_orders_get_fs_3(m):
    g = gci(NS[:3], m)
    assert g["plausible"] is False and g["fs"] == FS_OTHER and math.isnan(g["extrapolated"])


def test_validation_rejects_at_the_default_ratio_a_monotone_plausible_sequence():
    """Coarse three at p = 2.95, finest three at p = 0.52: every level moves the same way, both orders are
    plausible, but the finest level moves further than the coarser three's band allows."""
    m = [0.0, 0.033, 0.043, 0.0511]
    coarse = gci(NS[:3], m[:3])
    assert coarse["fs"] == FS_THREE and 0.5 <= gci(NS[1:], m[1:])["order"] <= 3.0
    g = gci(NS, m)
    assert g["monotone"] and g["plausible"]
    assert g["check_gap"] == pytest.approx(0.0081) and g["check_gap"] > g["check_band"] == pytest.approx(coarse["band"])
    assert g["validated"] is False and g["fs"] == FS_OTHER
    assert g["band"] == pytest.approx(3.0 * 0.0081 / 0.5) and "outside the band" in g["checks"]


def test_the_old_order_1_check_could_not_reject_this_one_can():
    """The former tier check (predict the finest level from the two below at order 1, band 1.25 |b - a|)
    passed this sequence; here the coarse three are in the asymptotic range (monotone, p = 1, Fs 1.25) and the
    finest level falls outside their band, so the band check itself rejects it."""
    ns = [128, 256, 512, 1024]
    m = [0.0, 0.1, 0.15, 0.24]
    old_band, old_pred = 1.25 * abs(m[2] - m[1]), m[2] + (m[2] - m[1])
    assert abs(m[3] - old_pred) <= old_band                           # the old check passes it
    coarse = gci(ns[:3], m[:3])
    assert coarse["fs"] == FS_THREE and coarse["order"] == pytest.approx(1.0)    # the coarse three qualify
    g = gci(ns, m)
    assert g["check_band"] == pytest.approx(1.25 * 0.05 / (2 - 1))   # their band, by hand: 0.0625
    assert g["check_gap"] == pytest.approx(0.09)                     # |φ₄ − φ₃| > the band
    assert g["validated"] is False and "outside the band" in g["checks"] and g["fs"] == FS_OTHER


@pytest.mark.parametrize("ns", [[128, 180, 256], [64, 90, 128, 180, 256]])
def test_sqrt2_ladder_of_whole_sizes_recovers_the_order(ns):
    """Unequal neighbour ratios (1.406, 1.422): Celik's q(p) term gives the exact order back."""
    for p in (1.0, 2.0):
        g = gci(ns, power(0.1, 3.0, p, ns))
        assert g["order"] == pytest.approx(p, abs=1e-9) and g["extrapolated"] == pytest.approx(0.1, abs=1e-12)


def test_not_a_geometric_ladder_is_refused():
    with pytest.raises(ValueError, match="geometric"):
        gci([128, 256, 384], [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="two levels"):
        gci([128], [0.1])


def test_random_monotone_sequences_are_sometimes_rejected():
    """Unlike the old check (0 of 200 000 rejected), a fair share of random monotone four-level sequences
    with plausible orders fails the validation at the default ratio."""
    rng = np.random.default_rng(0)
    tried = rejected = 0
    for _ in range(4000):
        d = np.cumsum(rng.uniform(0.001, 0.05, 3) * np.array([1, rng.uniform(0.2, 0.9), rng.uniform(0.1, 0.8)]))
        m = np.concatenate([[0.0], d])
        if not all(np.diff(np.abs(np.diff(m))) < 0):
            continue
        tried += 1
        rejected += gci(NS, m)["validated"] is False
    assert tried > 500 and 0.05 < rejected / tried < 0.95
