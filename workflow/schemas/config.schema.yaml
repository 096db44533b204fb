# JSON schema of config/config.yaml: types, ranges and defaults of every key.
#
# Snakemake's `validate()` fills in the defaults below before any rule sees the config, so a key
# left out of config/config.yaml takes the value given here. Every key has a description: the
# config reference in the docs is generated from this file.
#
# The `$schema` is draft 2020-12 because that is the validator snakemake.utils.validate always
# uses (it warns on any other identifier); the keywords used here (type, minimum,
# exclusiveMinimum as a number, maximum, default, required, additionalProperties, items,
# minItems, enum, const, if/then, allOf, propertyNames, minProperties, minLength) mean the same in
# draft-07.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: perchpipe configuration
description: >-
  The study perchpipe reproduces. Lengths in metres, angles in degrees, SI units elsewhere; every
  unit is in the key's name.
type: object
additionalProperties: false
properties:
  seed:
    description: >-
      Seed of every random number generator of the pipeline (for example the simulated annealing
      of the trajectory cross-check), so that the same config gives the same numbers.
    type: integer
    minimum: 0
    default: 20260101

  wing_study:
    description: >-
      Chapter 1: the gull-wing study with the modified Weissinger lifting-line method (Table 1.1,
      Figs 1.3-1.9). An elliptic-chord wing whose quarter-chord line is the gull curve
      a*y0*[(eta/k)^4 - (eta/k)^2], k = sqrt(3/7), with ideal sections.
    type: object
    additionalProperties: false
    default: {}
    properties:
      span_m:
        description: Span b of the flat (a = 0) wing, in metres.
        type: number
        exclusiveMinimum: 0
        default: 2.0
      aspect_ratio:
        description: Aspect ratio b^2/S of the flat (a = 0) wing [-].
        type: number
        exclusiveMinimum: 0
        default: 10.0
      alpha_deg:
        description: Angle of attack of the wing root, in degrees.
        type: number
        minimum: -20
        maximum: 20
        default: 3.0
      rho_kgpm3:
        description: Air density, in kg/m^3.
        type: number
        exclusiveMinimum: 0
        default: 1.225
      speed_mps:
        description: Free-stream speed U, in m/s.
        type: number
        exclusiveMinimum: 0
        default: 1.0
      m:
        description: >-
          Number m of terms of the Multhopp sine series (spanwise control points). For odd m the
          wing root is a control point.
        type: integer
        minimum: 3
        maximum: 401
        default: 101
      M:
        description: >-
          Number M of points of the spanwise trapezoid rule (independent of m; its error is
          O(1/M^2)).
        type: integer
        minimum: 3
        maximum: 801
        default: 101
      table_a:
        description: >-
          Gull-shape parameters a of the rows of Table 1.1 (dimensionless, 0 is the flat wing).
        type: array
        minItems: 1
        items:
          type: number
          minimum: 0
          maximum: 0.5
        default: [0.0, 0.1, 0.2]
      sweep_a:
        description: >-
          Evenly spaced sweep of the gull-shape parameter a (numpy.linspace(start, stop, num)) for
          the force and centre-of-pressure curves; stop must not be below start.
        type: object
        additionalProperties: false
        default: {}
        properties:
          start:
            description: First value of a (dimensionless).
            type: number
            minimum: 0
            maximum: 0.5
            default: 0.0
          stop:
            description: Last value of a (dimensionless), at least start.
            type: number
            minimum: 0
            maximum: 0.5
            default: 0.2
          num:
            description: Number of values of a, including both ends.
            type: integer
            minimum: 2
            maximum: 1001
            default: 21
        required: [start, stop, num]
      distribution_a:
        description: >-
          Gull-shape parameters a whose spanwise distributions (circulation, downwash, lift, drag)
          and planforms are plotted in Figs 1.3-1.8 (dimensionless).
        type: array
        minItems: 1
        items:
          type: number
          minimum: 0
          maximum: 0.5
        default: [0.0, 0.1, 0.2]
      twist_max_deg:
        description: >-
          Largest twist theta_max of the twist distribution theta_max*sin(pi*|y|/(k*y0)) used for
          the centre-of-pressure shift (Fig. 1.9), in degrees.
        type: number
        minimum: -20
        maximum: 20
        default: 5.0
    required:
      - span_m
      - aspect_ratio
      - alpha_deg
      - rho_kgpm3
      - speed_mps
      - m
      - M
      - table_a
      - sweep_a
      - distribution_a
      - twist_max_deg
  airfoils:
    description: >-
      Section airfoils of the aircraft (Chapter 2, Table 2.1 and the airfoil polars): airfoil key -> where its polar comes
      from. One `airfoil_polars` job per key writes results/polars/<key>.parquet; each job sees
      only its own entry (and, for NeuralFoil, polar_grid). Replacing this mapping in
      config/config.yaml replaces all the defaults (list every airfoil you need). Defaults: the
      ARES-C stand-in's centre body (MH 45, reflexed flying-wing section), wing root (SD7062),
      wing tip (SD7037) and tail (NACA 0009, ruddervators hinged at 25 % chord).
    type: object
    minProperties: 1
    propertyNames:
      description: Airfoil keys become file names and wildcard values.
      pattern: "^[A-Za-z][A-Za-z0-9_]*$"
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        source:
          description: >-
            neuralfoil: compute the polar with NeuralFoil from the coordinates `name`; file: read
            the user polar file `path` (XFOIL polar output or CSV alpha_deg, cl, cd, cm[, flap_deg,
            Re, confidence]).
          type: string
          enum: [neuralfoil, file]
        name:
          description: >-
            Airfoil coordinates: a name from the UIUC airfoil database shipped with aerosandbox
            (file name without .dat, e.g. sd7062; NACA 4-digit names like naca0009 are
            generated), or a path (relative to the working directory) to a Selig or Lednicer
            .dat file. Required for source neuralfoil; a label for source file.
          type: string
          minLength: 1
        path:
          description: >-
            Polar file for source file (relative to the working directory), e.g.
            resources/polars/my_airfoil.csv.
          type: string
          minLength: 1
        reynolds:
          description: >-
            Reynolds number of a file polar that states none (a CSV without an Re column); left
            out, such a polar is Reynolds-independent. Ignored for source neuralfoil.
          type: number
          exclusiveMinimum: 0
        hinge_x_over_c:
          description: >-
            Hinge line of the trailing-edge flap (flaperon, ruddervator) as a fraction of chord;
            the polar's flap deflections rotate the section aft of it. NeuralFoil only.
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 1
          default: 0.75
      required: [source]
      allOf:
        - if:
            properties:
              source:
                const: neuralfoil
          then:
            required: [name]
            properties:
              name:
                x-perchpipe-file: airfoil  # a .dat path must exist, a name must be known (checked before any job)
        - if:
            properties:
              source:
                const: file
          then:
            required: [path]
            properties:
              path:
                x-perchpipe-file: file  # checked before any job runs
    default:
      center_body: {source: neuralfoil, name: mh45, hinge_x_over_c: 0.75}
      wing_root: {source: neuralfoil, name: sd7062, hinge_x_over_c: 0.75}
      wing_tip: {source: neuralfoil, name: sd7037, hinge_x_over_c: 0.75}
      tail: {source: neuralfoil, name: naca0009, hinge_x_over_c: 0.25}

  polar_grid:
    description: >-
      Grid of the NeuralFoil polars (every airfoil with source neuralfoil): angle of attack, flap
      deflection and Reynolds number, and the NeuralFoil settings.
    type: object
    additionalProperties: false
    default: {}
    properties:
      alpha_deg:
        description: >-
          Angles of attack start, start + step, ..., stop in degrees; stop - start must be a
          whole multiple of step.
        type: object
        additionalProperties: false
        default: {}
        properties:
          start:
            description: First angle of attack, in degrees.
            type: number
            minimum: -90
            maximum: 90
            default: -20.0
          stop:
            description: Last angle of attack, in degrees (greater than start).
            type: number
            minimum: -90
            maximum: 90
            default: 25.0
          step:
            description: Step of the angle of attack, in degrees.
            type: number
            exclusiveMinimum: 0
            maximum: 10
            default: 0.5
        required: [start, stop, step]
      flap_deg:
        description: >-
          Flap deflections in degrees, strictly increasing, positive trailing edge down.
        type: array
        minItems: 1
        items:
          type: number
          minimum: -45
          maximum: 45
        default: [-20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0]
      reynolds:
        description: Chord Reynolds numbers, strictly increasing [-].
        type: array
        minItems: 1
        items:
          type: number
          exclusiveMinimum: 0
        default: [5.0e+4, 1.0e+5, 2.0e+5, 4.0e+5, 8.0e+5]
      model_size:
        description: >-
          NeuralFoil network size (larger is more accurate and slower).
        type: string
        enum: [xxsmall, xsmall, small, medium, large, xlarge, xxlarge, xxxlarge]
        default: large
      n_crit:
        description: e^N transition criterion (9 is a clean wind tunnel; free transition) [-].
        type: number
        minimum: 0
        maximum: 18
        default: 9.0
    required: [alpha_deg, flap_deg, reynolds, model_size, n_crit]

  aircraft:
    description: >-
      Path (relative to the repository) of the aircraft definition: geometry, mass properties,
      airfoil stations, sign conventions and actuator limits (config/aircraft/ares_c.yaml).
    type: string
    minLength: 1
    x-perchpipe-file: file
    default: config/aircraft/ares_c.yaml

  aero:
    description: >-
      Chapter 2: the aerodynamic database (Table 2.1), computed with the real-section lifting line
      from the airfoil polars. Each axis is a grid {start, stop, step} in degrees; (stop - start)
      must be a whole number of steps.
    type: object
    additionalProperties: false
    default: {}
    $defs: &grid
      type: object
      additionalProperties: false
      required: [start, stop, step]
      properties:
        start: {type: number, description: "First grid value (degrees)"}
        stop: {type: number, description: "Last grid value, inclusive (degrees)"}
        step: {type: number, exclusiveMinimum: 0, description: "Grid step (degrees)"}
    properties:
      m:
        description: Terms of the Multhopp series (and points of the trapezoid rule) of the wing and tail lifting lines.
        type: integer
        minimum: 11
        maximum: 401
        default: 101
      rho_kgpm3:
        description: Air density used for the section Reynolds numbers, in kg/m^3.
        type: number
        exclusiveMinimum: 0
        default: 1.225
      reference_speed_mps:
        description: Flight speed used for the section Reynolds numbers Re = rho V c / mu, in m/s.
        type: number
        exclusiveMinimum: 0
        default: 10.0
      viscosity_pas:
        description: Dynamic viscosity of air, in Pa s.
        type: number
        exclusiveMinimum: 0
        default: 1.81e-5
      section_alpha_deg:
        <<: *grid
        description: Grid on which the lofted section polars are resampled for the lifting line, in degrees.
        default: {start: -20.0, stop: 25.0, step: 0.25}
      tolerance_rad:
        description: Convergence tolerance of the effective angles in the real-section iteration, in radians.
        type: number
        exclusiveMinimum: 0
        maximum: 0.01
        default: 1.0e-7
      max_iterations:
        description: Iteration cap of the real-section lifting line; cases that do not converge are flagged in the table.
        type: integer
        minimum: 1
        maximum: 10000
        default: 300
      wingbody:
        description: Wing-body grid over angle of attack, wing incidence, flaperon and (for the downwash at the tail) boom angle.
        type: object
        additionalProperties: false
        default: {}
        properties:
          alpha_deg: {<<: *grid, description: "Angle of attack grid (degrees)", default: {start: -5.0, stop: 15.0, step: 1.0}}
          incidence_deg: {<<: *grid, description: "Outboard wing incidence grid (degrees)", default: {start: -15.0, stop: 0.0, step: 2.5}}
          flaperon_deg: {<<: *grid, description: "Symmetric flaperon grid, trailing edge down positive (degrees)", default: {start: -20.0, stop: 20.0, step: 5.0}}
          boom_deg: {<<: *grid, description: "Tail boom angle grid, boom down positive (degrees); only the downwash at the tail depends on it, so the default runs past Table 3.1's 90 deg", default: {start: -15.0, stop: 95.0, step: 10.0}}
          shards:
            description: Number of parallel jobs the wing-body table is split into (changes no number).
            type: integer
            minimum: 1
            maximum: 256
            default: 4
      tail:
        description: Tail grid over tail angle of attack and symmetric ruddervator.
        type: object
        additionalProperties: false
        default: {}
        properties:
          alpha_deg: {<<: *grid, description: "Tail angle of attack grid (degrees)", default: {start: -20.0, stop: 20.0, step: 1.0}}
          elevator_deg: {<<: *grid, description: "Ruddervator grid, trailing edge down positive (degrees)", default: {start: -20.0, stop: 20.0, step: 2.5}}
          shards:
            description: Number of parallel jobs the tail table is split into (changes no number).
            type: integer
            minimum: 1
            maximum: 256
            default: 2
  calibration:
    description: >-
      Issue 18: the stand-in ARES-C's assumed [A] parameters fitted to the published Chapter 2
      behaviour (the number targets of resources/dissertation/calibration_targets.csv) by bounded
      least squares (scipy.optimize.least_squares, trf); the qualitative targets are checked after
      the fit. Trim, stability, simulate and trajectory use the calibrated aircraft.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: >-
          Fit the parameters; false writes the same artifacts with fitted = initial, so the
          downstream stages use the aircraft file as it is.
        type: boolean
        default: true
      parameters:
        description: >-
          The fitted aircraft-file keys (dotted) with their bounds. Only keys the aero database does
          not depend on may be fitted (perchpipe.calibration.keys.FITTABLE; any other key is refused
          naming it). Typical values for a 2 m, 40 N airframe: parasite_drag_coefficient (C_D0 on S
          of fuselage, boom, struts) 0.01-0.03; lift_dependent_drag_factor (ΔK of a drag ΔK C_L^2
          beyond the lifting line) 0-0.05, a whole-aircraft Oswald factor 0.55-0.85 at aspect ratio
          5.7; mass.body_iy_kgm2 such that the whole aircraft's
          radius of gyration sqrt(I_y/m) is 0.25-0.40 m (the boom and tail alone give about 0.36 kg
          m^2 here, so 0.02-0.30 kg m^2 is r_y 0.31-0.41 m); mass.static_margin 0.03-0.15 of the
          mac; tail.efficiency (eta_t) 0.8-1.0.
        type: array
        items:
          type: object
          additionalProperties: false
          required: [key, lower, upper]
          properties:
            key: {type: string, description: "Dotted aircraft-file key, e.g. mass.static_margin."}
            lower: {type: number, description: "Lower bound of the fitted value."}
            upper: {type: number, description: "Upper bound of the fitted value."}
        default:
          - {key: parasite_drag_coefficient, lower: 0.005, upper: 0.04}
          - {key: lift_dependent_drag_factor, lower: 0.0, upper: 0.05}
          - {key: mass.body_iy_kgm2, lower: 0.02, upper: 0.30}
          - {key: mass.static_margin, lower: 0.03, upper: 0.15}
          - {key: tail.efficiency, lower: 0.8, upper: 1.0}
      starts:
        description: >-
          Starts of the multi-start fit besides the aircraft file's values: the first points of
          the (unscrambled, so reproducible without a seed) Sobol sequence over the bounds; each
          is a local least-squares fit, and the least robust cost wins [-].
        type: integer
        minimum: 0
        default: 3
      max_nfev:
        description: Residual evaluations of least_squares per start (those of the finite-difference Jacobian not counted) [-].
        type: integer
        minimum: 1
        default: 20
      diff_step:
        description: >-
          Relative finite-difference step of the Jacobian; well above the noise of the adaptive
          integrator at fit_rtol [-].
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
        default: 1.0e-3
      ftol:
        description: Relative change of the cost that stops the fit [-].
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
      xtol:
        description: Relative change of the parameters that stops the fit [-].
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
      fit_rtol:
        description: >-
          Integrator rtol (= atol) of the maneuver simulations during the fit; the end point is
          evaluated again at simulation.rtol and simulation.atol, and those numbers are reported [-].
        type: number
        exclusiveMinimum: 0
        maximum: 1.0e-2
        default: 1.0e-5
      fit_output_step_s:
        description: >-
          Output grid of the simulations during the fit (the peak alpha is sampled on it); the end
          point uses simulation.output_step_s [s].
        type: number
        exclusiveMinimum: 0
        maximum: 1.0
        default: 0.2
  trim:
    description: >-
      Chapter 2 trim, eqs. (2.11)-(2.16): a sweep over angle of attack and flaperon in the nominal morph
      state (Fig. 2.9), and trim along morphing schedules (Figs 2.11-2.12).
    type: object
    additionalProperties: false
    default: {}
    properties:
      sweep:
        description: Trim sweep in the nominal configuration.
        type: object
        additionalProperties: false
        default: {}
        properties:
          alpha_deg:
            <<: *grid
            description: "Fuselage angle of attack grid of the sweep (degrees)"
            default: {start: -3.0, stop: 10.0, step: 0.5}
          flaperon_deg:
            description: Symmetric flaperon settings of the sweep, in degrees.
            type: array
            minItems: 1
            items: {type: number, minimum: -20, maximum: 20}
            default: [0.0, 5.0, 10.0]
      maneuvers:
        description: >-
          Morphing schedules by name. Each gives alpha_deg [start, end] and optionally
          flaperon_deg, incidence_deg, boom_deg, tail_incidence_deg as [start, end] (default: the
          aircraft's nominal value); parameters vary linearly along the schedule.
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [alpha_deg]
          properties:
            alpha_deg: &pair {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: -90, maximum: 90}, description: "[start, end] in degrees"}
            flaperon_deg: *pair
            incidence_deg: *pair
            boom_deg: *pair
            tail_incidence_deg: *pair
        default:
          perch_initiation: {alpha_deg: [0.0, 5.0], incidence_deg: [0.0, -5.0], boom_deg: [-15.0, 45.0], tail_incidence_deg: [-15.0, 45.0]}
          pitch_up: {alpha_deg: [0.0, 5.0], boom_deg: [-15.0, -15.0], tail_incidence_deg: [-15.0, -15.0]}
      maneuver_steps:
        description: Number of trim points along each schedule.
        type: integer
        minimum: 2
        maximum: 1001
        default: 41
  stability:
    description: >-
      Chapter 2 linear longitudinal stability, eq. (2.17): the plant and its eigenvalues at
      every point of the trim sweep and of the morphing schedules (Figs 2.10, 2.13).
    type: object
    additionalProperties: false
    default: {}
    properties:
      fd_step_deg:
        description: >-
          Central-difference step of the stability derivatives in angle of attack and ruddervator,
          in degrees; pitch rate and angle-of-attack rate are stepped so that the tail's angle of
          attack moves by the same amount. The database is piecewise linear: a step well below its
          grid spacing gives the local slope (at a grid node the mean of the two neighbours), so
          the plant is the linearisation of the nonlinear equations of motion; larger steps
          average the slopes over the grid.
        type: number
        exclusiveMinimum: 0
        maximum: 5
        default: 0.01
      fd_speed_step:
        description: Central-difference step in speed, as a fraction of the trim speed [-].
        type: number
        exclusiveMinimum: 0
        maximum: 0.2
        default: 0.01
      figure_flaperon_deg:
        description: Flaperon setting (degrees) of the trim sweep drawn in Fig. 2.10; must be one of trim.sweep.flaperon_deg.
        type: number
        minimum: -20
        maximum: 20
        default: 5.0
  simulation:
    description: >-
      Chapter 2 maneuver simulation (eqs. (2.1)-(2.10); Figs 2.14-2.16): each maneuver of
      trim.maneuvers is commanded open loop as its quasi-static trim sequence, s = (t - t_start_s)
      / (t_end_s - t_start_s) clipped to [0, 1], and the longitudinal equations of motion (with the
      morphing inertia term) are integrated with scipy solve_ivp to t_final_s.
    type: object
    additionalProperties: false
    default: {}
    properties:
      t_start_s:
        description: Time at which the command starts (trim before it), in seconds.
        type: number
        minimum: 0
        default: 10.0
      t_end_s:
        description: Time at which the command ends (held constant after it), in seconds; above t_start_s.
        type: number
        exclusiveMinimum: 0
        default: 30.0
      t_final_s:
        description: End of the simulation, in seconds; at least t_end_s.
        type: number
        exclusiveMinimum: 0
        maximum: 3600
        default: 40.0
      method:
        description: Adaptive Runge-Kutta method of scipy.integrate.solve_ivp.
        type: string
        enum: [RK45, DOP853]
        default: RK45
      rtol:
        description: Relative tolerance of the integrator [-].
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
        default: 1.0e-8
      atol:
        description: Absolute tolerance of the integrator, in the units of each state (m/s, rad/s, rad, m) [state units].
        type: number
        exclusiveMinimum: 0
        maximum: 0.1
        default: 1.0e-8
      output_step_s:
        description: Spacing of the recorded time histories, in seconds.
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.05
      interpolation:
        description: Interpolation of the command between trim points of the sequence (in s).
        type: string
        enum: [linear, pchip]
        default: linear
  trajectories:
    description: >-
      Chapter 3 perching trajectory optimisation: each case is solved by Hermite-Simpson
      direct collocation with CasADi + IPOPT; nondimensional units (l = 2m/(rho S)).
    type: object
    additionalProperties: false
    default: {}
    properties:
      baseline:
        description: The values the sweeps hold fixed.
        type: object
        additionalProperties: false
        default: {}
        properties:
          thrust_to_weight: {description: "Maximum T/W of the baseline [-].", type: number, minimum: 0, maximum: 2, default: 0.1}
          alpha_max_deg: {description: "Largest |alpha| along the trajectory [deg].", type: number, exclusiveMinimum: 0, maximum: 90, default: 60.0}
          final_speed: {description: "Speed on the perch [sqrt(g l)].", type: number, minimum: 0, maximum: 2, default: 0.1}
      point_mass:
        description: Point-mass climb (alpha and thrust are the controls) and dive.
        type: object
        additionalProperties: false
        default: {}
        properties:
          alpha_max_deg: {description: "alpha_max sweep at the baseline T/W [deg].", type: array, items: {type: number, exclusiveMinimum: 0, maximum: 90}, default: [20.0, 30.0, 45.0, 60.0]}
          thrust_to_weight: {description: "T/W sweep at the baseline alpha_max [-].", type: array, items: {type: number, minimum: 0, maximum: 2}, default: [0.0, 0.05, 0.1, 0.25, 0.5]}
          final_speed: {description: "Final-speed sweep [sqrt(g l)].", type: array, items: {type: number, minimum: 0, maximum: 2}, default: [0.1, 0.3]}
      aircraft:
        description: Conventional (elevator) and morphing (wing incidence, boom, tail incidence; elevator 0) aircraft.
        type: object
        additionalProperties: false
        default: {}
        properties:
          configurations: {description: "Aircraft configurations to study.", type: array, items: {type: string, enum: [conventional, morphing]}, default: [conventional, morphing]}
          cg: {description: "c.g. positions of the c.g. sweep (keys of cg_static_margin).", type: array, items: {type: string}, default: [stable, neutral, unstable]}
          cg_static_margin: {description: "Static margin of each named c.g. (positive: ahead of the neutral point) [mac].", type: object, additionalProperties: {type: number, minimum: -0.5, maximum: 0.5}, default: {stable: 0.1, neutral: 0.0, unstable: -0.05}}
          thrust_to_weight: {description: "T/W sweep at the neutral c.g. [-].", type: array, items: {type: number, minimum: 0, maximum: 2}, default: [0.05, 0.1, 0.25]}
          alpha_max_deg: {description: "alpha_max sweep at the baseline T/W and neutral c.g. (Fig. 3.3; empty: no sweep) [deg].", type: array, items: {type: number, exclusiveMinimum: 0, maximum: 90}, default: []}
          alpha_max_configurations: {description: "Configurations swept over alpha_max_deg.", type: array, items: {type: string, enum: [conventional, morphing]}, default: [conventional]}
          actuators_within_database: {description: "Narrow the wing-incidence and boom ranges of Table 3.1 (+-90 deg) to the aerodynamic database's axes (aero.wingbody). Off by default: beyond the incidence axis the table continues the wings' share linearly and holds the centre body's (aerotable.continue_incidence), each blended with its own mixing state.", type: boolean, default: false}
      search:
        description: "The global search of every case: a scrambled-Sobol design of starts solved on the coarse mesh (coarse_intervals), the refine best of each batch solved on the fine mesh (n_intervals), then monotonic basin hopping from the best of the batches; each batch is a Snakemake job (rule trajectory_search)."
        type: object
        additionalProperties: false
        default: {}
        properties:
          seed: {description: "Seed of the designs and hops (combined with each case's name) [-].", type: integer, minimum: 0, default: 19}
          tolerance: {description: "A hop is kept if it improves the objective by more than this; a start within it of the optimum reaches the best [l].", type: number, exclusiveMinimum: 0, maximum: 0.1, default: 1.0e-3}
          point_mass:
            description: "Search budget of the point mass cases."
            type: object
            additionalProperties: false
            default: {}
            properties:
              starts: {description: "Design starts per case [-].", type: integer, minimum: 1, maximum: 4096, default: 32}
              batches: {description: "Jobs the design is split over (each also refines its best) [-].", type: integer, minimum: 1, maximum: 64, default: 2}
              refine: {description: "Best coarse optima of each batch solved again on the fine mesh [-].", type: integer, minimum: 1, maximum: 64, default: 3}
              hops: {description: "Basin hops at most [-].", type: integer, minimum: 0, maximum: 1000, default: 8}
              patience: {description: "Basin hopping stops after this many hops in a row without improvement [-].", type: integer, minimum: 1, maximum: 1000, default: 4}
              hop_scale: {description: "Relative size of a hop's perturbation [-].", type: number, exclusiveMinimum: 0, maximum: 2, default: 0.15}
              coarse_max_iter: {description: "IPOPT iteration cap of a coarse solve [-].", type: integer, minimum: 1, maximum: 100000, default: 150}
          aircraft:
            description: "Search budget of the aircraft cases."
            type: object
            additionalProperties: false
            default: {}
            properties:
              starts: {description: "Design starts per case [-].", type: integer, minimum: 1, maximum: 4096, default: 4}
              batches: {description: "Jobs the design is split over (each also refines its best) [-].", type: integer, minimum: 1, maximum: 64, default: 2}
              refine: {description: "Best coarse optima of each batch solved again on the fine mesh [-].", type: integer, minimum: 1, maximum: 64, default: 1}
              hops: {description: "Basin hops at most [-].", type: integer, minimum: 0, maximum: 1000, default: 2}
              patience: {description: "Basin hopping stops after this many hops in a row without improvement [-].", type: integer, minimum: 1, maximum: 1000, default: 1}
              hop_scale: {description: "Relative size of a hop's perturbation [-].", type: number, exclusiveMinimum: 0, maximum: 2, default: 0.1}
              coarse_max_iter: {description: "IPOPT iteration cap of a coarse solve [-].", type: integer, minimum: 1, maximum: 100000, default: 400}
      crosscheck:
        description: "The dissertation's method (simulated annealing, then SLSQP, on direct shooting) from its own random starts, beside the collocation search: every point-mass case and the aircraft cases listed."
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled: {description: "Run the cross-check.", type: boolean, default: true}
          starts: {description: "Random starts per case [-].", type: integer, minimum: 1, maximum: 1000, default: 4}
          seed: {description: "Seed of the random starts and of the annealing [-].", type: integer, minimum: 0, default: 7}
          nodes: {description: "PCHIP nodes per control [-].", type: integer, minimum: 3, maximum: 40, default: 8}
          annealing_maxiter: {description: "Iterations of dual_annealing per start [-].", type: integer, minimum: 0, maximum: 10000, default: 40}
          aircraft_cases: {description: "Conventional-aircraft cases cross-checked (names of rule trajectory's cases; the default config names its baseline).", type: array, items: {type: string}, default: []}
      V0_bounds: {description: "Bounds of the speed at the bottom of the dive; artificial: wide, and an optimum on them is flagged [sqrt(g l)].", type: array, items: {type: number, exclusiveMinimum: 0, maximum: 10}, minItems: 2, maxItems: 2, default: [0.3, 6.0]}
      n_intervals:
        description: Hermite-Simpson intervals of each phase.
        type: object
        additionalProperties: false
        default: {}
        properties:
          point_mass: {type: integer, minimum: 5, maximum: 1000, default: 60}
          climb: {type: integer, minimum: 5, maximum: 1000, default: 40}
          dive: {type: integer, minimum: 5, maximum: 1000, default: 40}
      coarse_intervals:
        description: Hermite-Simpson intervals of each phase on the search's coarse mesh.
        type: object
        additionalProperties: false
        default: {}
        properties:
          point_mass: {type: integer, minimum: 5, maximum: 1000, default: 30}
          climb: {type: integer, minimum: 5, maximum: 1000, default: 20}
          dive: {type: integer, minimum: 5, maximum: 1000, default: 20}
      control_smoothing:
        description: "epsilon of the control-smoothing penalty, per class [-]."
        type: object
        additionalProperties: false
        default: {}
        properties:
          point_mass: {type: number, minimum: 0, maximum: 1, default: 1.0e-4}
          aircraft: {type: number, minimum: 0, maximum: 1, default: 1.0e-3}
      mixing_transcription:
        description: "Aircraft cases: defects of the Goman-Khrabrov mixing states. exponential integrates eq. 13 exactly over each interval (L-stable: the dive's steps are 6-30 tau1 long); hermite-simpson treats them as every other state (it rings on such steps)."
        enum: [exponential, hermite-simpson]
        default: exponential
      dive_weight: {description: "Weight of the dive altitude against the undershoot in the cost [-].", type: number, minimum: 0, maximum: 1, default: 1.0e-2}
      joint_max_iter: {description: "IPOPT iteration cap of each fine-mesh NLP (a capped solve is recorded as failed) [-].", type: integer, minimum: 10, maximum: 100000, default: 1000}
      dive_priority:
        description: "Aircraft cases, joint method: weighted keeps the weighted optimum (undershoot + dive_weight x dive altitude); lexicographic then solves again for the least dive altitude with the undershoot held within lexicographic_tolerance of its optimum (the dissertation's priority). Why weighted is the default: docs/decisions.md, 'The lexicographic dive'."
        enum: [weighted, lexicographic]
        default: weighted
      lexicographic_tolerance: {description: "dive_priority lexicographic: how far the undershoot may rise above its optimum while the dive is shortened [l].", type: number, exclusiveMinimum: 0, maximum: 0.1, default: 1.0e-3}
      dive_start:
        description: "Aircraft cases: trim starts the dive in straight, level, trimmed flight at any speed the thrust allows, i.e. after a quasi-steady acceleration along the trim curve from cruise that costs time, not altitude (in the dissertation an unmodelled acceleration precedes the dive); cruise starts it in the cruise trim itself (the optimum is then a long acceleration that the dive mesh does not resolve)."
        enum: [trim, cruise]
        default: trim
      dive_max_time: {description: "Upper bound of the dive's duration; artificial: wide, and an optimum on it is flagged [sqrt(l/g)].", type: number, exclusiveMinimum: 0.1, maximum: 1000, default: 30.0}
      dive_grading: {description: "Aircraft cases: grading of the dive mesh toward the pull-up (last interval (1-g)/(1+g) of the first; 0: uniform) [-].", type: number, minimum: 0, exclusiveMaximum: 1, default: 0.5}
      mesh_refinement:
        description: "After the solve, RK45 runs from every mesh node to the next under the optimum's controls. Aircraft cases: intervals above half the tolerance are split and the joint NLP is solved again, until every interval is within it. Point-mass cases: every fine solve's climb mesh is doubled until it is (flight tolerance, max_intervals). An optimum still above the tolerance is flagged (bound mesh_resolution) and not counted."
        type: object
        additionalProperties: false
        default: {}
        properties:
          max_passes: {description: "Aircraft refinement passes at most (0: none) [-].", type: integer, minimum: 0, maximum: 20, default: 6}
          tolerance: {description: "Per-interval defect tolerance: flight states (V, gamma, q, theta, x, h; their nondimensional units), mixing states [-].", type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 2, maxItems: 2, default: [1.0e-2, 5.0e-2]}
          max_intervals: {description: "Intervals per phase at most [-].", type: integer, minimum: 5, maximum: 2000, default: 160}
      stall:
        description: Post-stall and dynamic-stall model, eqs. (3.10)-(3.15).
        type: object
        additionalProperties: false
        default: {}
        properties:
          flat_plate: {description: "Flat-plate coefficients past stall: dissertation (1.1 sin 2a, 0.9(1 - cos 2a)) or classic (sin 2a, 2 sin^2 a).", type: string, enum: [dissertation, classic], default: dissertation}
          p0_form: {description: "Form of the attached-flow fraction p0 of eq. (3.14): atan (as read), continuous (renormalised) or smooth (logistic, for the optimiser).", type: string, enum: [atan, continuous, smooth], default: smooth}
          tau1_chords: {description: "Goman-Khrabrov time constant tau1 = tau1_chords c/V, in chord lengths [-].", type: number, exclusiveMinimum: 0, maximum: 100, default: 4.0}
          tau2_chords: {description: "Goman-Khrabrov time constant tau2 = tau2_chords c/V, in chord lengths [-].", type: number, minimum: 0, maximum: 100, default: 1.5}
required:
  - seed
  - wing_study
  - airfoils
  - polar_grid
  - aircraft
  - aero
  - trim
  - simulation
  - trajectories
