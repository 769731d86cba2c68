# 737 level turn at 30 degrees of bank at cruise altitude. The rudder loop's default gain (0.2) is the one
# that holds here: jsbsim-notes.md's 0.5 drove a growing Dutch roll on the 737 at 30000 ft.
description: 737 level turn at 30 deg of bank, 250 KCAS, 30000 ft, 107000 lb
aircraft: "737"
start:
  altitude: 30000 ft
  calibrated_airspeed: 250 kt
  weight: 107000 lb   # the 737 as loaded: 83000 lb empty and 24000 lb of fuel
  loading: fuel
  heading: 90 deg
manoeuvre:
  kind: level_turn
  bank: 30 deg
duration: 90 s
window: {start: 30 s, end: 90 s}
models: [paper, paper_gamma, point_mass]   # paper_gamma is a replay pairing only
regression:
  default: 0.01%   # runs are bit-identical; this only allows for floating-point noise across platforms
  # The point-mass model holds these turns level: its altitude change is rounding (0 to 2e-9 ft), which a
  # relative band cannot hold when the arithmetic changes; 0.001 ft is far below any flight.
  point_mass: {altitude_change: {absolute: 0.001 ft, relative: 0.01%}}
# Issue 8's limits on the point-mass model's prediction (it flies the case on its own from the preset).
fidelity:
  point_mass: {turn_rate: 10%, turn_radius: 10%}
# The replay's limits (issue 5; flightsim validate --replay, a kinematic check): within 10% on the c172p's figures.
# What the replay measures against these limits: validation/README.md's replay tables (rendered from
# validation/reference/replay/, python -m flightsim_cli.validation.readme_tables).
# The paper's models claim none (they cannot turn).
replay_fidelity:
  point_mass: {turn_rate: 10%, turn_radius: 10%}
reference: ../reference/737-turn.json
