# 737 climb at full throttle from 10000 ft holding 250 KCAS (the speed limit below 10000 ft), wings level.
# The jet's thrust falls with altitude, so the rate of climb falls slowly through the window.
description: 737 full-throttle climb, 107000 lb, holding 250 KCAS from 10000 ft
aircraft: "737"
start:
  altitude: 10000 ft
  calibrated_airspeed: 250 kt
  weight: 107000 lb   # the 737 as loaded: 83000 lb empty and 24000 lb of fuel (it has no point masses)
  loading: fuel
  heading: 90 deg
manoeuvre:
  kind: climb
  throttle: 1.0
duration: 90 s
window: {start: 30 s, end: 90 s}
models: [paper, paper_gamma, point_mass]   # paper_gamma is a replay pairing only
regression:
  default: 0.01%   # runs are bit-identical; this only allows for floating-point noise across platforms
# Issue 8's limits on the point-mass model's prediction (it flies the case on its own from the preset).
fidelity:
  point_mass: {climb_rate: 10%, flight_path_angle: 10%}
# The replay's limits (issue 5; flightsim validate --replay, a kinematic check): within 10% on the c172p's figures.
# What the replay measures against these limits: validation/README.md's replay tables (rendered from
# validation/reference/replay/, python -m flightsim_cli.validation.readme_tables).
# The paper's models claim none.
replay_fidelity:
  point_mass: {climb_rate: 10%, flight_path_angle: 10%}
reference: ../reference/737-climb.json
