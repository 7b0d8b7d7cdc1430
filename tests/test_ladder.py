"""The ladder choice (analysis/study/ladder.py): the tier's cost of a ladder is the cost model summed over the
tier's own runs, the synthetic points hold their limit, and the rule picks a ladder only when it has four levels,
fits the budget and covers; the borrowed-sd alternative widens the error."""
import numpy as np
import pytest
import yaml

from analysis.study import cost, ladder, tier_runs
from analysis.study.plan import resolve_study


@pytest.fixture(scope="module")
def study():
    with open("config/config.yaml") as fh:
        return resolve_study(yaml.safe_load(fh))


def test_tier_cost_is_the_cost_model_over_the_tiers_own_runs(study):
    """Two levels, one offset at N = 128 (the default study's own file, not counted) and two at 160."""
    got = ladder.tier_core_hours(study, (128, 160), (1, 2))
    pts = tier_runs.points(study["resolved"])
    cfg = {**study, "resolved": {**study["resolved"], "n": [128, 160], "offsets": [1, 2], "fine": []}}
    want = sum(cost.estimate_seconds(tier_runs.config(cfg, p, 160, offset=i)) for p in pts for i in (0, 1)) / 3600
    assert got == pytest.approx(want) and got > 0
    assert ladder.tier_core_hours(study, (128, 160), (2, 2)) > got       # an offset at 128 is a run of its own


def test_the_rule_needs_four_levels_the_budget_and_coverage(study):
    """The 3-level ladder is the narrowest, the 432 ladder and the 168 ladder with 4/2/1/1 offsets over budget at the
    measured biases: none is chosen; the chosen one's synthetic points hold their limit in >= 0.95 of draws in every
    scenario."""
    cands = [((128, 192, 288), (1, 1, 1)), ((128, 192, 288, 432), (1, 1, 1, 1)),
             ((128, 168, 216, 288), (4, 2, 1, 1)), ((128, 168, 216, 288), (1, 1, 1, 1))]
    df = ladder.table(study, draws=40, candidates=cands, rest_core_h=0.8)
    assert df.loc[0, "worst median U"] < df.loc[3, "worst median U"]
    assert df.loc[1, "wall h"] > ladder.BUDGET_H and df.loc[2, "wall h"] > ladder.BUDGET_H >= df.loc[3, "wall h"]
    assert list(df.chosen) == ["", "", "", "yes"] and df.loc[3, "worst coverage"] >= 0.95
    assert ladder.table(study, 40, cands[:1], rest_core_h=0.8).chosen.tolist() == [""]   # nothing eligible


def test_a_borrowed_sd_widens_a_one_offset_level():
    """A level of one offset borrows its coarser neighbour's offset sd (t with 3 dof): a wider error than its own
    run's statistical error alone, the rule the bench rejected."""
    groups = [(128, np.array([0.0, 0.02, -0.02, 0.01]), np.full(4, 0.001)), (192, np.array([0.05]), np.full(1, 0.001))]
    own, borrowed = ladder.RULES["own"](groups), ladder.RULES["borrowed"](groups)
    assert own[1]["error"] == pytest.approx(0.001)
    sd = float(np.std(groups[0][1], ddof=1))
    assert borrowed[1]["error"] == pytest.approx(np.hypot(3.182446 * sd, 0.001), rel=1e-5)
    assert borrowed[0]["error"] == own[0]["error"]


def test_the_wall_takes_the_bias_measured_at_each_size(study, monkeypatch):
    """bias(N) is the measured ratio at a measured size, linear between sizes, the nearest one's outside; the wall
    prices each size's runs at its own bias: a change of the N = 288 bias moves the wall by its runs' share only."""
    b = ladder.BIAS_BY_N
    assert ladder.bias(168) == b[168] and ladder.bias(64) == b[128] and ladder.bias(432) == b[288]
    assert ladder.bias(192) == pytest.approx(b[168] + (b[216] - b[168]) * 24 / 48)
    ns, ks = (128, 168, 216, 288), (2, 1, 1, 1)
    hours = ladder.tier_core_hours(study, ns, ks, per_size=True)
    assert sum(hours.values()) == pytest.approx(ladder.tier_core_hours(study, ns, ks))
    wall = ladder.wall_hours(study, ns, ks, 0.8)
    assert wall == pytest.approx((sum(ladder.bias(n) * h for n, h in hours.items()) + ladder.BIAS_OTHER * 0.8) / 2)
    monkeypatch.setitem(ladder.BIAS_BY_N, 288, b[288] + 1.0)
    assert ladder.wall_hours(study, ns, ks, 0.8) - wall == pytest.approx(hours[288] / 2)
