"""Bad input gets exit 2 and a message naming the key; nothing is written."""
import subprocess
import sys

import pytest

from conftest import ROOT

GOOD = {"scene": {"type": "ellipse"}, "grid": {"n": 32}, "time": {"t_end": 0.01}}

BAD = [
    ({**GOOD, "grid": {"n": 32, "bogus": 1}}, "grid.bogus"),                       # unknown key
    ({**GOOD, "grid": {"n": "many"}}, "grid.n"),                                   # wrong type
    ({**GOOD, "fluid": {"mu": -1.0}}, "fluid.mu"),                                 # out of range
    ({**GOOD, "time": {"dt": "1e-5"}}, "time.dt"),                                 # YAML string float
    ({**GOOD, "scene": {"type": "nope"}}, "scene.type"),                           # unknown scene
    ({**GOOD, "fluid": {"kernel": "gauss"}}, "fluid.kernel"),                      # bad choice
    ({**GOOD, "scene": {"type": "ellipse", "a": 0.9}}, "scene.a"),                 # does not fit
    ({**GOOD, "output": {"fields": ["T"]}}, "output.fields"),                      # bad list item
    ({**GOOD, "time": {"safety": 2.0}}, "time.safety"),
]


@pytest.mark.parametrize("cfg,key", BAD)
def test_bad_config_exit_2(run_cli, cfg, key):
    p, out = run_cli(cfg)
    assert p.returncode == 2, p.stderr
    assert key in p.stderr
    assert not out.exists()


def test_set_override_is_validated(run_cli):
    p, out = run_cli(GOOD, "--set", "grid.n=-4")
    assert p.returncode == 2 and "grid.n" in p.stderr and "[8, 4096]" in p.stderr


def test_help_documents_options():
    p = subprocess.run([sys.executable, "-m", "solver", "--help"], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0
    for key in ("grid.n", "time.dt", "output.fields", "scene.womersley", "scene.D", "run", "draw"):
        assert key in p.stdout, key


def test_config_readme_is_current():
    from analysis.study.config_docs import text
    with open(f"{ROOT}/config/README.md") as fh:
        assert fh.read() == text(), "config/README.md is stale: run python -m analysis.study.config_docs"


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "solver", *args], capture_output=True, text=True, cwd=ROOT)


MALFORMED = [
    ("scene: {type: racetrack\n", "line 2, column 1"),                             # unclosed flow mapping
    ("scene:\n  type: racetrack\n grid:\n  n: 64\n", "line 3, column 2"),         # bad indentation
    ("scene:\n  type: [racetrack\n", "line 3, column 1"),                          # unclosed flow sequence
]


@pytest.mark.parametrize("command", ["run", "draw"])
@pytest.mark.parametrize("text,where", MALFORMED)
def test_malformed_yaml_exit_2_names_file_line_column(tmp_path, command, text, where):
    cfg, out = tmp_path / "broken.yaml", tmp_path / "out.nc"
    cfg.write_text(text)
    p = _cli(command, str(cfg), "--out", str(out))
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr
    assert f"{cfg}, {where}: invalid YAML" in p.stderr, p.stderr
    assert not out.exists()


@pytest.mark.parametrize("text,key,where,first", [
    ("scene:\n  type: ellipse\ngrid:\n  n: 32\ngrid:\n  n: 64\ntime: {t_end: 0.001}\n", "'grid'",
     "line 5, column 1", "line 3"),
    ("scene:\n  type: ellipse\n  a: 0.2\n  b: 0.1\n  a: 0.3\ngrid: {n: 32}\ntime: {t_end: 0.001}\n", "'a'",
     "line 5, column 3", "line 3"),
])
def test_duplicate_key_refused(tmp_path, text, key, where, first):
    cfg, out = tmp_path / "dup.yaml", tmp_path / "out.nc"
    cfg.write_text(text)
    p = _cli("run", str(cfg), "--out", str(out))
    assert p.returncode == 2, p.stderr
    assert f"{cfg}, {where}: invalid YAML: duplicate key {key} (first at {first}" in p.stderr, p.stderr
    assert not out.exists()


def test_duplicate_key_loader_allows_merge_keys(tmp_path):
    from solver.config import load
    cfg = tmp_path / "merge.yaml"
    cfg.write_text("scene: {type: ellipse}\ngrid: &g {n: 32}\ntime: {t_end: 0.01}\n")
    assert load(str(cfg))["grid"]["n"] == 32
    cfg.write_text("scene:\n  <<: {type: ellipse, a: 0.2}\n  a: 0.3\n")
    assert load(str(cfg))["scene"]["a"] == 0.3          # an explicit key overrides a merged one


def test_malformed_set_value_exit_2(run_cli):
    p, out = run_cli(GOOD, "--set", "grid.n=[32")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "--set grid.n=[32: not a YAML value" in p.stderr, p.stderr


def test_keys_range_text_by_type():
    from solver.config import COMMON, Spec
    p = _cli("keys")
    assert p.returncode == 0
    assert "[-inf, inf]" not in p.stdout
    assert "| `output.markers` | store Lagrangian positions | 1 | `False` | true or false |" in p.stdout
    assert COMMON["output"]["fields"].range_text() == "a list, each item one of u, v, p, omega"
    assert Spec("string", "x").range_text() == "any string"
    assert Spec("list", []).range_text() == "a list"
    assert Spec("list", [], lo=0, hi=1).range_text() == "a list, each item a number in [0, 1]"


@pytest.mark.parametrize("value,ok", [([0.1, 0.5], True), ([0.1, 1.5], False), (["a", 0.5], False),
                                      ([True, 0.5], False), (0.5, False)])
def test_list_items_checked_against_range(value, ok):
    from solver.config import Spec, _Bad
    v = Spec("list", [], lo=0, hi=1).check("scene.fhn.excitable", value)
    assert isinstance(v, _Bad) != ok
    if not ok:
        assert v.msg.startswith("scene.fhn.excitable: must be a list, each item a number in [0, 1] (got ")
