"""The C program and heartpump's mirror over many beats and several D: the per-beat means, the state each code
settles into, and each remaining difference of the mirror measured alone (an attribution table).

    python -m analysis.peers.ciona_compare study --n 128 --run D:LABEL=PATH [--run ...] --out OUTDIR

Each `--run` names one run of the point with FHN diffusivity D: LABEL `C` for a C run directory, `mirror` for
heartpump's mirror (`ciona_compare mirror`), or a mirror variant's name (ciona_model.VARIANTS: the mirror with
that one difference of the C set). Every run is measured by the same functions (analysis/peers/ciona_measures.py)
over its own whole beats, cached as OUTDIR/measures/<D>_<LABEL>.json. Writes OUTDIR/ciona_study.md and .json:

* per beat: mean U* of every run of each D;
* settled state: each run's last-beat mean with its last beat-to-beat change as the error, and whether the C and
  the mirror agree within the sum of those changes;
* attribution (per D, at beat 2 and at the last beat all runs of that D cover): each variant's change of the mean
  against the mirror, beside the gap C − mirror; the sum of the single changes; `all` (every difference at once)
  and its residual against the C, also as a share of the C's value;
* fronts of beat 1: the contraction front (gap < 0.9 d) and the deep-occlusion front (gap < GAP_DEEP d), the same
  function for both codes, heartpump's FHN front (v >= 0.5), the wall closed without excitation (the
  0.9 d front's reach minus the deep front's), and the passive neck (ciona_measures.passive_neck: the smallest
  gap away from the contraction, with its station and time)."""
import json
import math
import os

import numpy as np

from analysis.peers import ciona_model as cm
from analysis.peers.ciona_measures import GAP_DEEP, GAP_FRONT, measures
from analysis.peers.ciona_read import BadInput, read_c, read_heartpump

C, MIRROR = "C", "mirror"
MEASURES_VERSION = 3        # bump when measures() gains or changes a key: older caches are measured again
ORDER = [C, MIRROR] + [v for v in cm.VARIANTS if v != "all"] + ["all"]


def split_entry(text, key, form):
    """'KEY:LABEL=PATH' -> (key(KEY), LABEL, PATH); BadInput naming the entry and `form` (an example) otherwise."""
    try:
        head, path = text.split("=", 1)
        k, label = head.split(":", 1)
        return key(k), label, path
    except ValueError:
        raise BadInput(f"--run {text!r}: expected {form}") from None


def parse_run(text):
    """'D:LABEL=PATH' -> (D, LABEL, PATH); BadInput naming the entry when it is not of that form."""
    D, label, path = split_entry(text, float, "D:LABEL=PATH (for example 100:C=c_n128_D100_b8)")
    if label not in ORDER:
        raise BadInput(f"--run {text!r}: label {label!r} is not one of {', '.join(ORDER)}")
    return D, label, path


def run_beats(fr):
    """Whole beats a run's frames cover (its last frame within 1.5 frame intervals of a beat's end)."""
    tb = fr.t * fr.f
    spacing = float(np.median(np.diff(tb))) if len(tb) > 1 else 1.0
    return int(math.floor(tb[-1] + 1.5 * spacing))


def measure(D, label, path, n, cache_dir):
    """The measures dict of one run (read from the cache when it is newer than the run and of MEASURES_VERSION)."""
    os.makedirs(cache_dir, exist_ok=True)
    cache = os.path.join(cache_dir, f"{D:g}_{label}.json")
    src = path if os.path.isfile(path) else os.path.join(path, "velv_valveless_test")
    if os.path.isfile(cache) and os.path.exists(src) and os.path.getmtime(cache) > os.path.getmtime(src):
        m = json.load(open(cache))
        if m.get("measures_version") == MEASURES_VERSION:
            return m
    fr = read_c(path, n, 1) if label == C else read_heartpump(path)
    beats = run_beats(fr)
    m = measures(fr, beats)
    m.update(beats=beats, path=path, D=D, label=label, measures_version=MEASURES_VERSION)
    with open(cache, "w") as fh:
        json.dump(m, fh)
    return m


def beat_mean(m, b):
    """Mean U* of beat b (1-based) of a run, or nan."""
    v = m["mean_u_star_beat"]
    return float(v[b - 1]) if 1 <= b <= len(v) and v[b - 1] is not None else math.nan


def settled(m):
    """(last whole beat, its mean, |its change from the beat before|)."""
    b = m["beats"]
    return b, beat_mean(m, b), abs(beat_mean(m, b) - beat_mean(m, b - 1)) if b >= 2 else math.nan


def attribution(runs):
    """runs: {label: measures} of one D. Rows (label, beat 2 mean, change vs mirror, last-beat mean, change)
    at the last beat every heartpump run and the C cover, then the sum of the single changes, and the gap and
    residual numbers. Returns (rows, last beat, summary dict)."""
    last = min(m["beats"] for m in runs.values())
    base = runs.get(MIRROR)
    rows = []
    for label in ORDER:
        if label not in runs:
            continue
        m = runs[label]
        b2, bl = beat_mean(m, 2), beat_mean(m, last)
        d2 = b2 - beat_mean(base, 2) if base and label not in (C, MIRROR) else math.nan
        dl = bl - beat_mean(base, last) if base and label not in (C, MIRROR) else math.nan
        rows.append({"run": label, "beat2": b2, "change2": d2, "last": bl, "change_last": dl})
    singles = [r for r in rows if r["run"] not in (C, MIRROR, "all")]
    summary = {"last_beat": last}
    if singles:
        summary.update(sum2=float(sum(r["change2"] for r in singles)),
                       sum_last=float(sum(r["change_last"] for r in singles)))
    if C in runs and base:
        for key, b in (("2", 2), ("last", last)):
            c = beat_mean(runs[C], b)
            summary[f"gap{key}"] = c - beat_mean(base, b)
            if "all" in runs:
                res = beat_mean(runs["all"], b) - c
                summary[f"residual{key}"] = res
                summary[f"residual{key}_share"] = abs(res) / abs(c) if c else math.inf
    return rows, last, summary


def passive_reach(m):
    """The length of straight (fraction) closed below GAP_FRONT·d in beat 1 but never below GAP_DEEP·d: the wall
    the flow pushed in ahead of the excitation (the 0.9 d front's reach minus the deep front's)."""
    a, b = m.get("front_gap_reach"), m.get("front_deep_reach")
    return math.nan if a is None or b is None else a - b


def _f(x, fmt="{:+.3f}"):
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else fmt.format(x)


def markdown(points, n):
    """points: {D: {label: measures}} -> the study's Markdown (per-beat, settled, attribution, fronts)."""
    out = [f"# The C program and heartpump's mirror, N = {n}: beats, settled state, attribution", ""]
    for D, runs in sorted(points.items(), key=lambda kv: -kv[0]):
        labels = [x for x in ORDER if x in runs]
        most = max(runs[x]["beats"] for x in labels)
        out += [f"## D = {D:g}", "", "Mean U* per beat (— a beat the run does not cover):", "",
                "| beat | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
        for b in range(1, most + 1):
            out.append(f"| {b} | " + " | ".join(_f(beat_mean(runs[x], b)) for x in labels) + " |")
        out += ["", "Settled state (each run's last whole beat; error: its change from the beat before):", "",
                "| run | beats | last-beat mean U* | beat-to-beat change |", "|---|---|---|---|"]
        for x in labels:
            b, v, e = settled(runs[x])
            out.append(f"| {x} | {b} | {_f(v)} | {_f(e, '{:.3f}')} |")
        if C in runs and MIRROR in runs and runs[C]["beats"] == runs[MIRROR]["beats"]:
            (_, vc, ec), (_, vm, em) = settled(runs[C]), settled(runs[MIRROR])
            same = abs(vc - vm) <= ec + em
            out += ["", f"C and mirror at beat {runs[C]['beats']}: {vc:+.3f} ± {ec:.3f} and {vm:+.3f} ± {em:.3f}, "
                    f"difference {vm - vc:+.3f}: {'the same state within their changes' if same else 'not the same state: the difference exceeds the sum of their beat-to-beat changes'}."]
        rows, last, s = attribution(runs)
        out += ["", f"Attribution: each mirror variant's change of the mean against the mirror, at beat 2 and at beat "
                f"{last} (the last beat all runs of this D cover):", "",
                f"| run | beat 2 | change vs mirror | beat {last} | change vs mirror |", "|---|---|---|---|---|"]
        for r in rows:
            out.append(f"| {r['run']} | {_f(r['beat2'])} | {_f(r['change2'])} | {_f(r['last'])} | "
                       f"{_f(r['change_last'])} |")
        if "sum2" in s:
            out.append(f"| sum of the single changes | | {_f(s['sum2'])} | | {_f(s['sum_last'])} |")
        if "gap2" in s:
            out.append(f"| gap C − mirror | | {_f(s['gap2'])} | | {_f(s['gaplast'])} |")
        if "residual2" in s:
            out.append(f"| residual all − C (share of C) | | {_f(s['residual2'])} ({s['residual2_share']:.1%}) | | "
                       f"{_f(s['residuallast'])} ({s['residuallast_share']:.1%}) |")
        out += ["", "Fronts of beat 1 (fraction of the straight reached; speed in straights per beat):", "",
                f"| run | gap < {GAP_FRONT:g} d: reach, speed | deep occlusion (gap < {GAP_DEEP:g} d): reach, speed | "
                "FHN v ≥ 0.5: reach, speed | closed without excitation | passive neck: gap/d at s, t (beats) |",
                "|---|---|---|---|---|---|"]
        for x in labels:
            m = runs[x]
            cells = [f"{_f(m.get(k + '_reach'), '{:.3f}')}, {_f(m.get(k + '_speed'), '{:.3f}')}"
                     for k in ("front_gap", "front_deep", "front_fhn")]
            g = m.get("neck_gap")
            neck = (f"{g:.3f} at {m['neck_s']:.2f}, {m['neck_t']:.2f}" if g is not None and math.isfinite(g)
                    else "— (no station that far from the contraction)")
            out.append(f"| {x} | " + " | ".join(cells) + f" | {_f(passive_reach(m), '{:.3f}')} | {neck} |")
        out.append("")
    return "\n".join(out)


def study(run_args, n, out_dir):
    """Measure every --run, write ciona_study.md/.json; returns the Markdown."""
    entries, seen = [parse_run(text) for text in run_args], set()
    for text, (D, label, _) in zip(run_args, entries):
        if (D, label) in seen:
            raise BadInput(f"--run {text!r}: a second {label} run at D = {D:g}")
        seen.add((D, label))
    points = {}
    for D, label, path in entries:
        points.setdefault(D, {})[label] = measure(D, label, path, n, os.path.join(out_dir, "measures"))
    text = markdown(points, n)
    with open(os.path.join(out_dir, "ciona_study.md"), "w") as fh:
        fh.write(text)
    slim = {f"{D:g}": {lab: {k: m[k] for k in m if k not in ("t_beats", "u_star", "occlusion", "area")}
                       for lab, m in runs.items()} for D, runs in points.items()}
    slim["attribution"] = {f"{D:g}": attribution(runs)[2] for D, runs in points.items()}
    with open(os.path.join(out_dir, "ciona_study.json"), "w") as fh:
        json.dump(slim, fh, indent=1)
    return text


THRESHOLDS = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9)


def calibrate(paths, thresholds=THRESHOLDS):
    """Beat 1's gap front at each threshold (× d) of heartpump runs beside their FHN front (v >= 0.5): the depth
    below which a station's wall closes only where its muscle is excited. Returns Markdown, one row per run and
    threshold (reach, speed, and their differences from the FHN front's)."""
    from analysis.peers.ciona_measures import FHN_FRONT, front, gaps, station_fraction
    lines = ["| run | threshold × d | reach | speed | FHN reach | FHN speed | reach − FHN | speed − FHN |",
             "|---|---|---|---|---|---|---|---|"]
    for p in paths:
        fr = read_heartpump(p)
        if getattr(fr, "fhn", None) is None:
            raise BadInput(f"{p}: no FHN potential stored (v); the calibration needs heartpump's own front")
        tb = fr.t * fr.f
        s = station_fraction(fr.flex_outer[0], fr.straight)
        g = gaps(fr.flex_outer, fr.flex_inner)[tb < 1]
        ct, sv, v = fr.fhn
        w = ct * fr.f < 1
        fh = front(ct[w] * fr.f, sv, v[w] >= FHN_FRONT)
        for th in thresholds:
            f = front(tb[tb < 1], s, g < th * fr.d)
            lines.append(f"| {os.path.basename(p)} | {th:g} | {f['reach']:.3f} | {f['speed']:.3f} | {fh['reach']:.3f} "
                         f"| {fh['speed']:.3f} | {f['reach'] - fh['reach']:+.3f} | {f['speed'] - fh['speed']:+.3f} |")
    return "\n".join(lines)
