# A design grid: configuration 3 (rotors/config3.yaml) over the bearings'
# damping and the central mass, both bearings moved together; the threshold
# of each of the 6 x 5 designs over the rotor file's speed range, on a 3 cm
# mesh (about a minute on two cores).
rotor: ../rotors/config3.yaml
fixed:
  analysis.max_field_length: 3 cm
parameters:
  - name: bearing_damping
    paths: [supports.bearing_left.damping, supports.bearing_right.damping]
    grid: {from: 5000 N*s/m, to: 1.5e5 N*s/m, count: 6, spacing: log}
  - name: central_mass
    path: stations.center.mass
    grid: {from: 12 kg, to: 20 kg, count: 5}
sampling: {method: grid}
analysis:
  running_speeds: [8750 rpm]
