"""What a target costs before anything runs: the estimated core-hours of any Snakemake target and config.

    python -m analysis.study.budget [TARGET ...] [--configfile config/paper.yaml] [--cores 2] [--pending] [--probe]

Snakemake plans the target (a dry run in an empty working directory: the whole target as from a clean clone;
--pending: what is left to run in the current directory),
every racetrack run job carries the cost model's estimate as its resource `est_core_s` (analysis/study/cost.py: the
measured seconds per beat at its N, scaled by its cells, × the beats it is expected to take), and this sums
them. Other jobs (tables, figures, FHN cables, stability probes) are counted with their runtime request as an
upper bound. The wall estimate on C cores is max(sum / C, the longest job): perfect packing, a lower bound.
--probe first times the model's calibration run on this machine (`analysis.study.probe`) and scales every run by
that speed factor."""
import argparse
import glob
import os
import re
import subprocess
import sys
import tempfile
from collections import Counter

import pandas as pd

from analysis.study import probe
from solver.simulation import DONE

JOB = re.compile(r"^\s*rule (\w+):\s*$")
RESOURCES = re.compile(r"^\s*resources: (.*)$")
PATHS = re.compile(r"^\s*(benchmark|log): (.*)$")   # a job block's benchmark and log paths
RUN_WALL_FIELD = 3      # the wall seconds: the 4th field of the solver's DONE line
STATS = re.compile(r"^Job stats:\s*\n\s*job\s+count\s*\n[-\s]+\n((?:\s*\w+\s+\d+\s*\n)+)", re.M)
NOTHING = "Nothing to be done"


ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))   # the repository


class UnreadablePlan(ValueError):
    """Snakemake's dry-run text is not in the form `parse` reads (its wording changed?)."""


def dry_run(target, configfile=None, pending=False):
    """The text (stdout + stderr) of `snakemake TARGET -n`: in an empty working directory (the whole target, as
    from a clean clone: optional inputs such as results/regime_map.md are absent), or with `pending` in the
    current one (what is left to run here)."""
    configfile = os.path.abspath(configfile or os.path.join(ROOT, "config", "config.yaml"))
    cmd = [sys.executable, "-m", "snakemake", target, "-n", "--cores", "2", "-s", os.path.join(ROOT, "Snakefile"),
           "--configfile", configfile]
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
    """[(rule, resources dict)] of every job block of a dry-run text ("rule NAME:" ... "resources: k=v, ...");
    a block's "benchmark:" and "log:" paths, where it has them, are kept in the dict. Raises UnreadablePlan
    unless the blocks read account for every job of the text's job-stats table (or the
    text says there is nothing to be done): a changed wording must not read as 0 core-hours."""
    jobs, rule, paths = [], None, {}
    for line in text.splitlines():
        m = JOB.match(line)
        if m:
            rule, paths = m.group(1), {}
            continue
        m = PATHS.match(line)
        if m and rule:
            paths[m.group(1)] = m.group(2).strip()
            continue
        m = RESOURCES.match(line)
        if m and rule:
            res = dict(kv.split("=", 1) for kv in m.group(1).split(", ") if "=" in kv)
            jobs.append((rule, {**res, **paths}))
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


def summarise(target, jobs, cores, configfile=None, speed=1.0):
    """One row of the estimate: jobs, core-hours, wall on `cores`; every run's estimate × `speed`, this machine's
    speed factor against the model's calibration (`analysis.study.probe`; 1: the calibration day's machine)."""
    costed = [(r, speed * float(res["est_core_s"])) for r, res in jobs if "est_core_s" in res]
    other = [(r, float(res.get("runtime", 0))) for r, res in jobs if "est_core_s" not in res]
    core_s = sum(s for _, s in costed)
    longest = max((s for _, s in costed), default=0.0)
    return {"target": target, "config": os.path.relpath(configfile, ROOT) if configfile else "config/config.yaml", "jobs": len(jobs),
            "runs costed": len(costed), "core-hours": round(core_s / 3600, 2),
            f"wall h on {cores} cores": round(max(core_s / cores, longest) / 3600, 2),
            "longest run h": round(longest / 3600, 2),
            "other jobs (request ≤ min)": f"{len(other)} (≤ {sum(m for _, m in other):.0f})",
            **({"speed factor": round(speed, 2)} if speed != 1.0 else {})}


def benchmark_seconds(path):
    """The wall seconds a Snakemake benchmark TSV recorded (column `s`, the median over its repeats)."""
    return float(pd.read_csv(path, sep="\t")["s"].median())


def job_seconds(res, workdir):
    """The wall seconds a job took in `workdir`: its benchmark file's, else (a rule without `benchmark:`) the
    solver's "done after ..., S s wall" line in its log; None when it has not run there."""
    for key, read in (("benchmark", benchmark_seconds), ("log", _log_wall)):
        path = os.path.join(workdir, res[key]) if key in res else None
        if path and os.path.exists(path):
            got = read(path)
            if got is not None:
                return got
    return None


def done_pattern(fmt=DONE):
    """A regex of the solver's printf-style DONE line with every field a group: built from the format string
    itself, so that a reworded line is still read (a hand-written copy would silently stop matching)."""
    parts = re.split(r"(%[-+ #0-9.]*[sdfg])", fmt)
    field = {"s": r"(.*?)", "d": r"([-+]?\d+)"}
    return re.compile("".join(field.get(x[-1], r"([-+]?[\d.]+(?:[eE][-+]?\d+)?)") if i % 2 else re.escape(x)
                              for i, x in enumerate(parts)) + "$", re.M)


DONE_LINE = done_pattern()


def _log_wall(path):
    """The wall seconds of the solver's DONE line in a job's log; None when the run has not finished."""
    with open(path) as fh:
        m = DONE_LINE.search(fh.read())
    return float(m.group(RUN_WALL_FIELD + 1)) if m else None


TIER_SIZE = re.compile(r"_n~(\d+)(?:_offset~\d+)?\.\w+$")    # a tier run's grid size, in its benchmark/log name


def job_size(rule, res):
    """The grid size of a tier run job (`resolved_*` rules: the n~N of its file names), else "other"."""
    m = TIER_SIZE.search(res.get("benchmark", res.get("log", ""))) if rule.startswith("resolved_") else None
    return int(m.group(1)) if m else "other"


def measured(jobs, workdir, by="rule", before=None):
    """The estimate beside the measurement, per rule (by="rule") or per tier grid size (by="size", `job_size`) and
    in total: for every costed job of `jobs` (a plan of the whole target) that ran in `workdir` (`job_seconds`),
    its estimated and measured seconds. Ratios are measured / estimated: of the sums, and the median, min and max
    over the jobs. Jobs not yet run are counted. before: an epoch time; jobs whose benchmark (or log) was written
    later are left out as not measured (to keep only the part of a run that had the machine to itself)."""
    def got(res):
        path = os.path.join(workdir, res.get("benchmark", res.get("log", "")))
        if before is not None and (not os.path.exists(path) or os.path.getmtime(path) > before):
            return None
        return job_seconds(res, workdir)
    rows = [(rule if by == "rule" else job_size(rule, res), float(res["est_core_s"]), got(res))
            for rule, res in jobs if "est_core_s" in res]
    df = pd.DataFrame(rows, columns=["rule", "est", "got"])
    out = []
    for rule, g in list(df.groupby("rule", sort=False)) + [("total", df)]:
        ran = g.dropna(subset=["got"])
        ratio = ran["got"] / ran["est"].clip(lower=1.0)
        out.append({by: rule, "jobs": len(g), "measured jobs": len(ran),
                    "estimated core-h": round(ran["est"].sum() / 3600, 3),
                    "measured core-h": round(ran["got"].sum() / 3600, 3),
                    "measured / estimated": round(ran["got"].sum() / max(ran["est"].sum(), 1.0), 2),
                    "per job: median (min–max)": (f"{ratio.median():.2f} ({ratio.min():.2f}–{ratio.max():.2f})"
                                                  if len(ran) else "")})
    return out


STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]", re.M)


def log_span(path):
    """Seconds from the first to the last timestamp of a Snakemake log (its wall time, start to finish)."""
    with open(path) as fh:
        stamps = [pd.to_datetime(m, format="%a %b %d %H:%M:%S %Y") for m in STAMP.findall(fh.read())]
    if len(stamps) < 2:
        raise ValueError(f"{path}: fewer than two timestamps; not a Snakemake run log")
    return (stamps[-1] - stamps[0]).total_seconds()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("targets", nargs="*", default=["all"])
    ap.add_argument("--configfile", default=None)
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--pending", action="store_true", help="only the jobs not yet done here (a dry run in the current "
                    "directory instead of an empty one)")
    ap.add_argument("--measured", metavar="DIR", help="beside the estimate, what the benchmarks of a run in DIR "
                    "measured (per rule and in total), and the wall time of DIR's newest Snakemake log")
    ap.add_argument("--by", choices=["rule", "size"], default="rule",
                    help="group --measured per rule, or per tier grid size (every other job: other)")
    ap.add_argument("--before", metavar="TIME", help="with --measured: only jobs written before TIME (ISO, e.g. "
                    "2026-12-24T05:35): the part of a run that had the machine to itself")
    ap.add_argument("--probe", action="store_true", help="first time the model's calibration run on this machine "
                    "(analysis.study.probe, a few seconds) and scale every estimate by its speed factor")
    a = ap.parse_args(argv)
    speed = 1.0
    if a.probe:
        speed = probe.reading()["speed_factor"]
    before = pd.Timestamp(a.before).timestamp() if a.before else None
    try:
        plans = {t: plan(t, a.configfile, a.pending) for t in a.targets}
    except UnreadablePlan as e:
        raise SystemExit(f"analysis.study.budget: {e}") from None
    print(pd.DataFrame([summarise(t, j, a.cores, a.configfile, speed)
                        for t, j in plans.items()]).to_markdown(index=False))
    if a.measured:
        for t, jobs in plans.items():
            print(f"\n{t}, measured in {a.measured}:\n")
            print(pd.DataFrame(measured(jobs, a.measured, a.by, before)).to_markdown(index=False))
        reading = os.path.join(a.measured, probe.PROBE_FILE)
        if os.path.exists(reading):
            print(f"\n{probe.sentence(reading)}")
        logs = sorted(glob.glob(os.path.join(a.measured, ".snakemake", "log", "*.snakemake.log")))
        if logs:
            print(f"\nwall time of {os.path.relpath(logs[-1], a.measured)}: {log_span(logs[-1]) / 3600:.2f} h")


if __name__ == "__main__":
    main()
