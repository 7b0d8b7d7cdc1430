"""The README's generated results block (analysis/verdicts/readme_results.py): every word about the study and every verdict
from the tables it quotes, never typed, never quoted from a stale report."""
import re

import numpy as np
import pandas as pd
import pytest

from analysis.verdicts import tiers
from analysis.verdicts import claims

from analysis.verdicts.readme_results import BEGIN, END, block
from analysis.verdicts.report import claims_section
from analysis.verdicts.tier_report import tiers_table

COMMIT = "0123456789abcdef0123456789abcdef01234567"


def default_table(commit=COMMIT):
    rows = []
    for Wo, periodic in ((0.1, 1), (1.0, 1), (30.0, 0)):
        for D, m in ((0.1, -0.04), (100.0, 0.13)):
            rows.append({"variant": "base", "D": D, "Wo": Wo, "stiffness": 1.0, "N": 128, "mean_u_star": m + Wo / 100,
                         "error_u_star": 0.03 if Wo < 30 else np.nan, "stat_error_u_star": 0.001 if periodic else 0.2,
                         "periodic_tolerance_met": periodic, "reproducible": (0 if D == 0.1 else 1) if Wo >= 30 else -1,
                         "stat_method": "periodic residual" if periodic else "batch_means (batch 6 beats, 5 batches)",
                         "beats_in_mean": 2 if periodic else 30, "box_height": 0.5, "git_commit": commit})
    return pd.DataFrame(rows)


def tier_table(commit=COMMIT):
    rows = [{"variant": "base", "D": D, "Wo": Wo, "stiffness": 1.0, "N": 256, "levels": "128/256",
             "mean_u_star": m, "error_u_star": 0.005, "stat_error_u_star": 0.001, "reproducible": -1,
             "periodic_tolerance_met": 0 if (D, Wo) == (0.1, 1.0) else 1,
             "stat_method": "decay of the beat means (Aitken)" if (D, Wo) == (0.1, 1.0) else "periodic residual",
             "beats_in_mean": 1, "box_height": 0.625, "git_commit": commit}
            for (D, Wo), m in {(0.1, 0.1): 0.005, (100.0, 0.1): 0.12, (0.1, 1.0): 0.004, (100.0, 1.0): 0.13}.items()]
    return pd.DataFrame(rows)


def report_of(df, tier=None):
    """A report written by the report's own functions from these tables (a fresh one)."""
    text = "\n".join(["# heartpump report", ""] + claims_section(df))
    if tier is not None:
        v = tiers.verdicts(df, tier)
        text += "\n".join(["## The resolved tier (`snakemake resolved`)", "", "### The claims at both tiers", "",
                           tiers_table(v), "", tiers.changed_sentence(v), "", "Deciding numbers at the resolved "
                           "tier:", ""])
    return text + "\n## Statistics where the flow is not periodic\n\nx\n"


def markdown_rows(text, first_header):
    """{first cell: [cells]} of the markdown table in `text` whose header starts with `first_header`."""
    lines = text.splitlines()
    i = next(k for k, l in enumerate(lines) if l.startswith(f"| {first_header}"))
    out = {}
    for l in lines[i + 2:]:
        if not l.startswith("|"):
            break
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", l.strip("|"))]
        out[cells[0]] = cells[1:]
    return out


def test_means_flags_and_the_words_about_the_study_come_from_the_tables():
    df = default_table()
    text = block(df, report_of(df))
    assert text.startswith(BEGIN) and text.endswith(END)
    assert "| 1 | -0.030 ± 0.030 | +0.140 ± 0.030 |" in text
    assert "+0.260 ± 0.200‡*†" in text and "+0.430 ± 0.200‡*" in text
    # the beats of the batch means and the box: the table's, not typed (the shipped study: 20 beats, 0.625)
    assert "* not periodic (batch-means interval (batch 6 beats, 5 batches) over 30 beats)" in text
    assert "over 20 beats" not in text and "N = 128, box height 0.5 (grid.height)" in text
    assert "fitted box" not in text
    assert "Wo = 30: 1 of 2 are not reproducible." in text
    periodic = df[df.Wo < 30]
    assert "not periodic" not in block(periodic, report_of(periodic))           # no * in the table: no * legend


def test_a_non_periodic_tier_run_gets_its_star():
    df, tier = default_table(), tier_table()
    text = block(df, report_of(df, tier), tier)
    tier_part = text[text.index("The resolved tier"):]
    assert "+0.004 ± 0.005*" in tier_part and "+0.005 ± 0.005 |" in tier_part
    assert "* not periodic (decay of the beat means (Aitken) over 1 beat)" in tier_part
    assert "N = 128/256, box height 0.625 (grid.height)" in tier_part


def test_an_open_tier_point_shows_no_error_and_names_the_run_that_leaves_it_open():
    """A resolved point whose error is unknown (a level's run without a statistical error) is shown '?§', not the
    finest level's statistical error as if it were the whole error (the former '± 0.000‡'), and the legend names
    the run."""
    df, tier = default_table(), tier_table()
    tier.loc[(tier.D == 0.1) & (tier.Wo == 0.1), ["error_u_star", "stat_error_u_star"]] = [np.nan, 0.00005]
    tier["unknown_runs"] = np.where((tier.D == 0.1) & (tier.Wo == 0.1), "N=128 offset 3", "")
    text = block(df, report_of(df, tier), tier)
    tier_part = text[text.index("The resolved tier"):]
    assert "+0.005 ± ?§" in tier_part and "0.000‡" not in tier_part
    assert "§ open, error unknown" in tier_part and "D=0.1 Wo=0.1 (N=128 offset 3)" in tier_part


def test_the_verdicts_in_the_block_are_a_fresh_evaluation_of_the_tables():
    df, tier = default_table(), tier_table()
    text = block(df, report_of(df, tier), tier)
    got = markdown_rows(text[text.index("The paper's claims at both tiers"):], "claim")
    # against the rule engine on each regime's rows, selected here (not through tiers.verdicts)
    fresh = {name: claims.evaluate(t).set_index("claim").verdict
             for name, t in (("all", df), ("low", df[df.Wo <= 3]), ("high", df[df.Wo >= 10]),
                             ("resolved", tier[tier.Wo <= 3]))}
    assert set(got) == set(fresh["all"].index)
    for c, cells in got.items():
        assert cells[:3] == [fresh["all"][c], fresh["low"][c], fresh["high"][c]], c
    # and by hand, for the claim these tables are built to decide: D = 100 leads by 0.17 against errors
    # 0.03 + 0.03 (default, Wo = 0.1 and 1), by 0.115 / 0.126 against 0.01 (tier); Wo = 30 has no error
    assert got["a-signed"] == ["unresolved", "supported", "unresolved", "supported"]
    assert fresh["resolved"]["a-signed"] == "supported"
    # without the tier: the claims table of claims.evaluate on the default table
    got = markdown_rows(block(df, report_of(df)), "claim")
    fresh = claims.evaluate(df).set_index("claim")
    assert {c: cells[2] for c, cells in got.items()} == fresh.verdict.to_dict()


@pytest.mark.parametrize("with_tier,where", [(False, "## The paper's claims"), (True, "## The paper's claims"),
                                            (True, "### The claims at both tiers")])
def test_a_report_older_than_its_tables_is_refused(with_tier, where):
    """A verdict in the report that the tables no longer give (here: one flipped) is never quoted."""
    df, tier = default_table(), tier_table() if with_tier else None
    report = report_of(df, tier)
    i = report.index(where)
    stale = report[:i] + report[i:].replace("| unresolved ", "| supported ", 1)
    assert stale != report
    with pytest.raises(SystemExit, match="stale report"):
        block(df, stale, tier)


def test_the_block_names_the_commit_of_the_runs_and_says_when_they_disagree():
    df, tier = default_table(), tier_table()
    assert f"Every quoted run (10 table rows) was made at commit `{COMMIT}`." in block(df, report_of(df, tier), tier)
    mixed = tier_table("fedcba9876543210fedcba9876543210fedcba98-dirty")
    text = block(df, report_of(df, mixed), mixed)
    assert (f"The quoted runs disagree on the commit they were made at: `{COMMIT}` (6 rows), "
            "`fedcba9876543210fedcba9876543210fedcba98-dirty` (4 rows).") in text
    assert "not recorded" in block(df.drop(columns="git_commit"), report_of(df))


def test_the_replicate_count_stands_with_the_table_it_counts():
    """The default study's second realisations are counted under the default table (they are its Wo >= 10
    points), not after the resolved tier's, and the sentence names where they are."""
    df, tier = default_table(), tier_table()
    text = block(df, report_of(df, tier), tier)
    sentence = "Second realisations (from a perturbed wall) of this table's points at Wo = 30: 1 of 2 are not reproducible."
    assert sentence in text
    assert text.index(sentence) < text.index("The resolved tier (`snakemake resolved`")
