"""analysis.study.budget reads Snakemake's dry-run text: on a recorded one (Snakemake 9.27.1, `snakemake resolved -n` of
config/smoke.yaml in an empty directory, tests/data/dryrun_smoke_resolved.txt), and loudly on text it cannot read."""
import os

import pytest

from analysis.study import budget

RECORDED = os.path.join(os.path.dirname(__file__), "data", "dryrun_smoke_resolved.txt")


@pytest.fixture
def text():
    with open(RECORDED) as fh:
        return fh.read()


def test_recorded_dry_run_is_read_job_by_job(text):
    jobs = budget.parse(text)
    counts = {r: sum(1 for x, _ in jobs if x == r) for r, _ in jobs}
    assert counts == {"convergence_run": 5, "resolved_run": 5, "resolved_square_run": 4, "simulate": 7,
                      "simulate_variant": 4, "convergence_table": 1, "reduce": 1, "resolved_table": 1, "resolved": 1}
    assert len(jobs) == 29                                       # grouped `simulate` jobs (indented) included
    s = budget.summarise("resolved", jobs, 2)
    assert s["runs costed"] == 25 and s["jobs"] == 29
    assert sum(float(r["est_core_s"]) for _, r in jobs if "est_core_s" in r) == 56.0
    assert s["other jobs (request ≤ min)"] == "4 (≤ 45)"


@pytest.mark.parametrize("old,new", [("rule ", "job "),               # the job blocks' wording
                                     ("resources: ", "resources = "),  # the resources line's wording
                                     ("Job stats:", "Jobs:")])          # the job-stats table's title
def test_a_changed_wording_fails_loudly_instead_of_reading_zero(text, old, new):
    with pytest.raises(budget.UnreadablePlan, match="cannot read the Snakemake dry run"):
        budget.parse(text.replace(old, new))


def test_a_job_block_without_resources_is_not_dropped_silently(text):
    i = text.index("    resources: tmpdir=/tmp, runtime=11, est_core_s=")
    with pytest.raises(budget.UnreadablePlan, match="resolved_run|convergence_run|simulate"):
        budget.parse(text[:i] + text[text.index("\n", i) + 1:])


def test_nothing_to_be_done_is_an_empty_plan():
    assert budget.parse("Building DAG of jobs...\nNothing to be done (all requested files are present and up to "
                        "date).\n") == []


def test_the_command_exits_with_the_reason(monkeypatch):
    monkeypatch.setattr(budget, "dry_run", lambda *a, **k: "Building DAG of jobs...\nsomething else entirely\n")
    with pytest.raises(SystemExit, match="analysis.study.budget: cannot read the Snakemake dry run"):
        budget.main(["resolved"])


def _bench(root, path, seconds):
    full = root / path
    full.parent.mkdir(parents=True, exist_ok=True)
    full.write_text("s\th:m:s\tmax_rss\n" + f"{seconds}\t0:00:00\t1.0\n")


def test_every_costed_job_keeps_its_benchmark_or_log_path(text):
    jobs = budget.parse(text)
    assert all("log" in r for _, r in jobs if "est_core_s" in r)
    assert {x for x, r in jobs if "est_core_s" in r and "benchmark" not in r} == {"convergence_run"}
    resolved = [r for x, r in jobs if x == "resolved_run"]
    assert {r["benchmark"] for r in resolved} >= {"results/benchmarks/resolved/D~100.0_Wo~1.0_n~48.tsv",
                                                  "results/benchmarks/resolved/D~0.1_Wo~1.0_n~96.tsv"}


def test_measured_sets_each_benchmark_beside_its_estimate(text, tmp_path):
    jobs = budget.parse(text)
    runs = [r for x, r in jobs if x == "resolved_run"]
    for r, factor in zip(runs[:2], (2.0, 4.0)):                  # two of the five jobs ran, at 2x and 4x
        _bench(tmp_path, r["benchmark"], factor * float(r["est_core_s"]))
    rows = {row["rule"]: row for row in budget.measured(jobs, str(tmp_path))}
    row = rows["resolved_run"]
    assert row["jobs"] == 5 and row["measured jobs"] == 2
    est = sum(float(r["est_core_s"]) for r in runs[:2])
    assert row["measured / estimated"] == round((2 * float(runs[0]["est_core_s"]) + 4 * float(runs[1]["est_core_s"]))
                                                / est, 2)
    assert row["per job: median (min–max)"] == "3.00 (2.00–4.00)"
    assert rows["simulate"]["measured jobs"] == 0 and rows["total"]["measured jobs"] == 2
    assert rows["total"]["jobs"] == 25
    conv = next(r for x, r in jobs if x == "convergence_run")   # no benchmark: the solver's log line counts
    (tmp_path / conv["log"]).parent.mkdir(parents=True)
    (tmp_path / conv["log"]).write_text("INFO racetrack: step 10/20\nINFO racetrack: done after 57 steps (t = 11), "
                                        "29.77 s wall (first step 2.19 s), 0.484 ms/step; stop: t_end\n")
    rows = {row["rule"]: row for row in budget.measured(jobs, str(tmp_path))}
    assert rows["convergence_run"]["measured jobs"] == 1 and rows["convergence_run"]["measured core-h"] == 0.008


def test_log_span_is_first_to_last_timestamp(tmp_path):
    log = tmp_path / "x.snakemake.log"
    log.write_text("Assuming unrestricted shared filesystem usage.\n[Sun Dec 20 05:46:56 2026]\nrule simulate:\n"
                   "[Sun Dec 20 06:10:00 2026]\nFinished job 3.\n[Sun Dec 20 08:01:26 2026]\nComplete log(s): x\n")
    assert budget.log_span(str(log)) == 2 * 3600 + 14 * 60 + 30
    log.write_text("no stamps here\n")
    with pytest.raises(ValueError, match="not a Snakemake run log"):
        budget.log_span(str(log))


def test_the_wall_is_read_from_the_solvers_own_done_line(tmp_path):
    """The log reader follows the solver's DONE format (not a hand copy of its wording): a line the solver's
    logger writes is read back, a run that has not finished gives None, and a planted wording the format does
    not produce is not taken for a finished run."""
    import logging
    from solver.simulation import DONE
    log = tmp_path / "run.log"
    logger = logging.getLogger("heartpump-test-done")
    h = logging.FileHandler(log)
    h.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    logger.addHandler(h)
    logger.setLevel(logging.INFO)
    logger.info("racetrack: step 10/20 (t = 0.5), 41.2 steps/s, ETA 3 s")
    h.flush()
    assert budget._log_wall(str(log)) is None                          # still running
    logger.info(DONE, "racetrack", 5700, 11.0, 1234.56, 2.19, 0.484, "periodic")
    h.close()
    logger.removeHandler(h)
    assert budget._log_wall(str(log)) == 1234.56
    (tmp_path / "old.log").write_text("INFO racetrack: finished 57 steps, 29.77 s wall\n")
    assert budget._log_wall(str(tmp_path / "old.log")) is None
    reworded = "%s: finished (%d steps, t = %.5g) in %.2f s wall; first step %.2f s; %.3f ms/step (%s)"
    m = budget.done_pattern(reworded).search("INFO ellipse: finished (12 steps, t = 1) in 3.5 s wall; first step "
                                             "0.1 s; 0.3 ms/step (t_end reached)")
    assert float(m.group(budget.RUN_WALL_FIELD + 1)) == 3.5


def test_measured_by_size_groups_the_tier_runs_by_n_and_drops_late_jobs(text, tmp_path):
    """by="size": tier runs per grid size (the n~N of their files), every other job "other"; `before` leaves out a
    job written later (as if something else ran beside it): it counts as not measured."""
    jobs = budget.parse(text)
    runs = {r["benchmark"]: r for x, r in jobs if x == "resolved_run"}
    n48 = runs["results/benchmarks/resolved/D~100.0_Wo~1.0_n~48.tsv"]
    n96 = runs["results/benchmarks/resolved/D~0.1_Wo~1.0_n~96.tsv"]
    _bench(tmp_path, n48["benchmark"], 3 * float(n48["est_core_s"]))
    _bench(tmp_path, n96["benchmark"], 2 * float(n96["est_core_s"]))
    rows = {row["size"]: row for row in budget.measured(jobs, str(tmp_path), by="size")}
    assert rows[48]["measured / estimated"] == 3.0 and rows[96]["measured / estimated"] == 2.0
    assert rows[96]["jobs"] == 4 and rows[96]["measured jobs"] == 1    # two tier points and the square's two at n~96
    assert "other" in rows and rows["other"]["measured jobs"] == 0
    os.utime(tmp_path / n96["benchmark"], (2e9, 2e9))                                # written "late"
    rows = {row["size"]: row for row in budget.measured(jobs, str(tmp_path), by="size", before=1.9e9)}
    assert rows[96]["measured jobs"] == 0 and rows[48]["measured jobs"] == 1
