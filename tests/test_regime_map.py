"""Locating the transition on the D grid: brackets between resolved points, sharp against smooth."""
import math

import numpy as np
import pandas as pd

from analysis.tables.regime_map import transition

D = np.array([0.1, 0.316, 1.0, 3.16, 10.0, 31.6, 100.0])


def curve(m, e=0.01, Wo=1.0):
    return pd.DataFrame({"D": D, "Wo": Wo, "mean_u_star": m, "error_u_star": np.broadcast_to(e, D.shape)})


def test_sign_change_brackets_skip_unresolved_points_and_a_jump_is_sharp():
    m = np.array([-0.05, -0.05, -0.048, 0.005, 0.12, 0.125, 0.13])     # 0.005 at D = 3.16: sign unresolved
    t = transition(curve(m))
    assert t["kind"] == "sign change" and (t["D_lo"], t["D_hi"]) == (1.0, 10.0) and t["crossings"] == 1
    assert t["sharp"] == 1 and (t["jump_D_lo"], t["jump_D_hi"]) == (3.16, 10.0)


def test_gradual_change_is_a_smooth_crossover():
    m = np.linspace(-0.06, 0.13, len(D))
    t = transition(curve(m))
    assert t["kind"] == "sign change" and t["sharp"] == 0
    assert t["D_lo"] < t["D_hi"] and np.all(m[D <= t["D_lo"]] < 0) and np.all(m[D >= t["D_hi"]] > 0)


def test_errors_widen_the_bracket_and_can_leave_it_unlocated():
    m = np.array([-0.05, -0.05, -0.048, 0.005, 0.12, 0.125, 0.13])
    wide = transition(curve(m, e=np.array([0.01, 0.01, 0.06, 0.06, 0.2, 0.01, 0.01])))
    assert (wide["D_lo"], wide["D_hi"]) == (0.316, 31.6)
    none = transition(curve(m, e=0.2))
    assert none["kind"] == "none resolved" and math.isnan(none["D_lo"])


def test_without_a_sign_change_the_half_level_crossing_is_located():
    m = np.array([0.01, 0.012, 0.015, 0.05, 0.11, 0.125, 0.13])          # half of U*(100) = 0.065
    t = transition(curve(m, e=0.005))
    assert t["kind"].startswith("half") and (t["D_lo"], t["D_hi"]) == (3.16, 10.0)
    assert abs(t["level"] - 0.065) < 1e-12
