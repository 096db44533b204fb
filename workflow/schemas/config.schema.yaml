# JSON schema of config/config.yaml: types, ranges and defaults of every key.
#
# Snakemake's `validate()` fills in the defaults below before any rule sees the config, so a key
# left out of config/config.yaml takes the value given here. Every key has a description: the
# config reference in the docs is generated from this file.
#
# The `$schema` is draft 2020-12 because that is the validator snakemake.utils.validate always
# uses (it warns on any other identifier); the keywords used here (type, minimum,
# exclusiveMinimum as a number, maximum, default, required, additionalProperties, items,
# minItems) mean the same in draft-07.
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
        description: Aspect ratio b^2/S of the flat (a = 0) wing.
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
required:
  - seed
  - wing_study
