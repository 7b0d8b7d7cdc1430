"""What a target costs before anything runs: the estimated core-hours of any Snakemake target and config.

    python -m analysis.budget [TARGET ...] [--configfile config/paper.yaml] [--cores 2] [--pending]

Snakemake plans the target (a dry run in an empty working directory: the whole target as from a clean clone;
--pending: what is left to run in the current directory),
every racetrack run job carries the cost model's estimate as its resource `est_core_s` (analysis/cost.py: the
measured seconds per beat at its N, scaled by its cells, × the beats it is expected to take), and this sums
them. Other jobs (tables, figures, FHN cables, stability probes) are counted with their runtime request as an
upper bound. The wall estimate on C cores is max(sum / C, the longest job): perfect packing, a lower bound."""
import argparse
import os
import re
import subprocess
import sys
import tempfile
from collections import Counter

import pandas as pd

JOB = re.compile(r"^\s*rule (\w+):\s*$")
RESOURCES = re.compile(r"^\s*resources: (.*)$")
STATS = re.compile(r"^Job stats:\s*\n\s*job\s+count\s*\n[-\s]+\n((?:\s*\w+\s+\d+\s*\n)+)", re.M)
NOTHING = "Nothing to be done"


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class UnreadablePlan(ValueError):
    """Snakemake's dry-run text is not in the form `parse` reads (its wording changed?)."""


def dry_run(target, configfile=None, pending=False):
    """The text (stdout + stderr) of `snakemake TARGET -n`: in an empty working directory (the whole target, as
    from a clean clone: optional inputs such as results/regime_map.md are absent), or with `pending` in the
    current one (what is left to run here)."""
    configfile = os.path.abspath(configfile or os.path.join(ROOT, "config", "config.yaml"))
    cmd = [sys.executable, "-m", "snakemake", target, "-n", "--cores", "2", "-s", os.path.join(ROOT, "Snakefile"),
           "--configfile", configfile, "--replace-workflow-config"]
    with tempfile.TemporaryDirectory() as empty:
        out = subprocess.run(cmd + ([] if pending else ["-d", empty]), capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"snakemake {target} -n failed:\n{out.stderr[-2000:]}")
    return out.stdout + out.stderr


def job_stats(text):
    """{rule: count} of the dry run's "Job stats:" table (its `total` row checked against the counts), or None
    when the text has no such table."""
    m = STATS.search(text)
    if not m:
        return None
    rows = dict((k, int(v)) for k, v in (line.split() for line in m.group(1).strip().splitlines()))
    total = rows.pop("total", None)
    if total != sum(rows.values()):
        raise UnreadablePlan(f"the dry run's job stats do not add up to their total ({rows}, total {total})")
    return rows


def parse(text):
    """[(rule, resources dict)] of every job block of a dry-run text ("rule NAME:" ... "resources: k=v, ...").
    Raises UnreadablePlan unless the blocks read account for every job of the text's job-stats table (or the
    text says there is nothing to be done): a changed wording must not read as 0 core-hours."""
    jobs, rule = [], None
    for line in text.splitlines():
        m = JOB.match(line)
        if m:
            rule = m.group(1)
            continue
        m = RESOURCES.match(line)
        if m and rule:
            res = dict(kv.split("=", 1) for kv in m.group(1).split(", ") if "=" in kv)
            jobs.append((rule, res))
            rule = None
    stats = job_stats(text)
    if stats is None:
        if NOTHING in text and not jobs:
            return []
        raise UnreadablePlan("cannot read the Snakemake dry run: no 'Job stats:' table and no "
                             f"'{NOTHING}' (a changed Snakemake wording?); {len(jobs)} job blocks read")
    read = dict(Counter(r for r, _ in jobs))
    if read != stats:
        raise UnreadablePlan("cannot read the Snakemake dry run: its job stats list "
                             f"{stats}, the 'rule NAME:' ... 'resources:' blocks read give {read} (a changed "
                             "Snakemake wording?)")
    return jobs


def plan(target, configfile=None, pending=False):
    """[(rule, resources dict)] of the jobs a dry run of `target` plans (`dry_run`, then `parse`)."""
    return parse(dry_run(target, configfile, pending))


def summarise(target, jobs, cores, configfile=None):
    costed = [(r, float(res["est_core_s"])) for r, res in jobs if "est_core_s" in res]
    other = [(r, float(res.get("runtime", 0))) for r, res in jobs if "est_core_s" not in res]
    core_s = sum(s for _, s in costed)
    longest = max((s for _, s in costed), default=0.0)
    return {"target": target, "config": os.path.relpath(configfile, ROOT) if configfile else "config/config.yaml", "jobs": len(jobs),
            "runs costed": len(costed), "core-hours": round(core_s / 3600, 2),
            f"wall h on {cores} cores": round(max(core_s / cores, longest) / 3600, 2),
            "longest run h": round(longest / 3600, 2),
            "other jobs (request ≤ min)": f"{len(other)} (≤ {sum(m for _, m in other):.0f})"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("targets", nargs="*", default=["all"])
    ap.add_argument("--configfile", default=None)
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--pending", action="store_true", help="only the jobs not yet done here (a dry run in the current "
                    "directory instead of an empty one)")
    a = ap.parse_args(argv)
    try:
        rows = [summarise(t, plan(t, a.configfile, a.pending), a.cores, a.configfile) for t in a.targets]
    except UnreadablePlan as e:
        raise SystemExit(f"analysis.budget: {e}") from None
    print(pd.DataFrame(rows).to_markdown(index=False))


if __name__ == "__main__":
    main()
