"""Checks for tests/cluster/test-local-cluster.sh (run it, not this).

  jobs     every rule job of the cluster run went through sbatch, every SLURM job COMPLETED, and each job's SLURM
           request (CPUs, memory, time limit, partition) matches the rule's threads/resources
  compare  the cluster run's results equal the local --cores 2 run: tables and NetCDF/JSON data values bit for bit
           (timing columns/variables and attributes excepted)
  fault    after scancel: Snakemake reported the CANCELLED job (and retried it), exited non-zero, and left no
           complete-looking output of the cancelled run
  rerun    the rerun finished through SLURM, resumed the cancelled run from its checkpoint, the table has one
           finite row per table row the study's config expands to, and the runs whose solver config the fault
           study shares with the local reference equal it
  fault-config SMOKE OUT T_END   write the fault study: the smoke study with the long run (FAULT_POINT) made
           T_END long and checkpointing, and threads-2 convergence runs at n = 64

The expected counts (table rows, unchanged runs) are derived from the configs with the workflow's own sweep
expansion (analysis.study.grid.sweep_table / variant_table, as workflow/rules/common.smk uses them), so they follow
config/smoke.yaml.
"""
import argparse
import glob
import json
import math
import os
import re
import sys

import numpy as np
import pandas as pd
import xarray as xr
import yaml

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if REPO not in sys.path:
    sys.path.insert(0, REPO)

from analysis.study.grid import REPLICATE, fmt, run_config, sweep_table, variant_table  # noqa: E402

# names of values that are measured time, not computed results: excluded from the comparison
TIMING = re.compile(r"wall|seconds|_s$|_s_|per_s|startup|elapsed|runtime|cpu_time|time_s|cost", re.I)

FAILED = []


def check(ok, msg):
    print(("  ok    " if ok else "  FAIL  ") + msg)
    if not ok:
        FAILED.append(msg)
    return ok


def done():
    if FAILED:
        print(f"{len(FAILED)} check(s) failed")
        sys.exit(1)


# ------------------------------------------------------------------------------------------ study configs
SCHEMA = os.path.join(REPO, "workflow", "schemas", "config.schema.yaml")   # the older JSON-schema validation
# the sweep point the fault check makes long and cancels (its base run; the override also reaches any variant run
# at the same point)
FAULT_POINT = {"D": 100.0, "Wo": 1.0, "stiffness": 1.0}


def load_config(path):
    """A study config as the workflow sees it: the YAML with every default filled in, the way
    workflow/rules/common.smk does it (analysis.study.plan.resolve_study; the JSON schema where that is absent)."""
    cfg = yaml.safe_load(open(path))
    try:
        from analysis.study.plan import resolve_study
    except ImportError:
        resolve_study = None
    if resolve_study is not None:
        cfg.update(resolve_study(cfg))
    elif os.path.exists(SCHEMA):
        from snakemake.utils import validate
        validate(cfg, SCHEMA)
    return cfg


def fault_config(smoke, t_end):
    """The fault study: the smoke study with the run at FAULT_POINT made `t_end` long and checkpointing every 3 s,
    and the convergence runs at n = 64 given threads 2 (a threaded rule whose CPUs must reach sbatch)."""
    cfg = dict(smoke)
    cfg["overrides"] = list(smoke.get("overrides", [])) + [
        {"match": dict(FAULT_POINT),
         "set": {"time.t_end": float(t_end), "time.checkpoint_every": 3.0, "output.every": 50,
                 "scene.beats.min": 1000}}]      # no periodic-state stop before t_end
    cfg["convergence"] = {**smoke["convergence"], "threads": 2, "threads_from_n": 64}
    # the tier refuses a cap on its finer rungs that would cut a point's beat rule short: as long as the long point
    cfg["resolved"] = {**smoke.get("resolved", {}), "finer_t_end": float(t_end)}
    return cfg


def long_name():
    return f"D~{fmt(FAULT_POINT['D'])}_Wo~{fmt(FAULT_POINT['Wo'])}_stiffness~{fmt(FAULT_POINT['stiffness'])}"


def study_runs(config):
    """{run file (relative to the work dir): (variant, D, Wo, stiffness)} of every sweep run the workflow makes
    (workflow/rules/common.smk: RUNS from sweep_table, VARIANT_RUNS from variant_table)."""
    out = {}
    for r in sweep_table(config["sweeps"]).itertuples():
        out[f"results/runs/D~{fmt(r.D)}_Wo~{fmt(r.Wo)}_stiffness~{fmt(r.stiffness)}.nc"] = ("base", r.D, r.Wo,
                                                                                          r.stiffness)
    for r in variant_table(config).itertuples():
        out[f"results/runs/{r.variant}/D~{fmt(r.D)}_Wo~{fmt(r.Wo)}_stiffness~{fmt(r.stiffness)}.nc"] = (
            r.variant, r.D, r.Wo, r.stiffness)
    return out


def expected_table_rows(config):
    """Rows of results/tables/mean_velocity.csv: one per run except the replicates, which analysis.tables.reduce folds
    into their base rows (columns replicate_*)."""
    return sum(v[0] != REPLICATE for v in study_runs(config).values())


def unchanged_runs(config, reference):
    """Run files of `config` whose solver config equals the one `reference` gives the same file."""
    ref = study_runs(reference)
    same = set()
    for path, (variant, D, Wo, s) in study_runs(config).items():
        if path in ref and run_config(config, D, Wo, s, variant=variant) == run_config(reference, D, Wo, s,
                                                                                       variant=variant):
            same.add(path)
    return same


def cmd_fault_config(a):
    cfg = fault_config(yaml.safe_load(open(a.smoke)), a.t_end)
    with open(a.out, "w") as f:
        yaml.safe_dump(cfg, f, sort_keys=False)
    print(f"  fault study {a.out}: {long_name()} at t_end {a.t_end}")


# ------------------------------------------------------------------------------------------ log parsing
BLOCK = re.compile(r"^\s*(localrule|rule) (\w+):\s*$")
PROP = re.compile(r"^\s+(\w+): (.*)$")


def rule_blocks(text):
    """[{kind, rule, jobid, wildcards, resources{}, threads}] of every job block Snakemake printed."""
    out, cur = [], None
    for line in text.splitlines():
        m = BLOCK.match(line)
        if m:
            cur = {"kind": m.group(1), "rule": m.group(2), "wildcards": "", "resources": {}, "threads": 1}
            out.append(cur)
            continue
        if cur is None:
            continue
        p = PROP.match(line)
        if not p:
            cur = None
            continue
        k, v = p.groups()
        if k == "jobid":
            cur["jobid"] = v.strip()
        elif k == "wildcards":
            cur["wildcards"] = v.strip()
        elif k == "threads":
            cur["threads"] = int(v)
        elif k == "resources":
            for kv in v.split(", "):
                if "=" in kv:
                    a, b = kv.split("=", 1)
                    cur["resources"][a.strip()] = b.strip()
    return out


def submissions(text):
    """{snakemake jobid: (SLURM jobid, slurm log path)} from 'Job N has been submitted with SLURM jobid M'."""
    return {m.group(1): (m.group(2), m.group(3)) for m in
            re.finditer(r"Job (\S+) has been submitted with SLURM jobid (\d+) \(log: (.*?)\)\.?$", text, re.M)}


def scontrol_jobs(path):
    """{SLURM jobid: {field: value}} from `scontrol show job -o`."""
    jobs = {}
    for line in open(path):
        if not line.startswith("JobId="):
            continue
        f = dict(re.findall(r"(\w+)=(\S*)", line))
        jobs[f["JobId"]] = f
    return jobs


def minutes(tl):
    """SLURM time limit [D-]HH:MM:SS -> minutes."""
    d, _, hms = tl.rpartition("-")
    h, m, s = (int(x) for x in hms.split(":"))
    return (int(d or 0) * 24 + h) * 60 + m + s / 60


def mb(mem):
    m = re.match(r"([\d.]+)([KMGT]?)", mem)
    return float(m.group(1)) * {"K": 1 / 1024, "": 1, "M": 1, "G": 1024, "T": 1024 ** 2}[m.group(2)]


def key(rule, wildcards):
    return f"{rule}[{wildcards}]" if wildcards else rule


# ------------------------------------------------------------------------------------------ jobs
def cmd_jobs(a):
    text = open(a.log).read()
    run_id = re.search(r"SLURM run ID: (\S+)", text)
    check(run_id is not None, "Snakemake used the SLURM executor (SLURM run ID in the log)")
    run_id = run_id.group(1) if run_id else "?"
    blocks = rule_blocks(text)
    subs = submissions(text)
    sc = scontrol_jobs(a.scontrol)
    ours = {j: f for j, f in sc.items() if f.get("JobName") == run_id}
    jobcomp = {}
    if os.path.exists(a.jobcomp):
        for line in open(a.jobcomp):
            f = dict(re.findall(r"(\w+)=(\S*)", line))
            if "JobId" in f:
                jobcomp[f["JobId"]] = f
    remote = [b for b in blocks if b["kind"] == "rule"]
    local = [b for b in blocks if b["kind"] == "localrule"]
    stats = re.search(r"^total\s+(\d+)", text, re.M)
    print(f"  {len(remote)} rule jobs in the main log, {len(local)} local ({sorted({b['rule'] for b in local})}), "
          f"{len(subs)} sbatch submissions, {len(ours)} SLURM jobs named {run_id}, job stats total "
          f"{stats.group(1) if stats else '?'}")
    # rules without an action (all, the convergence/stability targets) are the only ones allowed to be local
    check(all(b["rule"] in ("all", "convergence", "stability") for b in local),
          "only action-less target rules ran on the submit host: " + ", ".join(sorted({b["rule"] for b in local})))
    check(len(subs) == len(ours) and set(v[0] for v in subs.values()) == set(ours),
          f"each sbatch submission in the log is a SLURM job of this run ({len(subs)} = {len(ours)})")
    states = {j: (f.get("JobState"), f.get("ExitCode")) for j, f in ours.items()}
    check(all(s == ("COMPLETED", "0:0") for s in states.values()),
          f"every SLURM job COMPLETED with exit 0:0 ({sum(s == ('COMPLETED', '0:0') for s in states.values())}"
          f"/{len(states)})")
    check(all(jobcomp.get(j, {}).get("JobState") == "COMPLETED" for j in ours),
          f"every SLURM job is in the slurmctld job-completion history as COMPLETED ({a.jobcomp})")
    check(all(int(j) >= a.first_job for j in ours), f"SLURM job ids {min(ours, key=int) if ours else '-'}..."
          f"{max(ours, key=int) if ours else '-'} are all new (>= {a.first_job})")
    check(all(f.get("Partition") == "standard" for f in ours.values()), "all jobs ran in the profile's partition 'standard'")

    # every rule job of the main log ran inside some SLURM job: the jobstep Snakemake in the SLURM log names it
    ran = {}
    for j, f in ours.items():
        out = f.get("StdOut", "")
        txt = open(out).read() if os.path.exists(out) else ""
        inner = [b for b in rule_blocks(txt) if b["kind"] in ("rule", "localrule")]
        for b in inner:      # a group's log shows each member twice (group jobstep, then its srun'ed step)
            ran.setdefault(key(b["rule"], b["wildcards"]), set()).add(j)
        if not re.search(r"(\d+) of \1 steps \(100%\) done", txt):
            check(False, f"SLURM job {j}: its log {out} shows all steps done")
    want = [key(b["rule"], b["wildcards"]) for b in remote]
    missing = [k for k in want if k not in ran]
    check(not missing, f"all {len(want)} rule jobs ran inside SLURM jobs (jobstep logs)" +
          (f"; missing: {missing[:5]}" if missing else ""))
    twice = {k: v for k, v in ran.items() if len(v) > 1}
    check(not twice, "no rule job ran in two SLURM jobs" + (f": {list(twice.items())[:3]}" if twice else ""))
    if stats:
        check(len(set(want)) + len(local) == int(stats.group(1)),
              f"rule jobs + local targets = job stats total ({len(set(want))} + {len(local)} = {stats.group(1)})")

    # resources: a single-rule submission asks SLURM for exactly the rule's cpus/time and at least its memory
    by_id = {b.get("jobid"): b for b in remote}
    groups, rows = 0, []
    for sj, (slurm_id, _) in subs.items():
        f = ours.get(slurm_id)
        if f is None:
            continue
        b = by_id.get(sj)
        if b is None:         # a group job: the id is the group's, its members are printed before it
            groups += 1
            members = [m for m in ran if slurm_id in ran[m]]
            rows.append((slurm_id, "group " + f.get("Comment", ""), len(members), f["NumCPUs"], f["MinMemoryNode"],
                         f["TimeLimit"]))
            mem = [float(x["resources"].get("mem_mb", 0)) for x in remote if key(x["rule"], x["wildcards"]) in members]
            rt = [float(x["resources"].get("runtime", 0)) for x in remote if key(x["rule"], x["wildcards"]) in members]
            check(len(members) >= 1 and mb(f["MinMemoryNode"]) >= max(mem, default=0)
                  and minutes(f["TimeLimit"]) >= max(rt, default=0),
                  f"group SLURM job {slurm_id}: {len(members)} rule jobs ({', '.join(sorted(members))}); CPUs "
                  f"{f['NumCPUs']}, memory {f['MinMemoryNode']} >= max member mem_mb {max(mem, default=0):g}, time "
                  f"{f['TimeLimit']} >= max member runtime {max(rt, default=0):g} min")
            continue
        r = b["resources"]
        rows.append((slurm_id, key(b["rule"], b["wildcards"]), 1, f["NumCPUs"], f["MinMemoryNode"], f["TimeLimit"]))
        ok = (int(f["NumCPUs"]) == b["threads"] and abs(minutes(f["TimeLimit"]) - float(r.get("runtime", 0))) < 1e-9
              and mb(f["MinMemoryNode"]) >= float(r.get("mem_mb", 0)))
        check(ok, f"SLURM job {slurm_id} ({b['rule']}): CPUs {f['NumCPUs']} = threads {b['threads']} (cpus_per_task "
                  f"{r.get('cpus_per_task')}), memory {f['MinMemoryNode']} >= mem_mb {r.get('mem_mb')}, time "
                  f"{f['TimeLimit']} = runtime {r.get('runtime')} min")
    print(f"  {len(rows)} SLURM jobs ({groups} group jobs):")
    print("    slurm id | rule job | members | CPUs | memory | time limit")
    for row in sorted(rows, key=lambda r: int(r[0])):
        print("    " + " | ".join(str(x) for x in row))
    done()


# ------------------------------------------------------------------------------------------ compare
def same_array(x, y):
    x, y = np.asarray(x), np.asarray(y)
    if x.shape != y.shape or x.dtype.kind != y.dtype.kind:
        return False, math.inf
    if x.dtype.kind in "fc":
        eq = np.array_equal(x, y, equal_nan=True)
        diff = 0.0 if eq else float(np.nanmax(np.abs(x - y)) / max(np.nanmax(np.abs(x)), 1e-300))
        return eq, diff
    return bool(np.array_equal(x, y)), 0.0


def compare_nc(p, q):
    with xr.open_dataset(p) as a, xr.open_dataset(q) as b:
        names = sorted(set(a.variables) | set(b.variables))
        skipped, bad = [], []
        for n in names:
            if n not in a.variables or n not in b.variables:
                bad.append(f"{n} only in one")
                continue
            if TIMING.search(n):
                skipped.append(n)
                continue
            eq, diff = same_array(a[n].values, b[n].values)
            if not eq:
                bad.append(f"{n} (max rel diff {diff:.3g})")
        return bad, skipped


def strip_timing(o):
    if isinstance(o, dict):
        return {k: strip_timing(v) for k, v in o.items() if not TIMING.search(k)}
    if isinstance(o, list):
        return [strip_timing(v) for v in o]
    return o


def compare_trees(ref, new, only=None):
    """Compare the results/ of two work dirs; `only` restricts to relative paths in that set."""
    rel = lambda root, pat: {os.path.relpath(p, root) for p in glob.glob(os.path.join(root, pat), recursive=True)}
    n_nc = n_csv = n_json = 0
    skipped_all = set()
    for pat in ("results/**/*.nc", "results/**/*.csv", "results/**/*.json"):
        a, b = rel(ref, pat), rel(new, pat)
        if only is not None:
            a, b = a & only, b & only
        else:
            check(a == b, f"same set of {pat} files ({len(a)})" + (f"; differ: {sorted(a ^ b)[:6]}" if a != b else ""))
        for f in sorted(a & b):
            p, q = os.path.join(ref, f), os.path.join(new, f)
            if f.endswith(".nc"):
                bad, skipped = compare_nc(p, q)
                skipped_all |= set(skipped)
                n_nc += 1
            elif f.endswith(".csv"):
                x, y = pd.read_csv(p), pd.read_csv(q)
                bad = [] if list(x.columns) == list(y.columns) and len(x) == len(y) else ["columns/rows differ"]
                for c in (x.columns if not bad else []):
                    if TIMING.search(c):
                        skipped_all.add(f"{os.path.basename(f)}:{c}")
                        continue
                    if x[c].dtype.kind in "fiub" and y[c].dtype.kind in "fiub":
                        eq, diff = same_array(x[c].to_numpy(float), y[c].to_numpy(float))
                        if not eq:
                            bad.append(f"{c} (max rel diff {diff:.3g})")
                    elif not x[c].astype(str).equals(y[c].astype(str)):
                        bad.append(c)
                n_csv += 1
            else:
                bad = [] if strip_timing(json.load(open(p))) == strip_timing(json.load(open(q))) else ["values differ"]
                n_json += 1
            check(not bad, f"{f}" + (f": {bad[:5]}" if bad else " identical"))
    print(f"  compared {n_nc} NetCDF, {n_csv} CSV, {n_json} JSON files; timing values excluded: {sorted(skipped_all)}")
    return n_nc + n_csv + n_json


def cmd_compare(a):
    print(f"compare {a.ref} (local --cores 2) with {a.new} (SLURM)")
    compare_trees(a.ref, a.new)
    for pat in ("results/figures/*.png", "results/figures/*.pdf", "results/report.md"):
        x = {os.path.basename(p) for p in glob.glob(os.path.join(a.ref, pat))}
        y = {os.path.basename(p) for p in glob.glob(os.path.join(a.new, pat))}
        check(x == y and len(x) > 0, f"same {pat} files present ({len(y)})")
    done()


# ------------------------------------------------------------------------------------------ fault / rerun
def cmd_fault(a):
    text = open(a.log).read()
    cancelled = [c for c in a.cancelled if c]
    print(f"fault run: exit {a.rc}, cancelled SLURM jobs {cancelled}")
    check(a.long == long_name(), f"the script's long run {a.long} is the fault study's FAULT_POINT ({long_name()})")
    check(len(cancelled) == 2, "the long run's SLURM job was cancelled mid-run on both attempts (retries: 1)")
    sc = scontrol_jobs(a.scontrol)
    for c in cancelled:
        check(sc.get(c, {}).get("JobState") == "CANCELLED", f"SLURM job {c} is CANCELLED in slurmctld")
        # a single job: the plugin's message; a group job: Snakemake's group error block naming its SLURM log
        m = re.search(rf"SLURM-job '{c}' failed, SLURM status is: 'CANCELLED'|"
                      rf"message: (Error in group \w+)\n\s+log: \S*/{c}\.log", text)
        check(m is not None, f"Snakemake reported SLURM job {c} as failed" + (f" ('{m.group(0).splitlines()[0].strip()}')" if m else ""))
    check(re.search(r"Trying to restart job|Retrying|restart", text, re.I) is not None,
          "Snakemake retried the job after the first cancel (profile retries: 1)")
    check(a.rc != 0, f"Snakemake exited non-zero ({a.rc})")
    check("Exiting because a job execution failed" in text or "execution failed" in text.lower(),
          "Snakemake said it stopped because a job failed")
    out = os.path.join(a.workdir, "results", "runs", f"{a.long}.nc")
    check(not os.path.exists(out), f"no {os.path.relpath(out, a.workdir)} left behind")
    left = sorted(os.path.basename(p) for p in glob.glob(os.path.join(a.workdir, "results", "runs", f".{a.long}*"))
                  + glob.glob(os.path.join(a.workdir, "results", "runs", f"{a.long}*")))
    print(f"  files of the cancelled run left: {left} (temp names/checkpoints, never the final name)")
    complete = []
    for p in glob.glob(os.path.join(a.workdir, "results", "runs", "**", "*.nc"), recursive=True):
        try:
            with xr.open_dataset(p) as ds:
                ds.load()
            complete.append(os.path.basename(p))
        except Exception as e:  # noqa: BLE001
            check(False, f"{p} has the final name but does not open: {e}")
    print(f"  other run files with their final name, variants included (all open as complete NetCDF): {len(complete)}")
    check(not os.path.exists(os.path.join(a.workdir, "results", "tables", "mean_velocity.csv")),
          "the reduce step did not run on an incomplete sweep")
    done()


def cmd_rerun(a):
    text = open(a.log).read()
    print(f"rerun: exit {a.rc}")
    check(a.rc == 0, "the rerun finished (exit 0)")
    subs = submissions(text)
    sc = scontrol_jobs(a.scontrol)
    check(len(subs) > 0 and all(sc.get(s, {}).get("JobState") == "COMPLETED" for s, _ in subs.values()),
          f"its {len(subs)} SLURM job(s) COMPLETED")
    remote = {key(b["rule"], b["wildcards"]) for b in rule_blocks(text) if b["kind"] == "rule"}
    print(f"  rule jobs rerun: {sorted(remote)}")
    check(any("simulate" in k for k in remote) and "reduce" in remote, "the cancelled run and reduce were rerun")
    run_log = os.path.join(a.workdir, "results", "logs", "simulate", f"{a.long}.log")
    log_text = open(run_log).read() if os.path.exists(run_log) else ""
    m = re.findall(r"resumed from .* at step (\d+)", log_text)
    check(bool(m), f"the cancelled run resumed from its checkpoint (step {m[-1] if m else '-'}) instead of t = 0")
    out = os.path.join(a.workdir, "results", "runs", f"{a.long}.nc")
    check(os.path.exists(out), "the long run's NetCDF exists now")
    check(not glob.glob(os.path.join(a.workdir, "results", "runs", f"{a.long}.nc.ckpt*")), "its checkpoint was removed")
    check(os.path.exists(os.path.join(a.workdir, "results", "tables", "mean_velocity.csv")), "the table exists")
    cfg, ref_cfg = load_config(a.config), load_config(a.reference_config)
    rows = expected_table_rows(cfg)
    df = pd.read_csv(os.path.join(a.workdir, "results", "tables", "mean_velocity.csv"))
    check(len(df) == rows and np.all(np.isfinite(df["mean_u_star"])),
          f"the table has {rows} finite rows, one per non-replicate run of {os.path.basename(a.config)} ({len(df)} rows, "
          f"{int(np.isfinite(df['mean_u_star']).sum())} finite)")
    # the threaded rule: convergence runs at n = 64 have threads 2 here (convergence.threads_from_n: 64)
    run_ids = set(re.findall(r"SLURM run ID: (\S+)", text + open(a.fault_log).read()))
    conv = {j: f for j, f in sc.items() if f.get("JobName") in run_ids
            and re.fullmatch(r"rule_convergence_run_wildcards_.*_64_.*", f.get("Comment", ""))}
    check(len(conv) >= 2 and all(f.get("JobState") == "COMPLETED" for f in conv.values()),
          f"the threads-2 convergence runs (n = 64) ran as SLURM jobs ({sorted(conv, key=int)})")
    check(bool(conv) and all(f.get("NumCPUs") == "2" for f in conv.values()),
          "rule threads reach sbatch: the threads-2 convergence runs got 2 CPUs ("
          + ", ".join(f"job {j}: {f.get('NumCPUs')} CPU(s)" for j, f in sorted(conv.items())) + ")"
          + ("" if conv and all(f.get("NumCPUs") == "2" for f in conv.values()) else
             " -- default-resources cpus_per_task in the profile overrides threads: remove it"))
    if a.reference:
        # the runs the fault study did not change (every run but those at the long point) equal the local reference
        same = unchanged_runs(cfg, ref_cfg)
        check(bool(same) and not any(a.long in p for p in same),
              f"{len(same)} of {len(study_runs(cfg))} runs are unchanged by the fault study (all but {a.long})")
        n = compare_trees(a.reference, a.workdir, only=same)
        check(n == len(same), f"{n} unchanged runs compared with the local reference (expected {len(same)})")
    done()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    j = sub.add_parser("jobs")
    j.add_argument("--workdir", required=True)
    j.add_argument("--log", required=True)
    j.add_argument("--scontrol", required=True)
    j.add_argument("--jobcomp", required=True)
    j.add_argument("--first-job", type=int, default=0)
    c = sub.add_parser("compare")
    c.add_argument("ref")
    c.add_argument("new")
    f = sub.add_parser("fault")
    f.add_argument("--workdir", required=True)
    f.add_argument("--log", required=True)
    f.add_argument("--rc", type=int, required=True)
    f.add_argument("--long", required=True)
    f.add_argument("--cancelled", nargs="*", default=[])
    f.add_argument("--scontrol", required=True)
    r = sub.add_parser("rerun")
    r.add_argument("--workdir", required=True)
    r.add_argument("--log", required=True)
    r.add_argument("--rc", type=int, required=True)
    r.add_argument("--long", required=True)
    r.add_argument("--scontrol", required=True)
    r.add_argument("--reference", default="")
    r.add_argument("--fault-log", required=True)
    r.add_argument("--config", required=True, help="the fault study's config (the table's expected rows)")
    r.add_argument("--reference-config", required=True, help="the reference run's config (unchanged runs)")
    fc = sub.add_parser("fault-config")
    fc.add_argument("smoke")
    fc.add_argument("out")
    fc.add_argument("t_end", type=float)
    a = ap.parse_args()
    print(f"== check {a.cmd}")
    {"jobs": cmd_jobs, "compare": cmd_compare, "fault": cmd_fault, "rerun": cmd_rerun,
     "fault-config": cmd_fault_config}[a.cmd](a)


if __name__ == "__main__":
    main()
