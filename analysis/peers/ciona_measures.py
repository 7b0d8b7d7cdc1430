"""The measures of analysis/peers/ciona_compare.py, each one function applied identically to the C
program's and heartpump's frames (analysis/ciona_read.Frames: tube frame a along, c across; vectorised over
frames and points, no loop over grid points).

* U*(t): the along-tube velocity interpolated bilinearly (periodic nodes i·h) on `SECTION_POINTS` midpoints of a
  cross-section of the rigid top straight at its middle, from the inner to the outer wall, averaged, signed
  positive in the wave's direction (−a on the top straight) and divided by d·f (heartpump's U* = U/(d f));
* occlusion: 1 − min gap / d over the flexible straight's facing points (gap = |outer − inner|);
* the contraction front: per station the first time (beat 1) its gap drops below GAP_FRONT·d; reach = the
  farthest station (fraction of the straight) it reaches, speed = least-squares slope of station against time;
  the deep-occlusion front the same at GAP_DEEP·d, a depth the wall reaches only where its muscle is excited
  (calibrated against heartpump's FHN front; a passive wall pushed by the flow crosses 0.9 d but not it);
* the passive neck: over the stations farther than NECK_MARGIN from any the deep front reaches in beat 1, the
  smallest gap/d, its station and time: how far the flow alone closes the wall, a continuous number where the
  0.9 d front's reach jumps with a threshold crossing;
* tube area: the polygon between the flexible straight's outer and inner points, (max − min)/mean and max/min."""
import numpy as np

SECTION_POINTS = 64
GAP_FRONT = 0.9
GAP_DEEP = 0.4           # the deep-occlusion front: gap < this × d. Calibrated (`ciona_compare calibrate`, solver/README):
                         # at 0.4 d the mirror's front is within 0.015 of its FHN front (reach and speed) at D = 10, 30, 100
NECK_MARGIN = 0.15       # straights: the contraction's own edge, where the gap rises from 0.4 d to 0.9 d, spans
                         # 0.11-0.13 of the straight at the end of beat 1 in both codes (D = 10, 100; N = 128)
FHN_FRONT = 0.5          # heartpump's potential: a station is excited once v >= this


def bilinear(field, h, pa, pc):
    """field (K, n_a, n_c) on periodic nodes (i·h, j·h), sampled at the points (pa, pc): (K, len(pa))."""
    na, nc = field.shape[1:]
    x, y = np.asarray(pa) / h, np.asarray(pc) / h
    i0, j0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - i0, y - j0
    i1, j1 = (i0 + 1) % na, (j0 + 1) % nc
    i0, j0 = i0 % na, j0 % nc
    return ((1 - fx) * (1 - fy) * field[:, i0, j0] + fx * (1 - fy) * field[:, i1, j0]
            + (1 - fx) * fy * field[:, i0, j1] + fx * fy * field[:, i1, j1])


def top_section(outer, inner):
    """(a_mid, c_inner, c_outer) of the cross-section of the top straight at its middle, from one frame's wall
    points (P, 2): a_mid halfway along the outer wall's extent, each wall's c that of its top-side point
    nearest a_mid."""
    a_mid = 0.5 * (outer[:, 0].min() + outer[:, 0].max())
    c_mid = 0.5 * (outer[:, 1].min() + outer[:, 1].max())

    def wall_c(P):
        top = P[P[:, 1] > c_mid]
        return float(top[np.argmin(np.abs(top[:, 0] - a_mid)), 1])
    return float(a_mid), wall_c(inner), wall_c(outer)


def section_ustar(field, h, section, d, f, points=SECTION_POINTS):
    """U*(frame) through `section` = (a, c_inner, c_outer): mean along-tube velocity over `points` midpoints
    of the section, positive in the wave's direction on the top straight (−a), over d·f."""
    a, c0, c1 = section
    pc = c0 + (np.arange(points) + 0.5) / points * (c1 - c0)
    u = bilinear(field, h, np.full(points, a), pc)
    return -u.mean(axis=1) / (d * f)


def gaps(flex_outer, flex_inner):
    """(K, S) distance between facing flexible-wall points."""
    return np.linalg.norm(flex_outer - flex_inner, axis=-1)


def occlusion(flex_outer, flex_inner, d):
    """(K,) 1 − min gap / d per frame."""
    return 1 - gaps(flex_outer, flex_inner).min(axis=1) / d


def tube_area(flex_outer, flex_inner):
    """(K,) area of the polygon outer points (in order), then inner points reversed (shoelace)."""
    P = np.concatenate([flex_outer, flex_inner[:, ::-1]], axis=1)
    x, y = P[..., 0], P[..., 1]
    return 0.5 * np.abs((x * np.roll(y, -1, axis=1) - y * np.roll(x, -1, axis=1)).sum(axis=1))


def front(t, s, crossed):
    """Front of a threshold crossing: t (K,) times in beats, s (S,) station fractions, crossed (K, S) bool.
    Returns {'reach': farthest s crossed, 'speed': ds/dt least squares (straights per beat; nan with fewer
    than 3 distinct crossing times), 'stations': how many crossed}."""
    hit = crossed.any(axis=0)
    if not hit.any():
        return {"reach": 0.0, "speed": float("nan"), "stations": 0}
    first = t[np.argmax(crossed, axis=0)][hit]
    sh = s[hit]
    speed = float(np.polyfit(first, sh, 1)[0]) if len(np.unique(first)) >= 3 else float("nan")
    return {"reach": float(sh.max()), "speed": speed, "stations": int(hit.sum())}


def passive_neck(t, s, gap_over_d, deep=GAP_DEEP, margin=NECK_MARGIN):
    """The deepest closure of the wall where it is never excited: t (K,) times, s (S,) station fractions,
    gap_over_d (K, S). Over the stations farther than `margin` (straights) from every station whose gap drops
    below `deep` (those the deep front reaches, and the contraction's own edge beside them), the smallest gap/d
    with its station and time: {'gap', 's', 't'} (nan when no station is that far)."""
    reached = s[(gap_over_d < deep).any(axis=0)]
    free = np.abs(s[:, None] - reached[None, :]).min(axis=1) > margin if reached.size else np.ones(s.size, bool)
    if not free.any():
        return {"gap": float("nan"), "s": float("nan"), "t": float("nan")}
    g = np.where(free[None, :], gap_over_d, np.inf)
    k, q = np.unravel_index(int(np.argmin(g)), g.shape)
    return {"gap": float(g[k, q]), "s": float(s[q]), "t": float(t[k])}


def station_fraction(flex_outer0, straight):
    """(S,) each flexible station's along position as a fraction of the straight from its start."""
    a0, length = straight
    return (flex_outer0[:, 0] - a0) / length


WINDOW_TOL = 1e-6      # beats: a clock summed step by step lands within this of a beat's end


def beat_means(tb, x, beats, reduce=np.mean):
    """reduce (mean) of x over the frames of each whole beat b: tb in (b, b + 1] beats, b = 0 … beats − 1 (within
    WINDOW_TOL, so a frame at the beat's end that a summed clock puts a round-off early still belongs to it, and
    a frame at its start to the beat before). Both codes' beats then hold the same number of frames: heartpump
    records t = 0 and its last step, the C its first frame after a step and none at its end. nan for a beat the
    frames do not cover (no frame, or the last frame more than 1.5 frame intervals before the beat's end: a run
    that stopped, or is still running, inside the beat)."""
    x, tb = np.asarray(x), np.asarray(tb)
    spacing = float(np.median(np.diff(tb))) if tb.size > 1 else np.inf
    out = []
    for b in range(int(beats)):
        inside = (tb > b + WINDOW_TOL) & (tb <= b + 1 + WINDOW_TOL)
        covered = inside.any() and tb.max() >= b + 1 - 1.5 * spacing
        out.append(float(reduce(x[inside])) if covered else float("nan"))
    return out


def measures(fr, beats=2, section=None):
    """Every scalar and series of one code's Frames (dict; series as lists). `section`: a given cross-section
    (default: the code's own top straight from its first frame)."""
    sec = section or top_section(fr.outer[0], fr.inner[0])
    tb = fr.t * fr.f
    u = section_ustar(fr.along, fr.h, sec, fr.d, fr.f)
    occ = occlusion(fr.flex_outer, fr.flex_inner, fr.d)
    s = station_fraction(fr.flex_outer[0], fr.straight)
    beat1 = tb < 1
    g = gaps(fr.flex_outer, fr.flex_inner)
    fr_gap = front(tb[beat1], s, (g < GAP_FRONT * fr.d)[beat1])
    fr_deep = front(tb[beat1], s, (g < GAP_DEEP * fr.d)[beat1])
    neck = passive_neck(tb[beat1], s, g[beat1] / fr.d)
    area = tube_area(fr.flex_outer, fr.flex_inner)
    out = {"code": fr.code, "t_beats": tb.tolist(), "u_star": u.tolist(), "occlusion": occ.tolist(),
           "area": area.tolist(), "section": list(sec), "section_width_over_d": (sec[2] - sec[1]) / fr.d,
           "mean_u_star_beat": beat_means(tb, u, beats), "peak_occlusion": float(occ.max()),
           "peak_occlusion_beat": beat_means(tb, occ, beats, np.max),
           "front_gap_reach": fr_gap["reach"], "front_gap_speed": fr_gap["speed"],
           "front_gap_speed_m_s": fr_gap["speed"] * fr.straight[1] * fr.f,
           "front_deep_reach": fr_deep["reach"], "front_deep_speed": fr_deep["speed"],
           "neck_gap": neck["gap"], "neck_s": neck["s"], "neck_t": neck["t"],
           "area_initial": float(area[0]), "area_range_over_mean": float(np.ptp(area) / area.mean()),
           "area_max_over_min": float(area.max() / area.min()), "notes": list(fr.notes), **timing(fr)}
    if getattr(fr, "fhn", None) is not None:
        ct, st, v = fr.fhn
        w = ct * fr.f < 1
        fh = front(ct[w] * fr.f, st, v[w] >= FHN_FRONT)
        out.update(front_fhn_reach=fh["reach"], front_fhn_speed=fh["speed"])
    if getattr(fr, "own_u_star", None) is not None:
        ot, ou = fr.own_u_star
        out["own_u_star_beat"] = beat_means(ot * fr.f, ou, beats)
    return out


def timing(fr):
    """ms per step and wall s per beat (None when not measured)."""
    ms = fr.timing.get("ms_per_step")
    per_beat = None if ms is None else ms * 1e-3 / (fr.dt * fr.f)
    return {"ms_per_step": ms, "s_per_beat": per_beat, "timing_source": fr.timing.get("source", "")}
