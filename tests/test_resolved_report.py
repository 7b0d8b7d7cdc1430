"""The resolved tier's report section (analysis/verdicts/tier_report.py): the points an open claim hinges on, the runs
that would decide it and their cost from the tier's own run configs, the Wo >= 10 estimate, the fitted-box check
and the cost table."""
import math

import numpy as np
import pandas as pd
import pytest

from analysis.study import cost

from analysis.tier import estimate as resolved

from analysis.verdicts import tiers
from analysis.verdicts import tier_report as rr

from analysis.study import tier_runs as tier
from analysis.study.plan import resolve_study

BASE = {"base": {"scene": {"type": "racetrack"}, "grid": {"n": 64}},
        "sweeps": {"s": {"D": [0.1], "Wo": [1.0], "stiffness": [1.0]}},
        "resolved": {"D": [0.1, 10.0, 100.0], "Wo": [0.8, 3.0], "fine": [], "replicate": [], "square_check": [], "height": 0.625,
                     "stiffness_points": []}}


def tier_rows(means, err, levels="128/256"):
    return pd.DataFrame([{"D": D, "Wo": Wo, "stiffness": 1.0, "N": 256, "mean_u_star": m, "error_u_star": err,
                          "variant": "base", "levels": levels} for (D, Wo), m in means.items()])


# Wo = 0.8: D = 100 leads every D by far (decided); Wo = 3: D = 100 and D = 10 within errors (open), and
# |U*(0.1)| against 0.25 |U*(100)| within errors there (decided at Wo = 0.8); the Wo = 0.8 peak against Wo = 3
# within errors.
TIER = tier_rows({(0.1, 0.8): 0.0, (10.0, 0.8): 0.0, (100.0, 0.8): 0.2,
                  (0.1, 3.0): 0.04, (10.0, 3.0): 0.18, (100.0, 3.0): 0.19}, 0.01)
DEFAULT = TIER.assign(N=128, error_u_star=1.0)


def verdicts():
    return tiers.verdicts(DEFAULT, TIER)


def test_points_are_the_ones_left_within_errors():
    """From the comparisons claims.evaluate returns, not from its sentences."""
    v = verdicts()
    b = lambda D, Wo: ("base", D, Wo, 1.0)
    assert rr._points(v, "a-signed") == [b(10.0, 3.0), b(100.0, 3.0)]       # Wo = 0.8 is decided: left out
    assert rr._points(v, "b") == [b(0.1, 3.0), b(100.0, 3.0)]
    assert rr._points(v, "c-signed") == [b(100.0, 0.8), b(100.0, 3.0)]     # the peak and the open Wo
    assert tiers.covers(v.set_index("claim").loc["a-signed", "resolved_comparisons"])
    assert not v.set_index("claim").loc["e", "covered"]                    # no hf column: read no run


def hours(study, runs):
    return sum(cost.estimate_seconds(tier.config(study, ("base", D, Wo, 1.0), n)) for D, Wo, n in runs) / 3600


def test_deciding_runs_are_the_next_rung_priced_with_the_tiers_run_config():
    study = resolve_study(BASE)
    dec = rr.deciding_runs(verdicts(), TIER, study).set_index("claim")
    assert "a-signed" in dec.index and "c-signed" in dec.index
    a = dec.loc["a-signed"]
    assert a["runs that would decide it"].startswith("D=10 Wo=3 at N=512") and "D=100 Wo=3 at N=512" in \
        a["runs that would decide it"]
    # by hand: N = 512 in the fitted box (320 cells in y), the expected beats of the beat rule within finer_t_end
    raw = tier.config(study, ("base", 100.0, 3.0, 1.0), 512)
    assert raw["time"]["t_end"] == study["resolved"]["finer_t_end"] and raw["grid"]["height"] == 0.625
    per_run = math.ceil(cost.expected_beats(raw) * cost.SECONDS_PER_BEAT[512] * 320 / 512)
    assert a["estimated core-hours"] == round(2 * per_run / 3600, 1)
    assert a["estimated core-hours"] == round(hours(study, [(10.0, 3.0, 512), (100.0, 3.0, 512)]), 1)
    # the study's own base keys reach the estimate (a hand-built config would miss them): half the step, twice the cost
    slow = resolve_study({**BASE, "base": {**BASE["base"], "time": {"dt_scale": 0.5}}})
    assert rr.deciding_runs(verdicts(), TIER, slow).set_index("claim").loc["a-signed", "estimated core-hours"] == \
        round(2 * hours(study, [(10.0, 3.0, 512), (100.0, 3.0, 512)]), 1)
    # a ladder of ratio 1.5: the next rung is ×1.5, not ×2
    dec15 = rr.deciding_runs(verdicts(), TIER.assign(levels="128/192"), study).set_index("claim")
    assert "D=100 Wo=3 at N=288" in dec15.loc["a-signed", "runs that would decide it"]


def test_nothing_to_decide_when_every_claim_is_decided_or_not_covered():
    decided = tier_rows({(0.1, 0.8): 0.0, (10.0, 0.8): 0.0, (100.0, 0.8): 0.2}, 0.001)
    v = tiers.verdicts(decided.assign(error_u_star=1.0), decided)
    assert rr.deciding_runs(v, decided, resolve_study(BASE)).empty


def default_wo10(ci=0.2, cells=1.0):
    return pd.DataFrame([{"D": D, "Wo": 10.0, "stiffness": 1.0, "N": 128, "variant": "base", "ci95_u_star": ci,
                          "stokes_layer_cells": cells, "beats_in_mean": 20.0} for D in (0.1, 100.0)])


def test_wo10_needs_three_stokes_cells_and_the_beats_for_the_half_width():
    study = resolve_study(BASE)
    text = "\n".join(rr.wo10(default_wo10(), study))
    # 1 cell at N = 128: 3 cells need N = 512; half-width 0.2 over 20 beats -> 0.05 needs 20 × 16 = 320 beats
    assert "3 cells need N = 512" in text and "needs about 320 beats" in text
    per_run = math.ceil(321 * cost.SECONDS_PER_BEAT[512] * 320 / 512)           # + 1 transient beat, fitted box
    assert f"≈ {2 * per_run / 3600:,.0f} core-hours" in text and "grid.height 0.625" in text
    slow = resolve_study({**BASE, "base": {**BASE["base"], "time": {"dt_scale": 0.5}}})
    assert f"≈ {4 * per_run / 3600:,.0f} core-hours" in "\n".join(rr.wo10(default_wo10(), slow))   # base keys count
    assert "no estimate" in "\n".join(rr.wo10(default_wo10(ci=np.nan), study))
    assert rr.wo10(default_wo10().assign(Wo=3.0), study) == []                 # no Wo >= 10 rows


def run(D, Wo, box, m, e=0.001, method="periodic residual"):
    return {"D": D, "Wo": Wo, "N": 128, "box": box, "mean_u_star": m, "stat_error_u_star": e, "stat_method": method}


def test_box_check_tolerance_is_the_two_runs_statistical_errors_at_equal_n():
    square = pd.DataFrame([run(100.0, 1.0, "fitted", 0.131), run(100.0, 1.0, "square", 0.130),
                           run(0.1, 3.0, "fitted", -0.090), run(0.1, 3.0, "square", -0.095),     # 0.005 > 0.002
                           run(100.0, 10.0, "fitted", 0.2, 0.3, "batch_means"),
                           run(100.0, 10.0, "square", -0.2, 0.3, "batch_means")])               # 0.4 <= 0.6
    text = "\n".join(rr.box_check(square))
    rows = [l for l in text.splitlines() if l.startswith("|") and "---" not in l][1:]
    cells = {(float(c[0]), float(c[1])): c for c in ([x.strip() for x in l.strip("|").split("|")] for l in rows)}
    assert cells[(100.0, 1.0)][-1] == "True" and float(cells[(100.0, 1.0)][6]) == pytest.approx(0.002)
    assert cells[(0.1, 3.0)][-1] == "False"                 # a box effect 2.5x the statistical errors is caught
    assert cells[(100.0, 10.0)][-1] == "True" and cells[(100.0, 10.0)][7] == "batch means"
    assert "2 of 3 differences are within those errors" in text
    assert "holds at Wo = 1, 10" in text and "does not hold at Wo = 3" in text
    assert rr.box_check(None) == [] and rr.box_check(square[square.box == "fitted"]) == []


def test_old_gap_is_the_third_beat_against_the_periodic_mean():
    runs = pd.DataFrame([{"variant": "base", "D": 0.1, "Wo": 3.0, "stiffness": 1.0, "N": 128, "mean_u_star": -0.167,
                          "three_beat_mean": -0.141, "beats_used": 6},
                         {"variant": "base", "D": 0.1, "Wo": 3.0, "stiffness": 1.0, "N": 192, "mean_u_star": -0.15,
                          "three_beat_mean": np.nan, "beats_used": 5}])
    g = rr.old_gap(runs)
    assert len(g) == 1 and g.gap.iloc[0] == pytest.approx(0.026)
    assert resolved.third_beat_mean(np.array([0.1, 0.2, 0.3, 0.4])) == 0.3
    assert math.isnan(resolved.third_beat_mean(np.array([0.1, 0.2])))


def test_cost_table_measures_seconds_per_beat_at_the_runs_frequency():
    raw = {"grid": {"n": 128, "height": 0.625}, "time": {"t_end": 3.0}, "scene": {"frequency": 2.0}}
    runs = pd.DataFrame([{"N": 128, "seconds_per_step": 1e-3, "dt": 1e-4, "wall_time_s": 3600.0, "_raw": raw},
                         {"N": 128, "seconds_per_step": 3e-3, "dt": 1e-4, "wall_time_s": 3600.0, "_raw": raw}])
    t = rr.cost_table(runs).iloc[0]
    assert t.runs == 2 and t.measured == pytest.approx(10.0)               # median of 5 and 15 s per beat
    assert t.model == pytest.approx(cost.beat_seconds(raw)) and t.wall_h == pytest.approx(2.0)
    assert t["measured / model"] == pytest.approx(10.0 / cost.beat_seconds(raw))


def test_noise_check_names_the_points_beyond_the_benchs_noise():
    """Level sd / finest difference, as the coverage bench scales noise: 0.0051 / 0.02 = 0.25 is inside, 0.051 /
    0.01 = 5 beyond its largest noise (1), and a point with an unknown error is left out."""
    t = pd.DataFrame([{"variant": "base", "D": 0.1, "Wo": 1.0, "stiffness": 1.0, "level_means": "+0.10/+0.08/+0.06",
                       "level_stat_errors": "0.0100/0.0050/0.0030"},
                      {"variant": "base", "D": 100.0, "Wo": 1.0, "stiffness": 1.0, "level_means": "+0.20/+0.21",
                       "level_stat_errors": "0.1000/0.0020"},
                      {"variant": "base", "D": 10.0, "Wo": 1.0, "stiffness": 1.0, "level_means": "+0.20/+0.21",
                       "level_stat_errors": "nan/0.0020"}])
    text = rr.noise_check(t)[0]
    assert "over 2 points" in text and "1 beyond the bench's range: D=100 Wo=1." in text
    assert "median 2.68" in text and "largest 5.10" in text
