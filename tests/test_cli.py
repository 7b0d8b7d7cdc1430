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
    from analysis.config_docs import text
    with open(f"{ROOT}/config/README.md") as fh:
        assert fh.read() == text(), "config/README.md is stale: run python -m analysis.config_docs"
