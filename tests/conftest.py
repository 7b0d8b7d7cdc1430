import os
import subprocess
import sys

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture
def run_cli(tmp_path):
    """Run `python -m solver run` on a config dict; returns (CompletedProcess, out path)."""
    def _run(cfg, *extra, name="out.nc", timeout=600):
        cfg_path = tmp_path / "cfg.yaml"
        cfg_path.write_text(yaml.safe_dump(cfg))
        out = tmp_path / name
        p = subprocess.run([sys.executable, "-m", "solver", "run", str(cfg_path), "--out", str(out), *extra],
                           capture_output=True, text=True, cwd=ROOT, timeout=timeout)
        return p, out
    return _run
