# perchpipe: the default study (A. M. Wickenheiser's dissertation).
#
# Every key, its type, range and default is described in workflow/schemas/config.schema.yaml;
# a key left out here takes the schema's default. After an edit, `snakemake -j2` reruns only the
# jobs that depend on the changed value (`snakemake -n` shows which).
#
# Write floats with a digit after the point and a signed exponent: 1.0e+6, not 1e6 (YAML 1.1
# reads 1e6 as a string).

seed: 20260101             # seed of every random number generator (integer >= 0)

# Chapter 1: gull-wing study with the modified Weissinger lifting line (Table 1.1, Figs 1.3-1.9)
wing_study:
  span_m: 2.0              # span b of the flat wing [m]
  aspect_ratio: 10.0       # aspect ratio b^2/S of the flat wing [-]
  alpha_deg: 3.0           # root angle of attack [deg]
  rho_kgpm3: 1.225         # air density [kg/m^3]
  speed_mps: 1.0           # free-stream speed U [m/s]
  m: 101                   # terms of the Multhopp sine series [-]
  M: 101                   # points of the spanwise trapezoid rule [-]
  table_a: [0.0, 0.1, 0.2]           # gull parameter a of the rows of Table 1.1 [-]
  sweep_a:                           # sweep of a: numpy.linspace(start, stop, num) [-]
    start: 0.0
    stop: 0.2
    num: 21
  distribution_a: [0.0, 0.1, 0.2]    # values of a plotted in Figs 1.3-1.8 [-]
  twist_max_deg: 5.0       # largest twist theta_max for the c.p. shift of Fig. 1.9 [deg]

# Chapter 2 §3: section airfoils of the ARES-C stand-in (docs/methods/ch2-aircraft.md) and their polars, one
# job per airfoil -> results/polars/<key>.parquet. source: neuralfoil (name = UIUC database name,
# NACA 4-digit name or path to a .dat file) or file (path = XFOIL polar or CSV; see docs/howto.md).
airfoils:
  center_body:             # blended centre body: reflexed flying-wing section (Hepperle MH 45, 9.85 %)
    source: neuralfoil
    name: mh45
    hinge_x_over_c: 0.75   # flap hinge line [x/c]
  wing_root:               # outboard wing panel, root (Selig-Donovan SD7062, 14 %)
    source: neuralfoil
    name: sd7062
    hinge_x_over_c: 0.75   # flaperon hinge line [x/c]
  wing_tip:                # outboard wing panel, tip (SD7037, 9.2 %)
    source: neuralfoil
    name: sd7037
    hinge_x_over_c: 0.75   # flaperon hinge line [x/c]
  tail:                    # inverted-V tail (NACA 0009); ruddervators ~75 % of the tail area
    source: neuralfoil
    name: naca0009
    hinge_x_over_c: 0.25   # ruddervator hinge line [x/c]

# Grid and settings of the NeuralFoil polars
polar_grid:
  alpha_deg: {start: -20.0, stop: 25.0, step: 0.5}   # angle of attack [deg]
  flap_deg: [-20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0]   # flap, + trailing edge down [deg]
  reynolds: [5.0e+4, 1.0e+5, 2.0e+5, 4.0e+5, 8.0e+5]  # chord Reynolds number [-]
  model_size: large        # NeuralFoil network size
  n_crit: 9.0              # e^N transition criterion [-]

# Chapter 2: the ARES-C aircraft (every dimension, mass and convention lives in this file)
aircraft: config/aircraft/ares_c.yaml

# Chapter 2: aerodynamic database (Table 2.1), lifting line with the polars above.
# Wing-body grid x boom angles: 21 x 7 x 9 x 12 = 15876 rows; tail 41 x 17 = 697 rows.
aero:
  m: 101                     # Multhopp terms (and trapezoid points) of both lifting lines [-]
  rho_kgpm3: 1.225           # air density for the section Reynolds numbers [kg/m^3]
  reference_speed_mps: 10.0  # speed for the section Reynolds numbers (Re = rho V c / mu) [m/s]
  viscosity_pas: 1.81e-5     # dynamic viscosity of air [Pa s]
  section_alpha_deg: {start: -20.0, stop: 25.0, step: 0.25}  # resampled section polars [deg]
  tolerance_rad: 1.0e-7      # convergence of the effective angles in the section iteration [rad]
  max_iterations: 300        # cap of that iteration (non-converged cases are flagged) [-]
  wingbody:
    alpha_deg: {start: -5.0, stop: 15.0, step: 1.0}        # Table 2.1: -5 to 15 deg
    incidence_deg: {start: -15.0, stop: 0.0, step: 2.5}    # Table 2.1: -15 to 0 deg
    flaperon_deg: {start: -20.0, stop: 20.0, step: 5.0}    # Table 2.1: -20 to 20 deg
    boom_deg: {start: -15.0, stop: 95.0, step: 10.0}       # Table 2.1: -15 to 45 deg, continued past Table 3.1's 90 deg (the downwash at the tail only)
    shards: 4                # parallel jobs for the wing-body table [-]
  tail:
    alpha_deg: {start: -20.0, stop: 20.0, step: 1.0}       # tail angle of attack [deg]
    elevator_deg: {start: -20.0, stop: 20.0, step: 2.5}    # Table 2.1: -20 to 20 deg
    shards: 2                # parallel jobs for the tail table [-]

# Chapter 2 (issue 18): the stand-in's assumed [A] parameters fitted to the published Chapter 2
# behaviour (resources/dissertation/calibration_targets.csv) by bounded least squares; trim,
# stability, simulate and trajectory use the calibrated aircraft. Only keys the aero database
# does not depend on may be listed; the bounds keep a plausible 2 m, 40 N airframe.
calibration:
  enabled: true              # false: the artifacts carry fitted = initial (the aircraft file as it is)
  parameters:
    - {key: parasite_drag_coefficient, lower: 0.005, upper: 0.04}   # C_D0 on S; typical 0.01-0.03 [-]
    - {key: lift_dependent_drag_factor, lower: 0.0, upper: 0.05}     # ΔK of ΔK C_L^2; Oswald factor >= 0.55 at AR 5.7 [-]
    - {key: mass.body_iy_kgm2, lower: 0.02, upper: 0.30}             # body pitch inertia; whole-aircraft r_y 0.31-0.41 m [kg m^2]
    - {key: mass.static_margin, lower: 0.03, upper: 0.15}            # typical 0.03-0.15 [mac]
    - {key: tail.efficiency, lower: 0.8, upper: 1.0}                 # eta_t, typical 0.8-1.0 [-]
  starts: 3                  # multi-start: Sobol starts over the bounds besides the aircraft file's values [-]
  max_nfev: 20               # residual evaluations of least_squares per start (Jacobian ones not counted) [-]
  diff_step: 1.0e-3          # relative finite-difference step of the Jacobian [-]
  ftol: 1.0e-4               # relative cost change that stops the fit [-]
  xtol: 1.0e-4               # relative step that stops the fit [-]
  fit_rtol: 1.0e-5           # integrator rtol = atol of the simulations during the fit (the end point at simulation's) [-]
  fit_output_step_s: 0.2     # output grid of those simulations (where the peak alpha is sampled) [s]

# Chapter 2: trim, stability and maneuvers (Figs 2.9-2.16)
trim:
  sweep:
    alpha_deg: {start: -3.0, stop: 10.0, step: 0.5}   # Fig 2.9 range [deg]
    flaperon_deg: [0.0, 5.0, 10.0]                     # symmetric flaperon settings [deg]
  # Morphing schedules, each parameter linear from its first to its second value (Fig 2.11).
  # Perch initiation: "a wing incidence rotation by 5 deg and a rotation of the tail boom downward by
  # 60 deg" -- with the boom down positive that is -15 -> 45 deg, Table 2.1's whole range; the tail
  # incidence (from the boom) follows the boom "to keep the tail surface horizontal". The pitch-up
  # has "no geometrical reconfiguration": the cruise configuration of Table 3.1 (docs/decisions.md).
  maneuvers:
    perch_initiation:
      alpha_deg: [0.0, 5.0]
      incidence_deg: [0.0, -5.0]
      boom_deg: [-15.0, 45.0]
      tail_incidence_deg: [-15.0, 45.0]
    pitch_up:
      alpha_deg: [0.0, 5.0]
      boom_deg: [-15.0, -15.0]
      tail_incidence_deg: [-15.0, -15.0]
  maneuver_steps: 41        # trim points along each schedule [-]

# Chapter 2: linear longitudinal stability at every trim point (Eq. 17, Figs 2.10, 2.13)
stability:
  fd_step_deg: 0.01          # central-difference step in alpha and elevator (rates: the same tail angle) [deg]
  fd_speed_step: 0.01        # central-difference step in speed, as a fraction of the trim speed [-]
  figure_flaperon_deg: 5.0   # flaperon setting of the sweep drawn in Fig 2.10 (dissertation: 5 deg) [deg]

# Chapter 2: 3-DOF simulation of each maneuver of trim.maneuvers ((2.5)-(2.10); Figs 2.14-2.16):
# its trim sequence is commanded open loop from t_start_s to t_end_s (constant before and after).
simulation:
  t_start_s: 10.0            # command starts [s]
  t_end_s: 30.0              # command ends [s]
  t_final_s: 40.0            # end of the simulation [s]
  method: RK45               # solve_ivp method: RK45 or DOP853
  rtol: 1.0e-8               # relative tolerance of the integrator [-]
  atol: 1.0e-8               # absolute tolerance of the integrator [state units]
  output_step_s: 0.05        # spacing of the recorded time histories [s]
  interpolation: linear      # command between trim points: linear or pchip (in s)

# Chapter 3: perching trajectory optimisation (Chapter 3; Figs 3.3, 3.8-3.23), one job per case.
# Nondimensional units: lengths in l = 2m/(rho S), speeds in sqrt(g l), time in sqrt(l/g).
# Cases are sweeps about the baseline: point mass over alpha_max, T/W and final speed; the
# conventional and morphing aircraft over the c.g. (at the baseline T/W) and over T/W (neutral c.g.).
trajectories:
  baseline: {thrust_to_weight: 0.1, alpha_max_deg: 60.0, final_speed: 0.1}
  point_mass:
    alpha_max_deg: [20.0, 30.0, 45.0, 60.0]
    thrust_to_weight: [0.0, 0.05, 0.1, 0.25, 0.5]
    final_speed: [0.1, 0.3]
  aircraft:
    configurations: [conventional, morphing]
    cg: [stable, neutral, unstable]
    cg_static_margin: {stable: 0.1, neutral: 0.0, unstable: -0.05}   # c.g. ahead of the neutral point [mac]
    thrust_to_weight: [0.05, 0.1, 0.25]
    alpha_max_deg: [30.0, 45.0, 60.0]        # Fig. 3.3: full perches of the conventional aircraft [deg]
    alpha_max_configurations: [conventional]
    actuators_within_database: false  # true: wing incidence and boom limited to the database's axes (Table 2.1) instead of Table 3.1's ranges
  # the global search of every case (issue 19): a scrambled-Sobol design of starts on the coarse mesh,
  # the best of each batch refined on the fine mesh, then monotonic basin hopping from the best
  search:
    seed: 19                 # with the case's name, the seed of its design and its hops [-]
    tolerance: 1.0e-3        # a hop must improve the objective by more than this; a start within it "reaches the best" [l]
    point_mass: {starts: 32, batches: 2, refine: 3, hops: 8, patience: 4, hop_scale: 0.15, coarse_max_iter: 150}
    aircraft: {starts: 4, batches: 2, refine: 1, hops: 2, patience: 1, hop_scale: 0.1, coarse_max_iter: 400}
  crosscheck: {enabled: true, starts: 4, seed: 7, nodes: 8, annealing_maxiter: 40, aircraft_cases: [conventional_T0p1_a60_vf0p1_neutral]}
  V0_bounds: [0.3, 6.0]      # speed at the bottom of the dive; wide, an optimum on it is flagged [sqrt(g l)]
  n_intervals: {point_mass: 60, climb: 40, dive: 40}       # Hermite-Simpson intervals per phase of the fine mesh (the dive mesh graded toward its pull-up) [-]
  coarse_intervals: {point_mass: 30, climb: 20, dive: 20}  # the search's coarse mesh [-]
  control_smoothing: {point_mass: 1.0e-4, aircraft: 1.0e-3}  # epsilon of the control-smoothing penalty (see README) [-]
  mixing_transcription: exponential  # aircraft: mixing states integrated exactly per interval (L-stable), or hermite-simpson
  dive_weight: 1.0e-2        # cost = undershoot + dive_weight * dive altitude (docs/decisions.md, "The dive's priority") [-]
  joint_max_iter: 1000       # IPOPT iteration cap of a fine-mesh solve [-]
  dive_priority: weighted    # aircraft: the weighted optimum (or: lexicographic, then the least dive with the undershoot held)
  lexicographic_tolerance: 1.0e-3  # how far the undershoot may rise meanwhile [l]
  dive_start: trim           # the dive starts in level trim at any speed (the quasi-steady acceleration from cruise is unmodelled, Section 3.4), or in the cruise trim itself
  dive_max_time: 30.0        # longest dive; wide, an optimum on it is flagged [sqrt(l/g)]
  dive_grading: 0.5          # aircraft: dive mesh refined toward the pull-up (0: uniform) [-]
  mesh_refinement: {max_passes: 6, tolerance: [1.0e-2, 5.0e-2], max_intervals: 160}   # per-interval RK45 defect tolerance (flight states, mixing states): the aircraft splits intervals above it, the point mass doubles its climb mesh; an optimum still above is flagged
  stall:
    flat_plate: dissertation # dissertation (1.1 sin 2a, 0.9(1 - cos 2a)) or classic (sin 2a, 2 sin^2 a)
    p0_form: smooth          # smooth logistic p0 for the optimiser (atan: eq. 14 as read)
    tau1_chords: 4.0         # Goman-Khrabrov tau1 = tau1_chords c/V [-]
    tau2_chords: 1.5         # Goman-Khrabrov tau2 = tau2_chords c/V [-]
