"""The report's markdown sections (results/report.md, resolved.md, regime_map.md) as HTML pages for
`snakemake --report`: that report shows HTML, images and PDFs, but offers any other file (markdown, CSV) only as
a download. The markdown is the subset the report code writes: ATX headings, pipe tables (`to_markdown` and
`claims.markdown`, with `\\|` inside cells), `- ` lists, paragraphs, images, code spans, links, `**bold**` and
`*emphasis*`. A page does not embed its figures (each is an entry of the report with its own caption): Chromium
refuses an iframe's data: URL above 2 MB, which the figures of a whole report.md exceed.

`page(md, title)`: a standalone HTML page. `claims_markdown(md)`: the claims sections of report.md (the claims
decided at the default tier, and the claims at both tiers when the resolved tier is in it). `front_table(md)`:
the verdicts as a compact HTML table for the report's front page (workflow/report/workflow.rst).
"""
import html
import re

CSS = """body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;font-size:14px;line-height:1.45;color:#1f2933;
background:#fff;margin:1.5em auto;max-width:1200px;padding:0 1em}
h1{font-size:1.6em}h2{font-size:1.3em;border-bottom:1px solid #ccd;padding-bottom:.2em;margin-top:1.6em}h3{font-size:1.1em}
code{background:#f1f3f5;padding:0 .2em;border-radius:3px;font-size:.92em}
.table{overflow-x:auto;margin:.8em 0}table{border-collapse:collapse;font-size:12.5px}
th,td{border:1px solid #d0d5dd;padding:.25em .5em;vertical-align:top}th{background:#eef1f5;text-align:left}
tr:nth-child(even) td{background:#fafbfc}p.figure{color:#52606d;font-style:italic}"""
# inline, so that the front page's table (inside Snakemake's own page) is coloured too
VERDICT_STYLE = {"supported": "color:#12b76a;font-weight:600", "contradicted": "color:#f04438;font-weight:600",
                 "unresolved": "color:#98a2b3"}
_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
_ITEM = re.compile(r"^\s*[-*+]\s+(.*)$")
_IMAGE_LINE = re.compile(r"^!\[([^\]]*)\]\(([^)\s]+)\)$")
_CELL_SPLIT = re.compile(r"(?<!\\)\|")


def inline(text):
    """One line of markdown text -> HTML (escaped; code spans are kept verbatim)."""
    codes = []

    def keep(m):
        codes.append(f"<code>{html.escape(m.group(1).replace(chr(92) + '|', '|'))}</code>")
        return f"\x00{len(codes) - 1}\x00"

    s = html.escape(re.sub(r"`([^`]+)`", keep, text), quote=False)
    s = re.sub(r"!\[([^\]]*)\]\(([^)\s]+)\)", lambda m: figure_note(m.group(1), m.group(2), "span", escaped=True), s)
    s = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", r'<a href="\2">\1</a>', s)
    s = re.sub(r"(?<![\w*])\*\*(?=\S)(.+?)(?<=\S)\*\*(?![\w*])", r"<strong>\1</strong>", s)
    s = re.sub(r"(?<![\w*])\*(?=[^\s*])(.+?)(?<=[^\s*])\*(?![\w*])", r"<em>\1</em>", s)
    s = s.replace("\\|", "|")
    return re.sub("\x00(\\d+)\x00", lambda m: codes[int(m.group(1))], s)


def figure_note(alt, src, tag="p", escaped=False):
    """Where a figure of the markdown stands: its file name (the figure is its own entry of the report)."""
    esc = (lambda t: t) if escaped else html.escape
    name = src.rsplit("/", 1)[-1]
    return (f'<{tag} class="figure">Figure <code>{esc(name)}</code> ({esc(alt)}): its own entry in this report, '
            f"with its caption.</{tag}>")


def _cells(line):
    line = line.strip()
    line = line[1:] if line.startswith("|") else line
    line = line[:-1] if line.endswith("|") and not line.endswith("\\|") else line
    return [c.strip() for c in _CELL_SPLIT.split(line)]


def parse_table(lines):
    """Pipe-table lines -> (header cells, alignments, body rows); cells still markdown."""
    header = _cells(lines[0])
    rows, align = lines[1:], [None] * len(header)
    if rows and re.fullmatch(r"\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?", rows[0].strip()):
        spec = _cells(rows[0])
        align = [("center" if s.startswith(":") and s.endswith(":") else "right" if s.endswith(":") else
                  "left" if s.startswith(":") else None) for s in spec] + [None] * len(header)
        rows = rows[1:]
    return header, align[:len(header)], [_cells(r) for r in rows]


def _verdict_cell(cell):
    style = VERDICT_STYLE.get(cell.split(" ")[0])
    return f'<span style="{style}">{inline(cell)}</span>' if style else inline(cell)


def table_html(header, align, rows, cls="table"):
    def cell(tag, text, a):
        style = f' style="text-align:{a}"' if a else ""
        return f"<{tag}{style}>{_verdict_cell(text)}</{tag}>"

    head = "<tr>" + "".join(cell("th", h, a) for h, a in zip(header, align)) + "</tr>"
    body = "".join("<tr>" + "".join(cell("td", c, a) for c, a in zip(r, align)) + "</tr>" for r in rows)
    return f'<div class="{cls}"><table><thead>{head}</thead><tbody>{body}</tbody></table></div>'


def to_html(md):
    """Markdown (the report's subset) -> an HTML body."""
    out, para, items = [], [], []

    def flush():
        if para:
            out.append("<p>" + inline(" ".join(para)) + "</p>")
            para.clear()
        if items:
            out.append("<ul>" + "".join(f"<li>{inline(i)}</li>" for i in items) + "</ul>")
            items.clear()

    lines = md.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if stripped.startswith("```"):
            flush()
            j = i + 1
            while j < len(lines) and not lines[j].strip().startswith("```"):
                j += 1
            out.append("<pre>" + html.escape("\n".join(lines[i + 1:j])) + "</pre>")
            i = j + 1
            continue
        if stripped.startswith("|"):
            flush()
            j = i
            while j < len(lines) and lines[j].strip().startswith("|"):
                j += 1
            out.append(table_html(*parse_table(lines[i:j])))
            i = j
            continue
        if not stripped:
            flush()
        elif m := _HEADING.match(stripped):
            flush()
            level, title = len(m.group(1)), m.group(2)
            slug = re.sub(r"[^a-z0-9]+", "-", re.sub(r"`", "", title.lower())).strip("-")
            out.append(f'<h{level} id="{slug}">{inline(title)}</h{level}>')
        elif m := _IMAGE_LINE.match(stripped):
            flush()
            out.append(figure_note(m.group(1), m.group(2)))
        elif m := _ITEM.match(line):
            if para:
                flush()
            items.append(m.group(1))
        elif items:
            items[-1] += " " + stripped            # a lazy continuation line of the item
        else:
            para.append(stripped)
        i += 1
    flush()
    return "\n".join(out)


def page(md, title):
    """A standalone HTML page of markdown `md`."""
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
            f"<style>{CSS}</style></head>\n<body>\n{to_html(md)}\n</body></html>\n")


def section(md, heading):
    """The block of `md` from the heading line starting with `heading` (e.g. "## The paper's claims") to the next
    heading of the same or a higher level; "" when there is none."""
    lines = md.splitlines()
    level = len(heading) - len(heading.lstrip("#"))
    for i, line in enumerate(lines):
        if line.startswith(heading):
            j = i + 1
            while j < len(lines):
                m = _HEADING.match(lines[j])
                if m and len(m.group(1)) <= level:
                    break
                j += 1
            return "\n".join(lines[i:j]).strip()
    return ""


CLAIMS = "## The paper's claims"
BOTH_TIERS = "### The claims at both tiers"


def claims_markdown(md):
    """The claims of report.md: decided at the default tier (statement, rule, verdict, deciding numbers), and at
    both tiers when report.md holds the resolved tier's section."""
    return "\n\n".join(s for s in (section(md, CLAIMS), section(md, BOTH_TIERS)) if s) + "\n"


def _first_table(block):
    lines = [l for l in block.splitlines() if l.strip().startswith("|")]
    return parse_table(lines) if lines else None


def front_table(md):
    """The verdicts for the front page: claim and verdict per tier (the claims at both tiers when the resolved
    tier is in report.md, else the default tier's claim and verdict columns), as a compact HTML table; "" when
    report.md holds no claims table."""
    both = _first_table(section(md, BOTH_TIERS))
    if both:
        header, align, rows = both
    else:
        found = _first_table(section(md, CLAIMS))
        if not found:
            return ""
        h, _, r = found
        keep = [h.index("claim"), h.index("verdict")]
        header, align, rows = ["claim", "verdict"], [None, None], [[row[k] for k in keep] for row in r]
    return (f'<div class="heartpump-claims" style="overflow-x:auto;font-size:0.85em">'
            f"{table_html(header, align, rows, cls='claims')}</div>\n")


def write(md_path, html_path, title):
    """results/<section>.md -> its HTML page."""
    with open(md_path) as fh:
        md = fh.read()
    with open(html_path, "w") as fh:
        fh.write(page(md, title))
