# c172p level turn at 60 degrees of bank. JSBSim trims a steady turn at the bank (do_trim mode 5), then the
# autopilot holds the bank, 3000 ft by pitch, 95 KCAS by throttle and zero sideslip by rudder.
# The steepest: the c172p needs 86% throttle at the trim; the altitude and speed loops settle within the
# limits by 30 s (airspeed within 0.7 kt).
description: c172p level turn at 60 deg of bank, 95 KCAS, 3000 ft, 1880 lb
aircraft: c172p
start:
  altitude: 3000 ft
  calibrated_airspeed: 95 kt
  weight: 1880 lb   # the c172p as loaded: 1500 lb empty, a 180 lb pilot, 200 lb of fuel
  heading: 0 deg
manoeuvre:
  kind: level_turn
  bank: 60 deg
duration: 60 s
window: {start: 30 s, end: 60 s}
models: [paper, paper_gamma, point_mass]   # paper_gamma is a replay pairing only
regression:
  default: 0.01%   # runs are bit-identical; this only allows for floating-point noise across platforms
  # The point-mass model holds these turns level: its altitude change is rounding (0 to 2e-9 ft), which a
  # relative band cannot hold when the arithmetic changes; 0.001 ft is far below any flight.
  point_mass: {altitude_change: {absolute: 0.001 ft, relative: 0.01%}}
# Issue 8's limits on the point-mass model's prediction (it flies the case on its own from the preset).
fidelity:
  point_mass: {turn_rate: 2%, turn_radius: 3%}
# The replay's limits (issue 5; flightsim validate --replay, a kinematic check): turn rate within 2%, radius within 3%.
# What the replay measures against these limits: validation/README.md's replay tables (rendered from
# validation/reference/replay/, python -m flightsim_cli.validation.readme_tables).
# Causes (validation/README.md, "The replay"): JSBSim's turn drag is above its straight-flight drag at the
# same C_L (the turn's pitch rate: more up-elevator, with its drag), so the point mass, with pitch and thrust
# held, flies faster and is still speeding up at 60 s; JSBSim turns below g tan(phi)/V.
# The paper's models claim none (they cannot turn).
replay_fidelity:
  point_mass: {turn_rate: 2%, turn_radius: 3%}
reference: ../reference/c172p-turn-60.json
