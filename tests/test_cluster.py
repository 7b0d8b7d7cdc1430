"""The SLURM profile on a real single-node SLURM (tests/cluster/test-local-cluster.sh), and the expectations its
checks derive from the study configs.

The real-cluster test is opt-in: it installs/starts slurmctld, slurmd and munged (as root) and runs the smoke study
three times (local, through SLURM, and a scancel fault check with a rerun), 5.7 minutes measured on 2 cores, so it
is kept out of the normal test run.  Run it with

    HEARTPUMP_CLUSTER_TEST=1 pytest -m cluster tests/test_cluster.py -s

The other tests here are plain unit tests of tests/cluster/check_local_cluster.py (no SLURM needed).
"""
import copy
import importlib.util
import os
import shutil
import subprocess

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLUSTER = os.path.join(ROOT, "tests", "cluster")
SCRIPT = os.path.join(CLUSTER, "test-local-cluster.sh")
SMOKE = os.path.join(ROOT, "config", "smoke.yaml")


def load_checks():
    spec = importlib.util.spec_from_file_location("check_local_cluster", os.path.join(CLUSTER, "check_local_cluster.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.cluster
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


def test_profile_directory_holds_only_the_profile():
    """The test tooling lives in tests/cluster/, the profile directory is the profile."""
    assert sorted(os.listdir(os.path.join(ROOT, "workflow", "profiles", "slurm"))) == ["profile.yaml"]
    for name in ("test-local-cluster.sh", "check_local_cluster.py", "slurm.conf.in"):
        assert os.path.isfile(os.path.join(CLUSTER, name)), name


def test_expected_rows_follow_the_smoke_config():
    """config/smoke.yaml: 7 base points (wo_sweep 2 D × 3 Wo, stiffness_sweep adds stiffness 0.5), 2 variants with
    `set` (fixed_occlusion, pacemaker_only) and 2 replicates (the Wo = 10 points), which reduce folds into their
    base rows: 11 run files, 9 table rows.  The count is derived from the config, so it moves with it."""
    c = load_checks()
    smoke = c.load_config(SMOKE)
    runs = c.study_runs(smoke)
    assert len(runs) == 11
    assert sum(v[0] == "replicate" for v in runs.values()) == 2
    assert c.expected_table_rows(smoke) == 9
    more = copy.deepcopy(smoke)       # one more Wo below the replicate threshold: + 2 base rows (D = 0.1, 100)
    more["sweeps"]["wo_sweep"]["Wo"].append(3.0)
    assert c.expected_table_rows(more) == 11
    more["sweeps"]["wo_sweep"]["Wo"].append(30.0)   # at/above replicate_from_wo: + 2 rows, + 2 replicate runs
    assert c.expected_table_rows(more) == 13 and len(c.study_runs(more)) == 17
    fewer = copy.deepcopy(smoke)      # a variant sweep removed: one row less
    del fewer["sweeps"]["pacemaker_only"]
    assert c.expected_table_rows(fewer) == 8


def test_fault_study_changes_only_the_long_point(tmp_path):
    """The fault study (written by the check's fault-config command, as the script does) keeps the smoke table
    shape and changes exactly the runs at FAULT_POINT: the base run and the pacemaker_only variant there."""
    c = load_checks()
    out = tmp_path / "fault.yaml"
    c.cmd_fault_config(type("A", (), {"smoke": SMOKE, "out": str(out), "t_end": 20.0})())
    fault, smoke = c.load_config(str(out)), c.load_config(SMOKE)
    assert yaml.safe_load(out.read_text())["convergence"]["threads"] == 2
    assert c.expected_table_rows(fault) == c.expected_table_rows(smoke) == 9
    changed = set(c.study_runs(fault)) - c.unchanged_runs(fault, smoke)
    long = c.long_name()
    assert long == "D~100.0_Wo~1.0_stiffness~1.0"
    assert changed == {f"results/runs/{long}.nc", f"results/runs/pacemaker_only/{long}.nc"}
    assert len(c.unchanged_runs(smoke, smoke)) == 11


def test_script_uses_the_moved_paths():
    text = open(SCRIPT).read()
    assert 'REPO="$(cd "$HERE/../.." && pwd)"' in text
    assert '"$REPO/workflow/profiles/slurm"' in text and '"$HERE/slurm.conf.in"' in text
    assert "--config \"$W/fault.yaml\"" in text and "fault-config" in text
    assert os.access(SCRIPT, os.X_OK)
