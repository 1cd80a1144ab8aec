# A two-pole generator-like rotor on two plain journal bearings: the kind of
# machine in which an asymmetric shaft meets strongly anisotropic bearings.
#
# The slotted body of a two-pole rotor is stiffer across the poles than
# across the slots; here its principal second moments differ by 6 per cent
# (an explicit section; the winding's mass rides on the body stations without
# adding stiffness).  Both bearings are plain cylindrical journal bearings
# whose eight coefficients follow from load, geometry and oil at every speed
# (short-bearing theory), so the supports are anisotropic and the rotating-frame
# equations periodic: asymrotor solves them by Hill's method.
#
# Illustrative proportions, not a particular machine: 3.0 m bearing span,
# body 0.25 m across and 2.2 m long, journals 0.12 m, about 1080 kg; each
# bearing carries half the rotor's weight.
#
# asymrotor: threshold 4237 rpm (oil whip of the plain bearings, at about twice
# the first forward critical speed of 2190 rpm); stable at the 3000 rpm running
# speed of a 50 Hz two-pole machine.  Checked against the Floquet reference in
# docs/validation.md.
name: generator_journal
description: "Two-pole generator-like rotor (slotted body, 6 % stiffness asymmetry) on two plain journal bearings (short-bearing model)"
include_shaft_mass: true

materials:
  steel: {elastic_modulus: "207 GPa", poisson_ratio: 0.29, density: "7850 kg/m^3"}

stations:
  - {name: coupling_end, z: "0 m"}
  - {name: bearing_drive, z: "0.25 m"}
  - {name: body_start, z: "0.65 m"}
  # the winding's copper and wedges, lumped on the body (no stiffness)
  - {name: body_quarter, z: "1.2 m", mass: "45 kg"}
  - {name: body_middle, z: "1.75 m", mass: "45 kg"}
  - {name: body_three_quarter, z: "2.3 m", mass: "45 kg"}
  - {name: body_end, z: "2.85 m"}
  - {name: bearing_exciter, z: "3.25 m"}
  - {name: exciter_end, z: "3.55 m", mass: "60 kg", transverse_inertia: "1.2 kg m^2", polar_inertia: "1.5 kg m^2"}

sections:
  - {name: coupling_journal, from: coupling_end, to: body_start, material: steel, shape: {type: circle, diameter: "0.12 m"}}
  # the slotted body: area and principal second moments of a 0.25 m rotor with
  # the winding slots across one axis (6 % apart)
  - {name: body, from: body_start, to: body_end, material: steel,
     shape: {type: explicit, area: "0.0440 m^2", second_moment_xi: "1.62e-4 m^4", second_moment_eta: "1.72e-4 m^4", shear_coefficient: 0.85}}
  - {name: exciter_journal, from: body_end, to: exciter_end, material: steel, shape: {type: circle, diameter: "0.12 m"}}

supports:
  - name: bearing_drive
    station: bearing_drive
    journal_bearing: {load: "5300 N", diameter: "0.12 m", length: "0.06 m", clearance: "90 um", viscosity: "0.018 Pa*s"}
  - name: bearing_exciter
    station: bearing_exciter
    journal_bearing: {load: "5300 N", diameter: "0.12 m", length: "0.06 m", clearance: "90 um", viscosity: "0.018 Pa*s"}

probes: [coupling_end, bearing_drive, body_middle, bearing_exciter, exciter_end]

analysis:
  speed_from: "500 rpm"
  speed_to: "6000 rpm"
  speed_count: 23
  max_field_length: "0.2 m"
