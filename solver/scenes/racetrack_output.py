"""What a racetrack run writes: raw time series (section velocity, wall diameters, area, CFL), the FHN
potential at the muscle stations, the cable state at every beat start, the stations' peak stiffness and
region, and provenance. No statistics: analysis/runs/beats.py derives them from the file."""
import numpy as np

from .. import delta
from ..simulation import Recorder
from .racetrack_geometry import polygon_area
from .racetrack_stop import BeatRecorder, active_pulses

SERIES = {"u_mean": ((), "L T-1", "cross-section averaged along-tube velocity (top straight section)"),
          "u_star": ((), "1", "non-dimensional averaged velocity U* = U/(d f)"),
          "flux": ((), "L2 T-1", "volume flux through the top cross-section (per unit depth)"),
          "diameter": (("station",), "L", "tube diameter at the muscle stations"),
          "occlusion": ((), "1", "1 - min diameter / d"),
          "area": ((), "L2", "area enclosed between the tube walls"),
          "area_change": ((), "1", "relative change of the enclosed tube area (leakage)"),
          "cfl": ((), "1", "advective CFL number max|u| dt / h"), "dt": ((), "T", "time step"),
          "box_mean_velocity": (("component",), "L T-1", "box average of the fluid velocity (the k = 0 mode; "
                                "U* is measured in the box frame)"),
          "net_force": (("component",), "M L T-2", "net Lagrangian force on the fluid, sum over the points (per "
                        "unit depth; the targets' reaction: every other force sums to zero)")}
BEAT_START = {
    "v_cable": (("cable_node",), "1", "FHN potential v on the cable at the start of the beat"),
    "w_cable": (("cable_node",), "1", "FHN recovery variable w on the cable at the start of the beat"),
    "active_pulses": ((), "1", "separate regions with v > 0.3 on the cable at the start of the beat"),
    "muscle_impulse": ((), "M T-1", "muscle impulse Σ k_e Δt accumulated up to the start of the beat"),
    "muscle_impulse_pacemaker": ((), "M T-1", "muscle impulse of the pacemaker-region muscles accumulated up "
                                 "to the start of the beat")}


class Diagnostics:
    """Recorders, coordinates, static variables and provenance of one racetrack model (`parts` from
    racetrack.build_model). `recorders[0]` is the scalar series the stop rule reads."""

    def __init__(self, model, parts, cfg):
        sc = cfg["scene"]
        self.model, self.parts = model, parts
        self.d, self.f = sc["diameter"], sc["frequency"]
        geo, driver, cable, pm = parts.geo, parts.driver, parts.cable, parts.pacemaker
        self.section = np.ascontiguousarray(geo.section)
        self._u_section = np.zeros_like(self.section)
        self.area0 = polygon_area(geo.outer) - polygon_area(geo.inner)
        self.recorders = [
            Recorder("time", cfg["output"]["every"], self.sample, SERIES),
            Recorder("cable_time", sc["v_every"], lambda m: {"v": driver.station_v()},
                     {"v": (("station",), "1", "FHN potential at the muscle stations")}),
            BeatRecorder(model, 1.0 / self.f, self.beat_start, BEAT_START)]
        self.coords = {
            "station": (geo.stations, {"units": "1", "long_name": "muscle station, fraction of the flexible "
                                                                 "section from its pacemaker end"}),
            "cable_node": (cable.s, {"units": "1", "long_name": "FHN cable node position (FHN length units)"}),
            # numeric: a CF coordinate variable is numeric and monotonic (the labels are in the long_name)
            "component": (np.arange(2), {"units": "1", "long_name": "vector component: 0 = x, 1 = y"})}
        # written when the run ends: peak_stiffness is the driver's own array, updated in place
        self.static = {
            "muscle_peak_stiffness": (("station",), driver.peak_stiffness,
                                      {"units": "M T-2", "long_name": "largest muscle node stiffness k_e of the run"}),
            "pacemaker_region": (("station",), pm.astype(np.int8),
                                 {"units": "1", "long_name": "1: the station lies in the pacemaker (stimulus) region"})}

    def sample(self, m):
        p, grid = self.parts, m.grid
        delta.interpolate(m.fluid.u[0], m.fluid.u[1], self.section, self._u_section, m.kid, grid.h, grid.offsets)
        u_mean = -self._u_section[:, 0].mean()            # top section: the wave's direction is −x
        diam = np.linalg.norm(m.X[p.flexible_outer] - m.X[p.flexible_inner], axis=1)
        area = polygon_area(m.X[p.idx["outer"]]) - polygon_area(m.X[p.idx["inner"]])
        return {"u_mean": u_mean, "u_star": u_mean / (self.d * self.f), "flux": u_mean * self.d,
                "diameter": diam, "occlusion": 1 - diam.min() / self.d, "area": area,
                "area_change": area / self.area0 - 1, "cfl": m.max_u * m.dt / grid.h, "dt": m.dt,
                "box_mean_velocity": m.box_mean_velocity, "net_force": m.net_force}

    def beat_start(self, m):
        p = self.parts
        return {"v_cable": p.cable.v, "w_cable": p.cable.w, "active_pulses": active_pulses(p.cable.v),
                "muscle_impulse": p.driver.impulse,
                "muscle_impulse_pacemaker": float(p.driver.impulse_station[p.pacemaker].sum())}

    def provenance(self, sim):
        """Attributes of the model as built (not statistics of the run)."""
        p = self.parts
        gap_x, gap_y = p.geo.periodic_gaps()    # distance from the structure to its periodic images (L)
        return {"mu": p.mu, "k_m": p.k_m, "muscle_node_stiffness_max": p.k_m * p.geo.ds_flex,
                "n_points": p.structure.nb, "n_muscles": len(p.flexible_outer), "cable_nodes": p.cable.n,
                "cable_dx": p.cable.dx, "dt_fhn": p.cable.dt, "section_points": len(self.section),
                "area_initial": self.area0,
                "box_height": p.geo.box[1], "periodic_gap_x": gap_x, "periodic_gap_y": gap_y,
                "u_star_definition": "U/(d f), positive in the direction of the activation wave"}
