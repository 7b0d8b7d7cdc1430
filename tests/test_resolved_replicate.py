"""The resolved tier's second realisation at the finest level: folded into the point's row, its spread added to
the error, a disagreement beyond the statistical errors marked reproducible = 0, which keeps a claim open."""
import math

import pytest

from analysis.verdicts import claims

from analysis.tier import estimate as resolved


def run(D, Wo, N, u, stat=0.004):
    return {"D": D, "Wo": Wo, "stiffness": 1.0, "N": N, "mean_u_star": u, "stat_error_u_star": stat,
            "periodic_tolerance_met": 1.0, "hf_power_fraction": 0.1, "forward_peaks": 1, "backward_peaks": 1,
            "backflow_fraction": 0.1, "variant": "base"}


LEVELS = {128: 0.100, 256: 0.096, 512: 0.094}          # D = 100, Wo = 3: a settled top (synthetic)
OTHERS = {0.1: -0.006, 1.0: -0.044, 10.0: -0.044}


def tier(rep_u=None, Wo=3.0):
    rows = [run(100.0, Wo, n, u) for n, u in LEVELS.items()]
    rows += [run(D, Wo, n, u + 0.01 * (128 / n)) for D, u in OTHERS.items() for n in (128, 256)]
    reps = [run(100.0, Wo, 512, rep_u)] if rep_u is not None else []
    return resolved.table(rows, reps).set_index("D")


def test_one_realisation_leaves_the_point_unchanged():
    t = tier()
    r = t.loc[100.0]
    assert r.reproducible == -1 and r.spread_u_star == 0.0
    # by hand: three levels, so Fs = 3 at the formal order 1 on the largest neighbour difference 0.004 at ratio
    # 2: 3·0.004/(2 − 1), plus the three levels' statistical errors in quadrature √3·0.004
    assert r.mean_u_star == pytest.approx(0.094)
    assert r.error_u_star == pytest.approx(3 * 0.004 / (2 - 1) + math.sqrt(3) * 0.004)


def test_agreeing_realisations_widen_the_error_by_their_spread():
    base, t = tier(), tier(rep_u=0.097)
    r = t.loc[100.0]
    assert r.reproducible == 1 and r.replicate_mean_u_star == pytest.approx(0.097)
    assert r.spread_u_star == pytest.approx(0.003)
    assert r.error_u_star == pytest.approx(base.loc[100.0].error_u_star + 0.003)
    assert r.mean_u_star == pytest.approx(base.loc[100.0].mean_u_star)     # the value stays the first's


def test_disagreeing_realisations_are_marked_and_keep_the_claim_open():
    """+0.094 against +0.079 (± 0.004 each): beyond the summed statistical errors -> not reproducible."""
    agree, differ = tier(rep_u=0.097), tier(rep_u=0.0794)
    assert differ.loc[100.0].reproducible == 0
    v_agree = claims.evaluate(agree.reset_index()).set_index("claim").verdict
    v_differ = claims.evaluate(differ.reset_index()).set_index("claim").verdict
    assert v_agree["a-signed"] == "supported"
    assert v_differ["a-signed"] == "unresolved"


def test_a_replicate_at_another_level_is_not_used():
    rows = [run(100.0, 3.0, n, u) for n, u in LEVELS.items()]
    t = resolved.table(rows, [run(100.0, 3.0, 256, 0.0)]).iloc[0]
    assert t.reproducible == -1
