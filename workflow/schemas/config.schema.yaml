$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  heartpump study configuration. `base` is a solver config (validated again, key by key, by the solver);
  the rest describes the sweeps, figures and verification targets.
type: object
additionalProperties: false
properties:
  base:
    type: object
    description: Solver configuration shared by every racetrack run (see `python -m solver --help`).
    default: {scene: {type: racetrack}, grid: {n: 128}, time: {t_end: 14.0}}
  sweeps:
    type: object
    description: Named sweeps; each is the product of its D, Wo and stiffness lists.
    default: {}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [D, Wo, stiffness]
      properties:
        D: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1, description: FHN diffusivities}
        Wo: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1, description: Womersley numbers}
        stiffness: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1,
                    description: multipliers of the reference stretching and bending stiffness}
        set: {type: object, description: "dotted solver keys set on every point of this sweep: makes it a variant named after the sweep (runs in results/runs/<name>/)"}
  overrides:
    type: array
    description: Per-point overrides; `match` (D, Wo, stiffness values) selects points, `set` maps dotted solver keys to values.
    default: []
    items:
      type: object
      required: [match, set]
      additionalProperties: false
      properties:
        match: {type: object, description: "axis -> value, e.g. {Wo: 10.0}"}
        set: {type: object, description: "dotted key -> value, e.g. {time.t_end: 30.0}"}
  statistics:
    type: object
    description: Statistics where the flow is not periodic (second realisations).
    default: {}
    additionalProperties: false
    properties:
      replicate_from_wo: {type: number, exclusiveMinimum: 0, default: 10.0, description: "base points with Wo >= this get a second realisation (variant replicate)"}
      perturbation:
        type: object
        default: {}
        description: the replicate's initial perturbation
        additionalProperties: false
        properties:
          amplitude: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.1, description: "amplitude of the smooth seeded bend of each flexible wall, grid cells"}
          seed: {type: integer, minimum: 0, default: 1, description: random seed}
  stimulus:
    type: object
    description: The pacemaker stimulus against its firing thresholds (rule stimulus_table, FHN cable alone).
    default: {}
    additionalProperties: false
    properties:
      D: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [0.1, 1.0, 10.0, 100.0, 1000.0], description: diffusivities probed}
  fhn_waves:
    type: object
    description: The FHN travelling-wave figure (fhn_cable runs).
    default: {D: [0.1, 1.0, 10.0, 100.0], beats: 1.0}
    additionalProperties: false
    properties:
      D: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [0.1, 1.0, 10.0, 100.0], description: diffusivities shown}
      beats: {type: number, exclusiveMinimum: 0, default: 1.0, description: simulated beats}
  figures:
    type: object
    description: Which runs the time-series and stiffness figures show (each must be in a sweep).
    default: {}
    additionalProperties: false
    properties:
      ustar_time_D: {type: array, items: {type: number}, default: [0.1, 100.0], description: one U*(t) figure per D}
      ustar_time_Wo: {type: array, items: {type: number}, default: [0.1, 1.0, 10.0], description: Wo lines in those figures}
      ustar_diff_Wo: {type: array, items: {type: number}, default: [0.1, 10.0], description: one U*(t) figure per Wo}
      ustar_diff_D: {type: array, items: {type: number}, default: [0.1, 1.0, 10.0, 100.0], description: D lines in those figures}
      stiffness_Wo: {type: number, default: 1.0, description: Wo of the stiffness figure}
      beats_shown: {type: integer, minimum: 1, default: 1, description: "beats shown in the zoomed inset of the U*(t) figures (which show the whole run)"}
      inset_beat: {type: integer, minimum: 0, default: 0, description: "first beat (counted from 1) of that inset; 0: the last complete beats of the shortest run in the figure"}
  convergence:
    type: object
    description: Error against run time (snakemake convergence).
    default: {}
    additionalProperties: false
    properties:
      cases: {type: array, default: [{D: 100.0, Wo: 1.0}, {D: 0.1, Wo: 1.0}], description: "reference cases; optional per-case n, dt_factors, beats and statistics (auto or batch) replace the global ones",
              items: {type: object, required: [D, Wo], additionalProperties: false,
                      properties: {D: {type: number}, Wo: {type: number}, n: {type: array, items: {type: integer, minimum: 16}},
                                   dt_factors: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}},
                                   beats: {type: number, exclusiveMinimum: 0}, statistics: {type: string, enum: [auto, batch]}}}}
      n: {type: array, items: {type: integer, minimum: 16}, default: [64, 128, 256], description: grid sizes}
      dt_factors: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, default: [1.0, 0.5, 0.25], description: fractions of the auto step at the default N}
      beats: {type: number, exclusiveMinimum: 0, default: 3, description: fixed number of beats of every refinement run}
      fhn_dx: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [4.0, 2.0, 1.0, 0.5, 0.25], description: FHN cable spacings}
      fhn_dt: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [0.1, 0.05, 0.025, 0.0125], description: FHN time steps}
      threads: {type: integer, minimum: 1, default: 2, description: "threads of one convergence run with N >= threads_from_n (grid.threads; Snakemake caps it at --cores)"}
      threads_from_n: {type: integer, minimum: 16, default: 256, description: smallest N whose convergence runs use several threads}
      fine_n: {type: array, items: {type: integer, minimum: 16}, default: [512], description: "extra grid sizes of the opt-in target convergence_fine (N path of the cases with Wo <= fine_max_wo)"}
      fine_max_wo: {type: number, exclusiveMinimum: 0, default: 1.0, description: largest Wo of the cases refined by convergence_fine}
  stability:
    type: object
    description: Stiff and extreme cases (snakemake stability).
    default: {}
    additionalProperties: false
    properties:
      stiffness: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [1.0, 10.0, 100.0, 1000.0], description: stiffness multipliers}
      Wo: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [0.1, 30.0, 100.0], description: Womersley numbers}
      D: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [0.1, 100.0, 1000.0], description: FHN diffusivities}
      beats: {type: number, exclusiveMinimum: 0, default: 0.25, description: simulated beats per case}
      bisection_steps: {type: integer, minimum: 1, default: 5, description: bisection iterations for the largest stable dt}
      bisection_D: {type: number, exclusiveMinimum: 0, default: 100.0, description: D of the bisection probes}
      spacing: {type: array, items: {type: number, minimum: 0.1, maximum: 1.0}, default: [0.5], description: "Lagrangian spacings (fractions of h) of extra bisections at stiffness 1, every Wo"}
      membrane:
        type: object
        default: {}
        description: the rubber-band membrane bisections (ellipse scene)
        additionalProperties: false
        properties:
          n: {type: array, items: {type: integer, minimum: 16}, default: [64, 128], description: grid sizes}
          layout: {type: array, items: {type: string, enum: [staggered, collocated]}, default: [staggered, collocated], description: grid layouts}
  regime_map:
    type: object
    description: "The bifurcation map (snakemake regime_map, its own target): D × Wo at one stiffness, run files shared with the sweeps."
    default: {}
    additionalProperties: false
    properties:
      D: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [0.1, 0.178, 0.316, 0.562, 1.0, 1.78, 3.16, 5.62, 10.0, 17.8, 31.6, 56.2, 100.0, 178.0, 316.0, 562.0, 1000.0], description: FHN diffusivities (log grid)}
      Wo: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [0.3, 1.0, 3.0], description: Womersley numbers}
      stiffness: {type: number, exclusiveMinimum: 0, default: 1.0, description: stiffness multiplier}
      electro_D: {type: array, items: {type: number, exclusiveMinimum: 0}, default: [], description: "extra D values of the cable-alone electrophysiology table (cheap: milliseconds to seconds each)"}
  report:
    type: object
    description: Contents of results/report.md.
    default: {verification: true}
    additionalProperties: false
    properties:
      verification: {type: boolean, default: true, description: include the convergence and stability sections (runs those targets)}
required: [base, sweeps]
