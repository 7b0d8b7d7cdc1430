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


def test_error_is_the_uncertainty_plus_dt():
    """Clean first-order levels: the first-order fit is exact, ε = 5/432 at the finest level, Fs 1.25, no
    scatter; the dt error is added, and a level's statistical error widens it."""
    e = resolved.estimate(NS, first_order(0.1, 5.0, NS), 0.0, dt_error=0.0007)
    assert e["fs"] == 1.25 and e["order"] == pytest.approx(1.0, abs=1e-3)
    assert e["value"] == pytest.approx(0.1 + 5.0 / 432)                      # the finest level
    assert e["resolution_error"] == pytest.approx(1.25 * 5.0 / 432, rel=1e-4)
    assert e["error"] == pytest.approx(1.25 * 5.0 / 432 + 0.0007, rel=1e-4)
    noisy = resolved.estimate(NS, first_order(0.1, 5.0, NS), [0.004, 0.003, 0.002, 0.001], dt_error=0.0007)
    assert noisy["stat_error"] >= 0.001 and noisy["error"] >= e["error"] + 0.001 - 1e-12


def test_two_and_three_levels_take_fs_3_at_the_formal_order():
    three = resolved.estimate(NS[:3], first_order(0.0, 1.0, NS[:3]))
    assert three["fs"] == 3.0 and three["error"] == pytest.approx(3 * (1 / 128 - 1 / 192) / 0.5)
    two = resolved.estimate(NS[:2], [-0.057, -0.021], [0.01, 0.02])
    assert two["fs"] == 3.0 and two["stat_error"] == pytest.approx(math.hypot(0.01, 0.02))
    assert two["error"] == pytest.approx(3 * 0.036 / 0.5 + math.hypot(0.01, 0.02))


def test_a_level_twice_is_refused():
    with pytest.raises(ValueError, match="repeat a grid size"):
        resolved.estimate([128, 256, 256], [0.1, 0.2, 0.3])


def test_offsets_average_into_one_level_and_the_least_periodic_flag_marks_the_point():
    """Two sub-grid offsets per level: the level is their mean, its error carries their spread; one
    unperiodic run at a coarse level marks the point."""
    rows = []
    for n, (a, b) in zip(NS, [(0.05, 0.07), (0.08, 0.09), (0.095, 0.1), (0.10, 0.104)]):
        for off, m in (("[0.0, 0.0]", a), ("[0.5, 0.333333]", b)):
            rows.append({"variant": "base", "D": 0.1, "Wo": 1.0, "stiffness": 1.0, "N": n, "offset": off,
                         "mean_u_star": m, "stat_error_u_star": 0.001,
                         "periodic_tolerance_met": 0.0 if (n, off) == (192, "[0.0, 0.0]") else 1.0})
    t = resolved.table(rows).iloc[0]
    assert t.levels == "128/192/288/432" and t.offsets == "2/2/2/2"
    assert t.mean_u_star == pytest.approx(0.102) and t.level_means.split("/")[0] == "+0.0600"
    sd = float(t.level_offset_sd.split("/")[-1])
    assert sd == pytest.approx(abs(0.104 - 0.10) / math.sqrt(2), abs=1e-4)
    assert float(t.level_stat_errors.split("/")[-1]) > 12.7 * sd / math.sqrt(2)   # t(0.975, 1) = 12.7
    assert t.periodic_tolerance_met == 0.0


def test_a_run_without_a_statistical_error_leaves_its_point_open_and_is_named():
    """One offset run whose beat means do not converge (stat error NaN) makes the level's and the point's error
    unknown, and the table names that run, where the report's open-points sentence reads it."""
    from analysis.verdicts.tier_report import open_points
    rows = []
    for n, m in zip(NS, (0.05, 0.08, 0.095, 0.1)):
        for k, off in enumerate(("[0.0, 0.0]", "[0.5, 0.333333]")):
            rows.append({"variant": "base", "D": 10.0, "Wo": 3.0, "stiffness": 1.0, "N": n, "offset": off,
                         "mean_u_star": m + 0.001 * k, "periodic_tolerance_met": 1.0,
                         "stat_error_u_star": math.nan if (n, k) == (192, 1) else 0.001})
    t = resolved.table(rows)
    assert not np.isfinite(t.error_u_star.iloc[0]) and t.unknown_runs.iloc[0] == "N=192 offset 1"
    assert "1 point(s) open" in open_points(t) and "D=10 Wo=3 s=1 (base): N=192 offset 1" in open_points(t)
    rows[3]["stat_error_u_star"] = 0.001                       # every error known: nothing open
    t = resolved.table(rows)
    assert np.isfinite(t.error_u_star.iloc[0]) and t.unknown_runs.iloc[0] == ""
    assert open_points(t).startswith("No point is open")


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
    ladder = resolve_study({**BASE, "resolved": {**BASE["resolved"], "n": [128, 160, 192, 240], "fine": [], "replicate": []}})
    assert ladder["resolved"]["n"] == [128, 160, 192, 240] and tier.next_rung([192, 240]) == 300
    assert tier.next_rung([192, 240], 0.625) == 320               # 300 gives 187.5 rows: the next whole one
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


def test_the_tier_box_follows_the_study_box_unless_given():
    """resolved.height not given: the base box, whatever it is (a changed base box keeps the default rung the
    default study's own run); given: the tier's own box."""
    for height in (0.625, 0.75, "auto"):
        cfg = resolve_study({**BASE, "base": {**BASE["base"], "grid": {"n": 128, "height": height}}})
        assert cfg["resolved"]["height"] == height and tier.is_default_run(cfg, 128)
    own = resolve_study({**BASE, "resolved": {**BASE["resolved"], "height": 0.75}})
    assert own["resolved"]["height"] == 0.75 and not tier.is_default_run(own, 128)
