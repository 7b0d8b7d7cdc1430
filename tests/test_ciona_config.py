"""config/ciona.yaml: a valid study whose scene is the C model at its own N = 512
(analysis/ciona_model.mirror_scene), whose Wo = 0.656 point has the C's viscosity."""
import math
import os

import pytest
import yaml

from analysis.peers import ciona_model as cm
from analysis.study.grid import run_config
from analysis.study.plan import resolve_study
from solver.config import ConfigError, resolve

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CIONA = os.path.join(ROOT, "config", "ciona.yaml")


def scene_mismatches(scene, model):
    """Dotted keys of `model` (nested) whose value in `scene` differs (relative 1e-12)."""
    bad = []
    for k, v in model.items():
        if isinstance(v, dict):
            bad += [f"{k}.{x}" for x in scene_mismatches(scene.get(k, {}), v)]
        elif isinstance(v, float):
            if not (isinstance(scene.get(k), (int, float)) and math.isclose(scene[k], v, rel_tol=1e-12)):
                bad.append(k)
        elif scene.get(k) != v:
            bad.append(k)
    return bad


def load():
    with open(CIONA) as fh:
        return yaml.safe_load(fh)


def test_ciona_study_validates_and_holds_the_c_model_at_its_own_n():
    raw = load()
    study = resolve_study(raw)
    assert scene_mismatches(raw["base"]["scene"], cm.mirror_scene(cm.OWN_N)) == []
    assert sorted(study["sweeps"]["ciona"]["Wo"]) == [0.3, 0.656, 1.5]
    cfg = resolve(run_config(study, 100.0, 0.656, 1.0))
    assert cfg["fluid"]["mu"] == pytest.approx(cm.MU, rel=2e-3)           # Wo 0.656 is the C's μ
    assert cfg["grid"]["length"] == cm.BOX and cfg["grid"]["layout"] == "collocated"


def test_a_scene_of_another_n_is_told_apart():
    raw = load()
    assert "stretching_stiffness" in scene_mismatches(raw["base"]["scene"], cm.mirror_scene(256))
    raw["base"]["scene"]["fhn"]["dx"] = 2.0
    assert scene_mismatches(raw["base"]["scene"], cm.mirror_scene(cm.OWN_N)) == ["fhn.dx"]


def test_ciona_study_refuses_a_grid_too_coarse_for_the_tube():
    raw = load()
    raw["base"]["grid"]["n"] = 64                      # d = 0.6957 mm is 3 cells of 0.234 mm
    with pytest.raises(ConfigError, match="scene.diameter: must span at least 4 grid cells"):
        resolve_study(raw)
