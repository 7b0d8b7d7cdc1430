"""The study config in the solver's schema system: defaults filled from one source, bad keys named."""
import pytest
import yaml

from analysis.study.plan import resolve_study
from conftest import ROOT
from solver.config import ConfigError

BASE = {"base": {"scene": {"type": "racetrack"}, "grid": {"n": 64}},
        "sweeps": {"s": {"D": [0.1], "Wo": [1.0], "stiffness": [1.0]}}}


def errors(raw):
    with pytest.raises(ConfigError) as e:
        resolve_study(raw)
    return "\n".join(e.value.errors)


def test_defaults_are_filled_from_the_schema():
    cfg = resolve_study(BASE)
    assert cfg["regime_map"]["Wo"] == [0.3, 1.0, 3.0] and cfg["statistics"]["perturbation"]["seed"] == 1
    assert cfg["sweeps"]["s"]["set"] == {} and cfg["overrides"] == []
    assert cfg["convergence"]["cases"][0] == {"D": 100.0, "Wo": 1.0, "n": None, "dt_factors": None, "beats": None,
                                              "statistics": None}


@pytest.mark.parametrize("name", ["config", "paper", "smoke"])
def test_shipped_configs_resolve(name):
    resolve_study(yaml.safe_load(open(f"{ROOT}/config/{name}.yaml")))


def test_bad_keys_are_named_with_their_range():
    assert "sweeps.s.Wo: must be a list, each item a number in (0, inf]" in errors(
        {**BASE, "sweeps": {"s": {"D": [0.1], "Wo": [-1.0], "stiffness": [1.0]}}})
    assert "convergence.cases[1].statistics: must be one of auto, batch" in errors(
        {**BASE, "convergence": {"cases": [{"D": 1.0, "Wo": 1.0}, {"D": 1.0, "Wo": 3.0, "statistics": "x"}]}})
    assert "convergence.cases[0].Wo: required" in errors({**BASE, "convergence": {"cases": [{"D": 1.0}]}})
    assert "regime_map.colour: unknown key" in errors({**BASE, "regime_map": {"colour": 1}})
    assert "base: required" in errors({"sweeps": BASE["sweeps"]})
    assert "overrides[0].match: unknown axes ['N']" in errors({**BASE, "overrides": [{"match": {"N": 1}, "set": {}}]})
    assert "grid.n" in errors({**BASE, "base": {"scene": {"type": "racetrack"}, "grid": {"n": 2}}})   # solver key
