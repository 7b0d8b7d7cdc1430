"""analysis/peers/ciona_study: the attribution arithmetic on runs with known beat means, the settled-state
verdict, the deep-occlusion front on a wall pushed without contracting, and the refusals of --run."""
import math

import numpy as np
import pytest

from analysis.peers import ciona_study as st
from analysis.peers.ciona_measures import GAP_DEEP, GAP_FRONT, front, gaps, passive_neck
from analysis.peers.ciona_read import BadInput


def run(means, **extra):
    return {"mean_u_star_beat": list(means), "beats": len(means), **extra}


def test_attribution_adds_the_single_changes_and_takes_the_residual_against_the_c():
    """C beats 1.0, 0.5, 0.2, 0.1; mirror 0.9, 0.4, 0.15, 0.05 (the C's 8 beats against the variants' 4: the
    last common beat is 4). Two variants change the mirror by +0.04 and +0.02 at beat 2; `all` lands at 0.49,
    a residual of -0.01 = 2 % of the C's beat 2."""
    runs = {"C": run([1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.0]), "mirror": run([0.9, 0.4, 0.15, 0.05]),
            "integrator": run([0.92, 0.44, 0.17, 0.06]), "rest_length": run([0.9, 0.42, 0.16, 0.07]),
            "all": run([0.95, 0.49, 0.19, 0.09])}
    rows, last, s = st.attribution(runs)
    assert last == 4 and [r["run"] for r in rows] == ["C", "mirror", "integrator", "rest_length", "all"]
    by = {r["run"]: r for r in rows}
    assert by["integrator"]["change2"] == pytest.approx(0.04) and by["rest_length"]["change_last"] == pytest.approx(0.02)
    assert math.isnan(by["C"]["change2"]) and math.isnan(by["mirror"]["change_last"])
    assert s["sum2"] == pytest.approx(0.06) and s["sum_last"] == pytest.approx(0.03)
    assert s["gap2"] == pytest.approx(0.1) and s["gaplast"] == pytest.approx(0.05)
    assert s["residual2"] == pytest.approx(-0.01) and s["residual2_share"] == pytest.approx(0.02)
    assert s["residuallast"] == pytest.approx(-0.01) and s["residuallast_share"] == pytest.approx(0.1)


def test_settled_states_agree_only_within_their_beat_to_beat_changes():
    c, m = run([1.0, 0.30, 0.10]), run([1.0, 0.32, 0.13])
    md = st.markdown({100.0: {"C": c, "mirror": m}}, 128)
    assert "+0.100 ± 0.200 and +0.130 ± 0.190" in md and "the same state within their changes" in md
    c2 = run([1.0, 0.101, 0.100])                       # settled tightly, 0.03 away from the mirror
    m2 = run([1.0, 0.131, 0.130])
    md = st.markdown({100.0: {"C": c2, "mirror": m2}}, 128)
    assert "not the same state" in md


def test_the_deep_front_tells_a_contraction_from_a_pushed_wall():
    """Stations 0 … 1 of a straight, 40 frames of a beat. A contraction runs at 1 straight per beat to 0.5 and
    closes each station to 0.3 d; ahead of it the flow pushes the wall in to 0.8 d everywhere it has not reached.
    The 0.9 d front counts the pushed wall and reaches the end; the deep front stops where the muscle did."""
    t = np.arange(40) / 40
    s = np.linspace(0, 1, 21)
    d = 1.0
    gap = np.full((40, 21), d)
    excited = (s[None, :] <= t[:, None]) & (s[None, :] <= 0.5)
    gap[excited] = 0.3 * d
    pushed = (~excited) & (t[:, None] > 0.3)
    gap[pushed] = 0.8 * d
    outer = np.stack([np.broadcast_to(s, gap.shape), gap], -1)
    inner = np.stack([np.broadcast_to(s, gap.shape), np.zeros_like(gap)], -1)
    g = gaps(outer, inner)
    shallow, deep = front(t, s, g < GAP_FRONT * d), front(t, s, g < GAP_DEEP * d)
    assert shallow["reach"] == pytest.approx(1.0)
    assert deep["reach"] == pytest.approx(0.5) and deep["speed"] == pytest.approx(1.0, rel=0.1)
    pushed_length = st.passive_reach({"front_gap_reach": shallow["reach"], "front_deep_reach": deep["reach"]})
    assert pushed_length == pytest.approx(0.5)                   # the half of the straight only the flow closed


@pytest.mark.parametrize("text,needle", [("100C=x", "expected D:LABEL=PATH"), ("abc:C=x", "expected D:LABEL=PATH"),
                                         ("100:nonsense=x", "label 'nonsense' is not one of")])
def test_bad_run_entries_are_refused_naming_them(text, needle):
    with pytest.raises(BadInput, match=needle):
        st.parse_run(text)


def test_a_label_twice_at_one_d_is_refused(tmp_path):
    with pytest.raises(BadInput, match="a second C run at D = 100"):
        st.study(["100:C=" + str(tmp_path / "a"), "100:C=" + str(tmp_path / "b")], 64, str(tmp_path))


def neck_beat(neck_depth):
    """40 frames of beat 1 over 21 stations: a contraction to 0.3 d over s <= 0.4, and one frame (t = 0.025) in
    which the flow necks the wall it never reaches to `neck_depth` d at s = 0.8 (a triangle 0.15 wide)."""
    t, s = np.arange(40) / 40, np.linspace(0, 1, 21)
    gap = np.ones((40, 21))
    gap[(s[None, :] <= t[:, None]) & (s[None, :] <= 0.4)] = 0.3
    gap[1] = np.minimum(gap[1], 1 - (1 - neck_depth) * np.clip(1 - abs(s - 0.8) / 0.15, 0, None))
    return t, s, gap


def test_the_passive_neck_is_continuous_where_the_threshold_reach_jumps():
    """A neck to 0.88 d and one to 0.91 d: the 0.9 d front's reach (and with it the wall 'closed without
    excitation') jumps from 0.4 to 0 across the threshold; the neck moves by 0.03 and stays where it is."""
    out = {}
    for depth in (0.88, 0.91):
        t, s, gap = neck_beat(depth)
        shallow, deep = front(t, s, gap < GAP_FRONT), front(t, s, gap < GAP_DEEP)
        out[depth] = (st.passive_reach({"front_gap_reach": shallow["reach"], "front_deep_reach": deep["reach"]}),
                      passive_neck(t, s, gap))
    assert out[0.88][0] == pytest.approx(0.4) and out[0.91][0] == pytest.approx(0.0)
    for depth, (_, neck) in out.items():
        assert neck["gap"] == pytest.approx(depth) and neck["s"] == pytest.approx(0.8)
        assert neck["t"] == pytest.approx(0.025)


def test_the_passive_neck_leaves_out_the_stations_the_contraction_reaches():
    """The contracted stations (0.3 d) are deeper than the neck but excited: the neck is the 0.95 d at s = 0.8;
    with every station contracted there is no neck."""
    t, s, gap = neck_beat(0.95)
    assert passive_neck(t, s, gap)["gap"] == pytest.approx(0.95)
    gap[5:, :] = 0.3
    assert math.isnan(passive_neck(t, s, gap)["gap"])


def test_the_contraction_edge_is_not_a_neck():
    """A station beside the contraction half closed (0.45 d at s = 0.45, 0.05 from the deep front's last station)
    is the contraction's edge, not the flow's neck: the neck stays the 0.95 d at s = 0.8."""
    t, s, gap = neck_beat(0.95)
    gap[30:, 9] = 0.45
    assert passive_neck(t, s, gap)["gap"] == pytest.approx(0.95) and passive_neck(t, s, gap)["s"] == pytest.approx(0.8)
