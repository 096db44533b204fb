# ARES-C morphing aircraft: stand-in geometry (spec equations.md §2.1, pipeline.md §3.3).
#
# The dissertation gives span (about 2 m), weight (about 40 N), the configuration (blended
# wing-body, outboard wings with variable incidence and flaperons, inverted V-tail on a rotating
# boom with variable incidence and ruddervators ~75 % of the tail area) and the ranges of
# Tables 2.1 and 3.1. Everything marked [A] is assumed here (not in the source).
#
# Axes: x aft from the nose (= root leading edge of the centre body), y to the right wing tip,
# z up; lengths in metres, angles in degrees.
# Sign conventions:
#   incidence_deg (i_w)   outboard wing panels rotated nose-up positive (a twist change there)
#   flaperon_deg (δa)     symmetric flaperons, trailing edge down positive
#   boom_deg (θ_b)        tail boom rotated DOWN positive about the hinge [A: Table 3.1, docs/decisions.md]
#   tail_incidence_deg (θ_t)  tail chord relative to the BOOM, leading edge down positive, so the
#                         tail's incidence to the fuselage axis is θ_b − θ_t and θ_t = θ_b is a level
#                         tail [R: "to keep the tail surface horizontal as the tail boom rotates";
#                         docs/decisions.md]
#   elevator_deg (δe)     symmetric ruddervators, trailing edge down positive
name: ARES-C
mass_kg: 4.08                 # W = 40 N [V L899]
gravity_mps2: 9.80665
parasite_drag_coefficient: 0.01  # [A] C_D0 on S of the fuselage pod, boom and struts (the lifting line has none); calibrated
lift_dependent_drag_factor: 0.0  # [A] ΔK of a drag ΔK C_L² beyond the lifting line (interference, trim drag); calibrated

wing:                         # blended wing-body as one lifting line
  span_m: 2.0                 # [V L897]
  center_body_semispan_m: 0.25 # [A] centre body |y| <= 0.25 m
  center_body_chord_m: 0.60   # [A]
  root_chord_m: 0.35          # [A] outboard panel chord at y = 0.25 m
  tip_chord_m: 0.20           # [A]
  quarter_chord_x_m: 0.15     # [A] straight, unswept quarter-chord line at x = 0.15 m
  transition_m: 0.04          # [A] width over which the chord blends from body to panel (keeps c(y) continuous)
  flaperon:                   # [A] symmetric flaperons on the outboard panels
    inner_y_m: 0.45
    outer_y_m: 0.95
  airfoils:                   # lofted linearly in |y| between stations [V L918-926, names A]
    center_body: 0.0          # key of config airfoils: |y| station in metres
    wing_root: 0.25
    wing_tip: 1.0

tail:                         # inverted V-tail, acting through its horizontal projection
  area_m2: 0.10               # [A] true area of both panels
  panel_span_m: 0.60          # [A] tip-to-tip length measured along the two panels
  taper: 1.0                  # [A]
  dihedral_deg: 30.0          # [A] panel angle from horizontal (inverted V: panels point down)
  # Pitch forces of a V-tail = flat tail of the same panels times cos^2(dihedral) (Purser &
  # Campbell, NACA Rep. 823): the normal force of each panel is cos(Γ) of a flat panel's, and its
  # vertical component is cos(Γ) of that.
  airfoil: tail
  hinge_x_m: 0.55             # [A] boom hinge on the centre body
  hinge_z_m: 0.0
  boom_length_m: 0.80         # [A] hinge to tail quarter chord (Ch. 2 §2)
  efficiency: 0.95            # [A] dynamic-pressure ratio eta_t at the tail

mass:                         # [A] point-mass split; I_y about the c.g. ~ 0.37 kg m^2 at cruise
  tail_mass_kg: 0.20          # tail surfaces, servos: lumped at the tail quarter chord
  boom_mass_kg: 0.10          # uniform rod from hinge to tail
  body_iy_kgm2: 0.05          # everything else about its own c.g.
  body_cg_z_m: 0.0
  # x of the rest-of-aircraft c.g. is set by the trim stage so that the whole aircraft's c.g.
  # sits static_margin * mac ahead of the neutral point in the nominal configuration [A, Ch. 2 §2].
  static_margin: 0.05

nominal:                      # cruise configuration (Table 3.1 nominal)
  incidence_deg: 0.0
  flaperon_deg: 0.0
  boom_deg: -15.0            # Table 3.1: the boom 15 deg up, its lower bound
  tail_incidence_deg: -15.0  # Table 3.1; from the boom, so the cruise tail is level (θ_b − θ_t = 0)
  elevator_deg: 0.0

limits:                       # Table 2.1 (database ranges) and Table 3.1 (actuators)
  incidence_deg: [-90.0, 90.0]
  boom_deg: [-15.0, 90.0]
  tail_incidence_deg: [-90.0, 90.0]
  elevator_deg: [-20.0, 20.0]
  flaperon_deg: [-20.0, 20.0]
  rate_dps:
    incidence: 20.0
    boom: 20.0
    tail_incidence: 20.0
    elevator: 40.0
