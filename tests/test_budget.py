"""analysis.budget reads Snakemake's dry-run text: on a recorded one (Snakemake 9.27.1, `snakemake resolved -n` of
config/smoke.yaml in an empty directory, tests/data/dryrun_smoke_resolved.txt), and loudly on text it cannot read."""
import os

import pytest

from analysis import budget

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
    with pytest.raises(SystemExit, match="analysis.budget: cannot read the Snakemake dry run"):
        budget.main(["resolved"])
