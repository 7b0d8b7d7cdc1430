"""The SLURM profile on a real single-node SLURM (workflow/profiles/slurm/test-local-cluster.sh).

Opt-in: it installs/starts slurmctld, slurmd and munged (as root) and runs the smoke study three times (local,
through SLURM, and a scancel fault check with a rerun), 5.7 minutes measured on 2 cores, so it is kept out of the normal
test run.  Run it with

    HEARTPUMP_CLUSTER_TEST=1 pytest -m cluster tests/test_cluster.py -s
"""
import os
import shutil
import subprocess

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(ROOT, "workflow", "profiles", "slurm", "test-local-cluster.sh")

pytestmark = pytest.mark.cluster


def test_local_slurm_cluster():
    if os.environ.get("HEARTPUMP_CLUSTER_TEST") != "1":
        pytest.skip("set HEARTPUMP_CLUSTER_TEST=1 to start a local SLURM (root; installs slurm-wlm + munge)")
    if os.geteuid() != 0:
        pytest.skip("needs root: the test starts munged, slurmctld and slurmd")
    if not (shutil.which("slurmctld") or shutil.which("apt-get")):
        pytest.skip("no slurmctld and no apt-get to install slurm-wlm")
    pytest.importorskip("snakemake_executor_plugin_slurm")
    p = subprocess.run(["bash", SCRIPT], cwd=ROOT, capture_output=True, text=True, timeout=3600)
    print(p.stdout)
    if p.returncode == 77:
        why = [line for line in (p.stdout + p.stderr).splitlines() if "SKIP:" in line]
        pytest.skip("local SLURM could not be started: " + (why[0] if why else p.stdout[-500:]))
    assert p.returncode == 0, p.stdout[-6000:] + p.stderr[-3000:]
    assert "ALL CHECKS PASSED" in p.stdout
