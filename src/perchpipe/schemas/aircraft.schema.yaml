# JSON schema of an aircraft file (config/aircraft/*.yaml): types, ranges and required keys.
#
# perchpipe.aircraft.schema.validate checks a file against it (all errors at once, each naming
# the file and the dotted key) and then runs the cross-field checks a schema cannot express:
# airfoil stations and flaperon inside the semispan, the centre body inside the span, every
# limits pair ordered, every nominal value inside its limit, tail + boom lighter than the
# aircraft. The workflow does this while it is parsed, before any job runs.
#
# Conventions: lengths in metres, angles in degrees, the unit in each key's name. Numbers accept
# integers and floats but not booleans; non-finite numbers (.nan, .inf) are rejected; an
# `integer` (none so far) would reject 4.0. Every object has fixed keys (additionalProperties:
# false) except wing.airfoils, whose keys are airfoil names. No key has a default: the file
# states the whole aircraft.
#
# Ranges: a sign or a zero the physics forbids is excluded exactly (a length, chord, area, mass
# or inertia must be > 0); the upper bounds are generous plausibility bounds for a small
# perching UAV (the stand-in is a 2 m, 4 kg aircraft) whose job is to catch a unit slip such as
# millimetres or grams typed for metres or kilograms, not to limit the design.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: perchpipe aircraft file
description: >-
  One aircraft (spec equations.md §2.1): wing-body, V-tail on a rotating boom, mass split,
  cruise configuration and actuator limits. Axes: x aft from the nose, y to the right wing tip,
  z up.
type: object
additionalProperties: false
required: [name, mass_kg, gravity_mps2, parasite_drag_coefficient, lift_dependent_drag_factor, wing, tail, mass, nominal, limits]
properties:
  name:
    description: Name of the aircraft, for labels and file metadata.
    type: string
    minLength: 1
  mass_kg:
    description: >-
      Total mass m of the aircraft, in kg (W = m g). At most 1000 kg: a plausibility bound that
      catches a mass in grams.
    type: number
    exclusiveMinimum: 0
    maximum: 1000
  gravity_mps2:
    description: >-
      Gravitational acceleration g, in m/s^2 (9.80665 standard). Positive (it acts along -z by
      construction, so -9.8 is a sign error); 1-30 spans every solar-system body with a surface
      an aircraft could fly at, from the Moon (1.6) to Jupiter's cloud tops (24.8).
    type: number
    minimum: 1
    maximum: 30
  parasite_drag_coefficient:
    description: >-
      Parasite drag coefficient C_D0 on the wing area S of what the lifting line does not see
      (fuselage pod, boom, tail boom fairings, landing struts), added to the wing-body drag at
      every state, attached or separated. In [0, 0.1]: small UAVs of this size have 0.005-0.03;
      0.1 would be a brick.
    type: number
    minimum: 0
    maximum: 0.1
  lift_dependent_drag_factor:
    description: >-
      Lift-dependent drag factor ΔK beyond the lifting line's induced and the sections' profile
      drag (wing-body interference, the blended centre body's cross flow, trim drag): the
      wing-body drag gains ΔK C_L², scaled by the wing-body's attached share in separated flow. In
      [0, 0.2]: 0.2 would halve the Oswald factor of an aspect-ratio-6 wing.
    type: number
    minimum: 0
    maximum: 0.2

  wing:
    description: >-
      The blended wing-body as one lifting line: a centre body of constant chord, a linear
      blend, then two tapered outboard panels (which rotate with the wing incidence), with a
      straight unswept quarter-chord line.
    type: object
    additionalProperties: false
    required: [span_m, center_body_semispan_m, center_body_chord_m, root_chord_m, tip_chord_m,
               quarter_chord_x_m, transition_m, flaperon, airfoils]
    properties:
      span_m:
        description: Tip-to-tip span b, in metres (at most 100 m, which catches millimetres).
        type: number
        exclusiveMinimum: 0
        maximum: 100
      center_body_semispan_m:
        description: >-
          Half-width of the centre body, in metres: it spans |y| <= this value. Must be less
          than the semispan b/2 (checked against span_m).
        type: number
        exclusiveMinimum: 0
        maximum: 50
      center_body_chord_m:
        description: Chord of the centre body, in metres.
        type: number
        exclusiveMinimum: 0
        maximum: 20
      root_chord_m:
        description: Chord of the outboard panel at its root (y = center_body_semispan_m), in metres.
        type: number
        exclusiveMinimum: 0
        maximum: 20
      tip_chord_m:
        description: Chord of the outboard panel at the tip (y = b/2), in metres.
        type: number
        exclusiveMinimum: 0
        maximum: 20
      quarter_chord_x_m:
        description: >-
          x of the straight quarter-chord line, in metres aft of the nose. A coordinate: any
          sign is valid.
        type: number
      transition_m:
        description: >-
          Spanwise width over which the chord blends from the body's to the panel's, in metres,
          ending at center_body_semispan_m (keeps c(y) continuous). Must be less than
          center_body_semispan_m (checked).
        type: number
        exclusiveMinimum: 0
        maximum: 50
      flaperon:
        description: >-
          Symmetric flaperons on the outboard panels, between two stations |y| (checked:
          center_body_semispan_m <= inner_y_m < outer_y_m <= b/2).
        type: object
        additionalProperties: false
        required: [inner_y_m, outer_y_m]
        properties:
          inner_y_m:
            description: Inner end |y| of each flaperon, in metres.
            type: number
            minimum: 0
          outer_y_m:
            description: Outer end |y| of each flaperon, in metres.
            type: number
            exclusiveMinimum: 0
      airfoils:
        description: >-
          Airfoil stations, lofted linearly in |y| between them: airfoil name (a key of the
          config's airfoils) to its station |y| in metres. Stations must be distinct and inside
          the semispan, 0 <= |y| <= b/2 (checked against span_m).
        type: object
        minProperties: 1
        propertyNames:
          type: string
          minLength: 1
        additionalProperties:
          description: Station |y| of the airfoil [m].
          type: number
          minimum: 0

  tail:
    description: >-
      The inverted V-tail on a boom that rotates about a hinge on the centre body; its pitch
      forces are those of the flat tail of the same panels times cos^2(dihedral).
    type: object
    additionalProperties: false
    required: [area_m2, panel_span_m, taper, dihedral_deg, airfoil, hinge_x_m, hinge_z_m,
               boom_length_m, efficiency]
    properties:
      area_m2:
        description: True area of both tail panels together, in m^2.
        type: number
        exclusiveMinimum: 0
        maximum: 100
      panel_span_m:
        description: Tip-to-tip length of the tail measured along its two panels, in metres.
        type: number
        exclusiveMinimum: 0
        maximum: 100
      taper:
        description: >-
          Taper ratio of the tail panels, tip chord / root chord (dimensionless); 1 is
          rectangular. In (0, 1.5]: zero would be a pointed tip with no chord, and a tip much
          wider than the root is not a tail this model is meant for.
        type: number
        exclusiveMinimum: 0
        maximum: 1.5
      dihedral_deg:
        description: >-
          Panel angle Γ from the horizontal, in degrees, in [0, 90): 90 would leave no pitch
          force (cos^2 Γ = 0).
        type: number
        minimum: 0
        exclusiveMaximum: 90
      airfoil:
        description: Airfoil of the tail (a key of the config's airfoils).
        type: string
        minLength: 1
      hinge_x_m:
        description: x of the boom hinge, in metres aft of the nose (a coordinate, any sign).
        type: number
      hinge_z_m:
        description: z of the boom hinge, in metres, up positive (a coordinate, any sign).
        type: number
      boom_length_m:
        description: Boom length from the hinge to the tail quarter chord, in metres.
        type: number
        exclusiveMinimum: 0
        maximum: 100
      efficiency:
        description: >-
          Tail efficiency eta_t, the ratio of the dynamic pressure at the tail to the free
          stream's (dimensionless), in (0, 1.2]: below 1 in the wing's wake, a little above 1 in
          a propeller slipstream.
        type: number
        exclusiveMinimum: 0
        maximum: 1.2

  mass:
    description: >-
      Point-mass split of the aircraft (the tail and boom move with the boom angle); the body's
      c.g. x is placed by the trim stage from the static margin.
    type: object
    additionalProperties: false
    required: [tail_mass_kg, boom_mass_kg, body_iy_kgm2, body_cg_z_m, static_margin]
    properties:
      tail_mass_kg:
        description: >-
          Mass of the tail surfaces and servos, lumped at the tail quarter chord, in kg. Tail
          and boom together must be lighter than mass_kg (checked).
        type: number
        exclusiveMinimum: 0
        maximum: 1000
      boom_mass_kg:
        description: Mass of the boom, a uniform rod from the hinge to the tail, in kg.
        type: number
        exclusiveMinimum: 0
        maximum: 1000
      body_iy_kgm2:
        description: >-
          Pitch inertia of everything but the tail and boom about its own c.g., in kg m^2.
        type: number
        exclusiveMinimum: 0
        maximum: 1000
      body_cg_z_m:
        description: z of the body's c.g., in metres, up positive (a coordinate, any sign).
        type: number
      static_margin:
        description: >-
          Static margin in the nominal configuration, as a fraction of the mean aerodynamic
          chord (dimensionless; positive: c.g. ahead of the neutral point). In [-0.5, 0.5], the
          range of the config's trajectories.aircraft.cg_static_margin: beyond half a chord the
          aircraft is either untrimmable or uncontrollably unstable, and 5 is a percentage typed
          for a fraction.
        type: number
        minimum: -0.5
        maximum: 0.5

  nominal:
    description: >-
      The cruise configuration (Table 3.1 nominal), in degrees; each value must lie inside its
      range in limits (checked).
    type: object
    additionalProperties: false
    required: [incidence_deg, flaperon_deg, boom_deg, tail_incidence_deg, elevator_deg]
    properties:
      incidence_deg:
        description: Wing incidence i_w of the outboard panels, nose-up positive, in degrees.
        $ref: "#/$defs/angle_deg"
      flaperon_deg:
        description: Symmetric flaperon deflection δa, trailing edge down positive, in degrees.
        $ref: "#/$defs/angle_deg"
      boom_deg:
        description: >-
          Boom angle θ_b, rotated down positive about the hinge (the tail moves down and the boom
          pitches nose-up by θ_b), in degrees.
        $ref: "#/$defs/angle_deg"
      tail_incidence_deg:
        description: >-
          Tail incidence θ_t relative to the boom, leading edge down positive, in degrees: the
          tail's incidence to the fuselage axis is θ_b − θ_t, so θ_t = θ_b is a level tail
          (Table 3.1's nominal −15°/−15°).
        $ref: "#/$defs/angle_deg"
      elevator_deg:
        description: Symmetric ruddervator deflection δe, trailing edge down positive, in degrees.
        $ref: "#/$defs/angle_deg"

  limits:
    description: >-
      Ranges (Table 2.1, Table 3.1) of the morphing angles and controls, each [lo, hi] in
      degrees with lo < hi (checked), and the actuator rate limits.
    type: object
    additionalProperties: false
    required: [incidence_deg, boom_deg, tail_incidence_deg, elevator_deg, flaperon_deg, rate_dps]
    properties:
      incidence_deg:
        description: Range [lo, hi] of the wing incidence i_w, in degrees.
        $ref: "#/$defs/range_deg"
      boom_deg:
        description: Range [lo, hi] of the boom angle θ_b, in degrees.
        $ref: "#/$defs/range_deg"
      tail_incidence_deg:
        description: Range [lo, hi] of the tail incidence θ_t, in degrees.
        $ref: "#/$defs/range_deg"
      elevator_deg:
        description: Range [lo, hi] of the elevator δe, in degrees.
        $ref: "#/$defs/range_deg"
      flaperon_deg:
        description: Range [lo, hi] of the flaperons δa, in degrees.
        $ref: "#/$defs/range_deg"
      rate_dps:
        description: >-
          Actuator rate limits, in degrees per second, each > 0 (a zero rate would freeze the
          surface) and at most 1000 (fast hobby servos reach about 600).
        type: object
        additionalProperties: false
        required: [incidence, boom, tail_incidence, elevator]
        properties:
          incidence:
            description: Rate limit of the wing incidence, in deg/s.
            $ref: "#/$defs/rate_dps"
          boom:
            description: Rate limit of the boom, in deg/s.
            $ref: "#/$defs/rate_dps"
          tail_incidence:
            description: Rate limit of the tail incidence, in deg/s.
            $ref: "#/$defs/rate_dps"
          elevator:
            description: Rate limit of the elevator, in deg/s.
            $ref: "#/$defs/rate_dps"

$defs:
  angle_deg:
    description: An angle in degrees, in [-180, 180].
    type: number
    minimum: -180
    maximum: 180
  range_deg:
    description: A range [lo, hi] of an angle, in degrees, each end in [-180, 180] and lo < hi.
    type: array
    minItems: 2
    maxItems: 2
    items:
      type: number
      minimum: -180
      maximum: 180
  rate_dps:
    description: An actuator rate limit, in deg/s.
    type: number
    exclusiveMinimum: 0
    maximum: 1000
