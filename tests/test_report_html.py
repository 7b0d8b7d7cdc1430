"""The report's markdown sections as HTML pages for `snakemake --report` (analysis/verdicts/report_html.py)."""
from analysis.verdicts import report_html as rh

REPORT = """# heartpump report

Means carry `error_u_star`; U* = U/(d f), U*(t) at the section.

## The paper's claims, decided from the data

Each claim is a rule.

| claim | statement | rule | verdict | deciding |
|---|---|---|---|---|
| a-signed | D = 100 gives the most | \\|mean U*(D=100)\\| > x | unresolved | Wo=1: U*(100)=-0.7 |
| g-remains | backflow remains | backflow >= 0.05 | supported | Wo=0.1: 1 [for] |

## The resolved tier (`snakemake resolved`)

![resolved](figures/mean_ustar_vs_wo_resolved.png)

### The claims at both tiers

| claim     | default    | resolved Wo <= 3 |
|:----------|:-----------|:-----------------|
| a-signed  | unresolved | contradicted     |
| g-remains | supported  | — (no tier runs) |

At Wo <= 3 the resolved tier changes 1 of the 1 verdicts it can test.

### What would decide the claims still open

| claim | runs |
|---|---|

## Measured trends against the paper's claims

- *Paper: D = 100 gives the most bulk flow.* Largest mean U* per Wo
  *Paper: a non-linear dependence.*
- Leakage: at most 0.1 %.
"""


def test_page_renders_the_report_subset():
    page = rh.page(REPORT, "t")
    assert page.startswith("<!DOCTYPE html>") and "<title>t</title>" in page
    assert '<h2 id="the-paper-s-claims-decided-from-the-data">' in page
    assert "<td>|mean U*(D=100)| &gt; x</td>" in page                  # escaped pipes stay in their cell
    assert page.count("<tr>") == 3 + 3 + 1                              # header + rows of the three tables
    assert "U* = U/(d f), U*(t)" in page                               # a U* is no emphasis
    assert "<em>Paper: D = 100 gives the most bulk flow.</em>" in page
    assert "<li><em>Paper: D = 100 gives the most bulk flow.</em> Largest mean U* per Wo " \
           "<em>Paper: a non-linear dependence.</em></li>" in page      # the lazy continuation line
    assert "<code>error_u_star</code>" in page
    # figures are named, not embedded (each is its own entry of the report; an iframe's data: URL has a limit)
    assert "mean_ustar_vs_wo_resolved.png" in page and "<img" not in page and "base64" not in page


def test_claims_markdown_takes_both_claims_sections():
    md = rh.claims_markdown(REPORT)
    assert md.startswith("## The paper's claims") and "### The claims at both tiers" in md
    assert "changes 1 of the 1" in md
    assert "The resolved tier" not in md and "What would decide" not in md and "Measured trends" not in md


def test_front_table_prefers_both_tiers_and_falls_back_to_the_verdict_column():
    both = rh.front_table(REPORT)
    assert "resolved Wo &lt;= 3" in both and "contradicted" in both and "statement" not in both
    assert rh.VERDICT_STYLE["contradicted"] in both
    one = rh.front_table(REPORT.replace("### The claims at both tiers", "### Other"))
    assert "<th>claim</th><th>verdict</th>" in one and "backflow remains" not in one and "supported" in one
    assert rh.front_table("# no claims here\n") == ""


def test_section_ends_at_the_next_heading_of_its_level():
    assert rh.section(REPORT, "## The resolved tier").endswith("| claim | runs |\n|---|---|")
    assert rh.section(REPORT, "## Nothing") == ""
