"""The resolved tier: the per-point rule (each branch on synthetic sequences), its config refusals, the verdict
comparison between tiers, and the cost model's cells and beats."""
import math

import numpy as np
import pandas as pd
import pytest

from analysis.study import cost

from analysis.tier import estimate as resolved
from analysis.study import tier_runs as tier
from analysis.study.grid import run_config
from analysis.study.plan import resolve_study
from analysis.verdicts import tiers
from solver.config import resolve
from solver.config import ConfigError

NS = [128, 192, 288, 432]


def first_order(limit, c, ns):
    return [limit + c / n for n in ns]


def test_error_is_gci_band_plus_dt_plus_the_used_levels_statistical_errors():
    stat = [0.004, 0.003, 0.002, 0.001]
    e = resolved.estimate(NS, first_order(0.1, 5.0, NS), stat, dt_error=0.0007)
    assert e["branch"] == resolved.GCI_VALIDATED and e["order"] == pytest.approx(1.0, abs=1e-9)
    assert e["value"] == pytest.approx(0.1 + 5.0 / 432)                      # the finest level
    assert e["resolution_error"] == pytest.approx(1.25 * (5.0 / 288 - 5.0 / 432) / 0.5)
    assert e["stat_error"] == pytest.approx(0.003 + 0.002 + 0.001)          # the three levels the band used
    assert e["error"] == pytest.approx(e["resolution_error"] + 0.0007 + 0.006)


def test_branches_three_levels_two_levels_and_a_rejected_fourth():
    assert resolved.estimate(NS[:3], first_order(0.0, 1.0, NS[:3]))["branch"] == resolved.GCI_THREE
    two = resolved.estimate(NS[:2], [-0.057, -0.021], [0.01, 0.02])
    assert two["branch"] == resolved.GCI_OTHER and two["stat_error"] == pytest.approx(0.03)
    assert two["error"] == pytest.approx(3 * 0.036 / 0.5 + 0.03)
    rejected = resolved.estimate(NS, [0.0, 0.033, 0.043, 0.0511])
    assert rejected["branch"] == resolved.GCI_OTHER and rejected["validated"] is False


def test_ladder_must_be_geometric():
    with pytest.raises(ValueError, match="geometric"):
        resolved.estimate([128, 256, 384], [0.1, 0.2, 0.3])


BASE = {"base": {"scene": {"type": "racetrack", "beats": {"min": 4}}, "grid": {"n": 128, "height": 0.625},
                 "time": {"t_end": 21.0}},
        "resolved": {"stiffness_points": [{"D": D, "stiffness": s, "variant": v} for v in ("base", "fixed_occlusion")
                                          for D in (0.1, 1.0) for s in (2.0, 4.0)],
                     "square_check": [{"D": 100.0, "Wo": 10.0}]},
        "sweeps": {"wo": {"D": [0.1, 100.0], "Wo": [1.0, 3.0, 10.0], "stiffness": [1.0]},
                   "fixed_occlusion": {"D": [0.1, 1.0], "Wo": [1.0], "stiffness": [2.0, 4.0],
                                       "set": {"scene.muscle.stiffness_exponent": 1.0}}}}


def errors(resolved_cfg):
    with pytest.raises(ConfigError) as e:
        resolve_study({**BASE, "resolved": {**BASE["resolved"], **resolved_cfg}})
    return "\n".join(e.value.errors)


def test_bad_tier_configs_are_refused_naming_the_key():
    assert "resolved.n: needs at least two grid sizes" in errors({"n": [128]})
    assert "resolved.n: must be strictly increasing" in errors({"n": [256, 128]})
    assert "resolved.n: must be a geometric ladder" in errors({"n": [64, 128, 192]})
    msg = errors({"height": 0.5})                                       # 0.45 of structure + 0.1 clearance
    assert "resolved (n 128, height 0.5)" in msg and "grid.height" in msg


@pytest.mark.parametrize("cfg,msg", [
    ({"Wo": [10.0]}, "resolved.Wo: must be a list, each item a number in (0, 3.0]"),       # the verdicts read Wo <= 3
    ({"square_check": [{"D": 5.0, "Wo": 1.0}]}, "resolved.square_check[0]: D=5, Wo=1 is not a base point"),
    ({"fine": [{"D": 0.1, "Wo": 0.5}]}, "resolved.fine[0]: D=0.1, Wo=0.5 is not a point of the tier"),
    ({"replicate": [{"D": 1.0, "Wo": 1.0}]}, "resolved.replicate[0]: D=1, Wo=1 is not a `fine` point"),
    ({"stiffness_points": [{"D": 0.1, "stiffness": 2.0, "variant": "stiff"}]},
     "resolved.stiffness_points[0].variant: 'stiff' is not a sweep variant"),
    ({"n": [128.5, 257]}, "resolved.n: must be a list of whole numbers (grid sizes) (got [128.5, 257]"),
    ({"n": [100, 150]}, "resolved (n 100, height 0.625)"),          # 62.5 rows: not whole
    ({"n": [176, 264]}, "resolved (n 176, height 0.625)"),          # 110 rows: whole, but a factor 11
    ({"finer_t_end": 3.0}, "resolved.finer_t_end: 3 cuts the beat rule short: it must be at least 4"),
    ({"beats": 3.0}, "resolved.beats"),                             # the former fixed-beats key: unknown now
])
def test_tier_configs_the_tier_would_ignore_or_truncate_are_refused(cfg, msg):
    assert msg in errors(cfg)


def test_a_sqrt2_ladder_and_whole_sizes_given_as_floats_are_accepted():
    res = resolve_study({**BASE, "resolved": {**BASE["resolved"], "n": [128.0, 180.0, 256.0], "height": "auto",
                                              "fine": [], "replicate": []}})["resolved"]
    assert tier.levels(res)[("base", 0.1, 0.3, 1.0)] == [128, 180, 256]
    with pytest.raises(ConfigError, match=r"convergence\.n: must be a list of whole numbers"):
        resolve_study({**BASE, "convergence": {"n": [64, 96.5]}})


def test_levels_the_fine_points_get_one_rung_more_and_the_stiffness_points_join():
    res = resolve_study(BASE)["resolved"]
    lv = tier.levels(res)
    assert lv[("base", 0.1, 0.3, 1.0)] == [128, 192, 288] and lv[("base", 0.1, 1.0, 1.0)] == [128, 192, 288, 432]
    assert lv[("fixed_occlusion", 0.1, 1.0, 2.0)] == [128, 192, 288]
    assert lv[("base", 0.1, 1.0, 4.0)] == [128, 192, 288]                   # a stiffness point is not `fine`
    assert len(lv) == len(res["D"]) * len(res["Wo"]) + len(res["stiffness_points"])
    assert set(tier.replicates(res)) == {("base", 100.0, 1.0, 1.0), ("base", 100.0, 3.0, 1.0)}
    assert len(tier.replicates(res, "fine")) == 4


def test_the_default_rung_is_the_default_studys_run_and_the_finer_rungs_keep_its_beat_rule():
    cfg = resolve_study(BASE)
    point = ("base", 100.0, 3.0, 1.0)
    assert tier.path(cfg, point, 128) == "results/runs/D~100.0_Wo~3.0_stiffness~1.0.nc"
    assert tier.path(cfg, ("fixed_occlusion", 0.1, 1.0, 2.0), 128) == \
        "results/runs/fixed_occlusion/D~0.1_Wo~1.0_stiffness~2.0.nc"
    assert tier.config(cfg, point, 128) == run_config(cfg, 100.0, 3.0, 1.0)        # the same run, the same file
    fine = resolve(tier.config(cfg, point, 288))
    own = resolve(run_config(cfg, 100.0, 3.0, 1.0))
    assert fine["scene"]["beats"] == own["scene"]["beats"]                          # the study's beat rule
    assert fine["time"]["t_end"] == cfg["resolved"]["finer_t_end"] < own["time"]["t_end"]
    assert (fine["grid"]["n"], fine["grid"]["height"]) == (288, 0.625)
    assert tier.path(cfg, point, 288) == "results/resolved/runs/base/D~100.0_Wo~3.0_stiffness~1.0_n~288.nc"
    other = resolve_study({**BASE, "resolved": {**BASE["resolved"], "height": "auto"}})   # another box: own runs
    assert tier.path(other, point, 128).startswith("results/resolved/runs/")
    rep = resolve(tier.config(cfg, point, 432, replicate=True))
    assert rep["scene"]["perturbation"]["amplitude"] > 0
    sq = resolve(tier.square_config(cfg, 100.0, 10.0))
    assert sq["grid"]["height"] == "auto" and sq["scene"]["beats"] == resolve(run_config(cfg, 100.0, 10.0, 1.0))["scene"]["beats"]


def test_claim_verdicts_change_when_the_resolved_values_separate():
    rows = lambda vals, err: pd.DataFrame([{"D": D, "Wo": 1.0, "stiffness": 1.0, "N": 128, "mean_u_star": v,
                                            "error_u_star": err, "variant": "base"} for D, v in vals.items()])
    default = rows({0.1: -0.05, 100.0: 0.13}, 0.07)      # |U*(0.1)| vs 0.25 |U*(100)|: within errors
    tier = rows({0.1: 0.005, 100.0: 0.12}, 0.005)         # decided: little flow at D = 0.1
    v = tiers.verdicts(default, tier)
    b = v.set_index("claim").loc["b"]
    assert b["default Wo <= 3"] == "unresolved" and b["resolved Wo <= 3"] == "supported" and b.changed
    assert "b (unresolved -> supported" in tiers.changed_sentence(v)


def test_cost_scales_with_cells_and_expected_beats():
    toy = {128: 4.0, 256: 32.0}
    fitted = {"grid": {"n": 256, "height": 0.625}, "time": {"t_end": 3.0},
              "scene": {"beats": {"min": 3}}}
    assert cost.cells(fitted) == (256, 160)
    assert cost.beat_seconds(fitted, toy) == pytest.approx(32.0 * 160 / 256)
    assert cost.estimate_seconds(fitted, toy) - 60 in (0, 1)                 # whole seconds, rounded up
    periodic = {"grid": {"n": 128}, "time": {"t_end": 21.0}, "scene": {"beats": {"min": 4}}}
    assert cost.expected_beats(periodic) == pytest.approx(4 + cost.EXTRA_BEATS)
    batch = {"grid": {"n": 128}, "time": {"t_end": 21.0}, "scene": {"beats": {"min": 21, "statistics": "batch"}}}
    assert cost.estimate_seconds(batch, toy) - 84 in (0, 1)
    assert cost.memory_mb(fitted) > cost.memory_mb({"grid": {"n": 128}})


def test_a_regime_split_leaves_the_other_regimes_figures_out_of_a_claim():
    rows = [{"D": D, "Wo": Wo, "stiffness": 1.0, "N": 128, "mean_u_star": 0.1, "error_u_star": 0.01,
             "backflow_fraction": 0.3, "variant": "base"} for D in (10.0, 100.0) for Wo in (0.1, 1.0, 10.0)]
    df = pd.DataFrame(rows)
    from analysis.verdicts import claims
    g = lambda t: claims.evaluate(t).set_index("claim").loc["g-remains"]
    assert g(df).verdict == "supported"
    low = g(df[df.Wo <= 3])
    assert low.verdict == "supported" and "Wo=10" not in low.deciding           # out of the regime: left out
    assert g(df[df.Wo != 0.1].assign()).verdict == "supported"                  # 0.1 below the span: left out
    assert g(df[(df.Wo != 1.0) & ~((df.Wo == 10.0) & (df.D == 100.0))]).verdict == "unresolved"   # inside: open
