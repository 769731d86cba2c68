# c172p full-throttle climb at maximum gross weight. Sanity figures (shared/docs/jsbsim-notes.md): about
# 880 ft/min between 30 and 60 s, gamma ~6.5 deg, theta ~11 deg, thrust ~506 lbf. JSBSim trims straight and
# level at 76 KCAS, then the throttle goes to full and the autopilot holds 76 KCAS by pitch, wings level.
description: c172p full-throttle climb, 2400 lb, holding 76 KCAS from 500 ft
aircraft: c172p
start:
  altitude: 500 ft
  calibrated_airspeed: 76 kt
  weight: 2400 lb
  loading: payload
  payload_stations: [1, 2, 3]   # co-pilot and both passengers: 1880 lb as loaded + 3 x 173.3 lb
  heading: 0 deg
manoeuvre:
  kind: climb
  throttle: 1.0
  mixture: 1.0
duration: 60 s
window: {start: 30 s, end: 60 s}   # the power-up transient is over by 30 s
models: [paper, paper_gamma, point_mass]   # paper_gamma is a replay pairing only
regression:
  default: 0.01%   # runs are bit-identical; this only allows for floating-point noise across platforms
# Issue 8's limits on the point-mass model's prediction (it flies the case on its own from the preset).
fidelity:
  point_mass: {climb_rate: 5%, flight_path_angle: 0.5 deg}
# The replay's limits (issue 5; flightsim validate --replay, a kinematic check): rate of climb within 5%, flight-path angle within 0.5 deg.
# What the replay measures against these limits: validation/README.md's replay tables (rendered from
# validation/reference/replay/, python -m flightsim_cli.validation.readme_tables).
# The paper's models claim none.
replay_fidelity:
  point_mass: {climb_rate: 5%, flight_path_angle: 0.5 deg}
reference: ../reference/c172p-climb.json
