# How far the thresholds of the reconstructed test rotor could lie, given only
# what the paper states: configuration 3 (rotors/config3.yaml) with every
# reconstructed unknown that one rotor-file path (or a group of them) holds
# drawn from its plausible range (docs/validation.md, section 5).  The
# unknowns that set station positions or disk inertias (central disk width,
# flat position, end-disk diameter, bearing land length) are not varied here:
# they change several derived numbers at once (scripts/reconstruction.py).
#
# Quick version: 128 Latin hypercube cases on a 3 cm mesh, about a minute
# on two cores (five at most on a busy machine).  studies/reconstruction-full.yaml is the Sobol version.
rotor: ../rotors/config3.yaml
name: reconstruction
description: "plausible-range uncertainty of configuration 3's threshold (docs/validation.md)"
fixed:
  analysis.max_field_length: 3 cm          # thresholds within 10 rpm of the converged mesh (docs/validation.md, section 7)
parameters:
  - name: elastic_modulus
    path: materials.steel.elastic_modulus
    distribution: {type: uniform, low: 200 GPa, high: 212 GPa}
  - name: density
    path: materials.steel.density
    distribution: {type: uniform, low: 7800 kg/m^3, high: 7870 kg/m^3}
  - name: central_mass
    path: stations.center.mass
    distribution: {type: uniform, low: 10 kg, high: 30 kg}
  - name: body_diameter
    paths: [sections.body_left_outer.shape.diameter, sections.body_center.shape.diameter,
            sections.body_right_outer.shape.diameter]
    distribution: {type: uniform, low: 6.51 cm, high: 8.89 cm}
  - name: journal_diameter
    paths: [sections.overhang_left.shape.diameter, sections.overhang_right.shape.diameter]
    distribution: {type: uniform, low: 6 cm, high: 7 cm}
  - name: bearing_stiffness
    paths: [supports.bearing_left.stiffness, supports.bearing_right.stiffness]
    distribution: {type: log-uniform, low: 1e7 N/m, high: 1.5e8 N/m}
  - name: bearing_damping
    paths: [supports.bearing_left.damping, supports.bearing_right.damping]
    distribution: {type: log-uniform, low: 5000 N*s/m, high: 1.5e5 N*s/m}
sampling: {method: latin-hypercube, cases: 128, seed: 1975}
analysis:
  type: threshold
  speed_from: 4000 rpm
  speed_to: 20000 rpm
  speed_count: 65
  running_speeds: [8000 rpm, 8750 rpm, 9500 rpm]   # 8750 rpm: the paper's observed threshold
