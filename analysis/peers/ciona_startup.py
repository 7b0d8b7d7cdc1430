"""Both codes over one window of their first beats, per grid size, beside the mirror's own sub-grid spread.

    python -m analysis.peers.ciona_compare startup --window 0.1 --run N:LABEL=PATH [--run ...] --out OUTDIR

At D = 10 and 30 the two codes' walls differ most in the first frames (solver/README.md, "Side by side with the C
code"): the pacemaker's sudden contraction displaces the fluid and necks the far wall. Is that difference the
codes', a grid effect that shrinks with N, or no larger than what the walls' sub-grid position alone does to one
code? Each `--run` is one run at grid size N: LABEL `C` (a C run directory), `mirror` or a variant's name (a
heartpump mirror run), optionally tagged `mirror@0.5,0` for a copy of it with the walls shifted against the grid
(`ciona_compare mirror --offset`). All runs are cut to the same first `--window` beats (frames with t·f <=
window; a run that covers less is refused) and measured by the functions of analysis/peers/ciona_measures.py:
the passive neck (smallest gap/d away from the contraction, with station and time), the 0.9 d and deep fronts'
reach, the peak occlusion, the mean U* of each whole beat in the window, and the wall's gap/d on 97 stations of
the straight in every frame. Writes OUTDIR/ciona_startup.md and .json with, per N:

* every run's measures;
* each run against the C: the differences, and the wall's difference over stations and frames (RMS and max
  |Δ gap|/d, the frame at t = 0 left out);
* the mirror's sub-grid spread: the range of each measure over the mirror and its tagged copies, and their
  walls' largest RMS difference from the untagged mirror; beside it the C − mirror difference it is to be read against;
* each code's own grid change: its wall's RMS difference from its run at the largest N;
* the order at which the mirror − C neck difference shrinks between successive N (where of one sign)."""
import dataclasses
import json
import math
import os

import numpy as np

from analysis.peers.ciona_measures import GAP_DEEP, GAP_FRONT, gaps, measures, station_fraction
from analysis.peers.ciona_read import BadInput, read_c, read_heartpump
from analysis.peers.ciona_study import C, MIRROR, ORDER, split_entry

TOL = 1e-6          # beats: a frame a summed clock puts a round-off past the window's end still belongs to it
KEYS = ("neck_gap", "neck_s", "neck_t", "front_gap_reach", "front_deep_reach", "peak_occlusion")
STATIONS = np.linspace(0.02, 0.98, 97)      # the common stations (fractions of the straight) of the wall field


def parse_entry(text):
    """'N:LABEL=PATH' -> (N, LABEL, PATH); LABEL is C, mirror or a variant, optionally tagged '@…' (an offset
    copy). BadInput naming the entry when it is not of that form."""
    N, label, path = split_entry(text, int, "N:LABEL=PATH (for example 192:C=c_n192_D10_b0.1)")
    base, tagged, tag = label.partition("@")
    if base not in ORDER or (tagged and (base == C or not tag)):
        raise BadInput(f"--run {text!r}: label {label!r} is not one of {', '.join(ORDER)}, or a mirror's tagged "
                       "copy such as mirror@0.5,0")
    if N < 16:
        raise BadInput(f"--run {text!r}: grid size N = {N}; expected N >= 16")
    return N, label, path


def window(fr, beats):
    """The Frames of fr with t·f <= beats (BadInput when its last frame ends more than one frame short of it)."""
    tb = fr.t * fr.f
    spacing = float(np.median(np.diff(tb))) if tb.size > 1 else math.inf
    if tb.size == 0 or tb[-1] < beats - spacing - TOL:
        last = tb[-1] if tb.size else float("nan")
        raise BadInput(f"{fr.code} run: last frame at {last:.4f} beats, short of the window's {beats:g}")
    keep = tb <= beats + TOL
    cut = dataclasses.replace(fr, t=fr.t[keep], along=fr.along[keep], outer=fr.outer[keep], inner=fr.inner[keep],
                              flex_outer=fr.flex_outer[keep], flex_inner=fr.flex_inner[keep])
    cut.notes = list(fr.notes)
    if getattr(fr, "fhn", None) is not None:
        ct, st, v = fr.fhn
        k = ct * fr.f <= beats + TOL
        cut.fhn = (ct[k], st, v[k])
    return cut


def wall_field(fr):
    """(times in beats (K,), gap/d (K, len(STATIONS))): each frame's gap interpolated onto the common stations."""
    s = station_fraction(fr.flex_outer[0], fr.straight)
    g = gaps(fr.flex_outer, fr.flex_inner) / fr.d
    return fr.t * fr.f, np.array([np.interp(STATIONS, s, gk) for gk in g])


def wall_difference(a, b):
    """RMS and max over stations and frames of b's gap/d − a's, b interpolated in time onto a's frames (the
    frames after t = 0 that both cover)."""
    ta, ga = np.asarray(a["t_field"]), np.asarray(a["gap_field"])
    tb, gb = np.asarray(b["t_field"]), np.asarray(b["gap_field"])
    k = (ta > TOL) & (ta >= tb[0] - TOL) & (ta <= tb[-1] + TOL)
    if not k.any():
        return math.nan, math.nan
    gbi = np.array([np.interp(ta[k], tb, gb[:, j]) for j in range(gb.shape[1])]).T
    d = gbi - ga[k]
    return float(np.sqrt(np.mean(d ** 2))), float(np.abs(d).max())


def measure_window(label, path, n, beats):
    """The window's measures of one run: KEYS, mean_u_star_beat (each whole beat), the wall field, frames."""
    fr = read_c(path, n, beats) if label == C else read_heartpump(path)
    w = window(fr, beats)
    whole = int(math.floor(beats + TOL))
    m = measures(w, whole)
    t, g = wall_field(w)
    tb = w.t * w.f
    out = {k: m[k] for k in KEYS}
    out.update(mean_u_star_beat=m["mean_u_star_beat"], t_field=t.tolist(), gap_field=g.tolist(),
               frames=int(tb.size), frames_per_beat=float(1 / np.median(np.diff(tb))) if tb.size > 1 else math.nan,
               window=beats, path=path, label=label, N=n)
    return out


def orders(ns, diffs):
    """Observed orders of successive differences: p_i = ln(Δ_i/Δ_{i+1}) / ln(N_{i+1}/N_i) where both are finite,
    non-zero and of one sign (else nan). ns ascending."""
    out = []
    for (n1, d1), (n2, d2) in zip(zip(ns, diffs), zip(ns[1:], diffs[1:])):
        ok = all(map(math.isfinite, (d1, d2))) and d1 * d2 > 0
        out.append(math.log(d1 / d2) / math.log(n2 / n1) if ok else math.nan)
    return out


def _f(x, fmt):
    return "—" if x is None or not math.isfinite(x) else fmt.format(x)


def _labels(runs):
    key = lambda x: (ORDER.index(x.partition("@")[0]), x)       # noqa: E731
    return sorted(runs, key=key)


def quantities(m):
    """name -> value of one run's measures: KEYS and the beat means."""
    q = {k: m[k] for k in KEYS}
    q.update({f"U* beat {b + 1}": v for b, v in enumerate(m["mean_u_star_beat"])})
    return q


def spread(runs):
    """The mirror's sub-grid spread at one N: over 'mirror' and its 'mirror@…' copies, each quantity's range
    (max − min) and the largest of the copies' wall RMS from the untagged mirror. None with fewer than two runs."""
    ms = [runs[x] for x in _labels(runs) if x.partition("@")[0] == MIRROR]
    if len(ms) < 2 or MIRROR not in runs:
        return None
    qs = [quantities(m) for m in ms]
    out = {k: float(np.ptp([q[k] for q in qs])) for k in qs[0]}
    out["wall RMS vs mirror"] = float(max(wall_difference(runs[MIRROR], m)[0] for m in ms[1:]))
    out["runs"] = len(ms)
    return out


def markdown(rows, beats):
    """rows: {N: {label: window measures}} -> (the Markdown, the numbers behind its tables)."""
    names = list(quantities(next(iter(next(iter(rows.values())).values()))))
    fmt = {"neck_s": "{:.2f}", "neck_t": "{:.3f}"}
    out = [f"# Both codes over the first {beats:g} beat(s), per grid size", "",
           "| N | run | frames per beat | " + " | ".join(names) + " |", "|---|---|---|" + "---|" * len(names)]
    for n in sorted(rows):
        for lab in _labels(rows[n]):
            q = quantities(rows[n][lab])
            out.append(f"| {n} | {lab} | {_f(rows[n][lab]['frames_per_beat'], '{:.0f}')} | "
                       + " | ".join(_f(q[k], fmt.get(k, "{:.3f}" if "beat" not in k else "{:+.3f}")) for k in names)
                       + " |")
    nums = {"vs_c": {}, "spread": {}}
    if any(C in r and len(r) > 1 for r in rows.values()):
        out += ["", f"Each run − the C (wall: |Δ gap|/d over {len(STATIONS)} stations and every frame after t = 0; "
                f"reach: the {GAP_FRONT:g} d and {GAP_DEEP:g} d fronts'):", "",
                "| N | run | " + " | ".join(names) + " | wall RMS | wall max |", "|---|---|" + "---|" * (len(names) + 2)]
    for n in sorted(rows):
        if C not in rows[n]:
            continue
        qc = quantities(rows[n][C])
        for lab in [x for x in _labels(rows[n]) if x != C]:
            q = quantities(rows[n][lab])
            d = {k: q[k] - qc[k] for k in names}
            d["wall RMS"], d["wall max"] = wall_difference(rows[n][C], rows[n][lab])
            nums["vs_c"][f"{n}:{lab}"] = d
            out.append(f"| {n} | {lab} | " + " | ".join(_f(d[k], "{:+.3f}") for k in names)
                       + f" | {_f(d['wall RMS'], '{:.3f}')} | {_f(d['wall max'], '{:.3f}')} |")
    sp = {n: spread(rows[n]) for n in sorted(rows)}
    sp = {n: s for n, s in sp.items() if s}
    if sp:
        out += ["", "The mirror's sub-grid spread (range over the mirror and its offset copies; wall: their RMS from "
                "the untagged mirror, the largest) beside |mirror − C|:", "",
                "| N | runs | " + " | ".join(names) + " | wall RMS |", "|---|---|" + "---|" * (len(names) + 1)]
        for n, s in sp.items():
            nums["spread"][str(n)] = s
            out.append(f"| {n} | {s['runs']} | " + " | ".join(_f(s[k], "{:.3f}") for k in names)
                       + f" | {_f(s['wall RMS vs mirror'], '{:.3f}')} |")
            d = nums["vs_c"].get(f"{n}:{MIRROR}")
            if d:
                out.append(f"| {n} | \\|mirror − C\\| | " + " | ".join(_f(abs(d[k]), "{:.3f}") for k in names)
                           + f" | {_f(d['wall RMS'], '{:.3f}')} |")
    top = max(rows)
    own = {(n, lab): wall_difference(rows[top][lab], rows[n][lab]) for n in sorted(rows) if n != top
           for lab in (C, MIRROR) if lab in rows[n] and lab in rows[top]}
    if own:
        out += ["", f"Each code against itself at N = {top} (its grid change; wall RMS and max |Δ gap|/d):", "",
                "| N | code | wall RMS | wall max |", "|---|---|---|---|"]
        for (n, lab), (r, mx) in own.items():
            out.append(f"| {n} | {lab} | {_f(r, '{:.3f}')} | {_f(mx, '{:.3f}')} |")
    nums["own_grid_change"] = {f"{n}:{lab}": v for (n, lab), v in own.items()}
    both = [n for n in sorted(rows) if f"{n}:{MIRROR}" in nums["vs_c"]]
    neck = [nums["vs_c"][f"{n}:{MIRROR}"]["neck_gap"] for n in both]
    p = orders(both, neck) if len(both) > 1 else []
    if p:
        out += ["", "Order at which the mirror − C neck difference shrinks: " + "; ".join(
            f"{both[i]}→{both[i + 1]}: {_f(x, '{:.2f}')}" for i, x in enumerate(p)) + " (— where it changes sign)."]
    nums["neck_order"] = p
    return "\n".join(out) + "\n", nums


def startup(run_args, beats, out_dir):
    """Measure every --run over the window, write ciona_startup.md/.json; returns the Markdown."""
    if not beats > 0:
        raise BadInput(f"--window {beats!r}: expected a number of beats > 0")
    rows = {}
    for text in run_args:
        n, label, path = parse_entry(text)
        if label in rows.get(n, {}):
            raise BadInput(f"--run {text!r}: a second {label} run at N = {n}")
        rows.setdefault(n, {})[label] = measure_window(label, path, n, beats)
    text, nums = markdown(rows, beats)
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, "ciona_startup.md"), "w") as fh:
        fh.write(text)
    slim = {str(n): {lab: {k: v for k, v in m.items() if k not in ("t_field", "gap_field")} for lab, m in r.items()}
            for n, r in rows.items()}
    with open(os.path.join(out_dir, "ciona_startup.json"), "w") as fh:
        json.dump({"runs": slim, **nums}, fh, indent=1)
    return text
