# One scenario, three models (README: "JSBSim as a model"): the c172p trimmed straight and level at 3000 ft and
# 95 KTAS, the thrust stepped up to 1500 N at t = 5 s (over 2 s) while pitch holds the airspeed: a steady climb.
# Flown by JSBSim here (model: jsbsim: the preset names JSBSim's c172p); `flightsim run --model paper` and
# `--model point-mass` fly the same file with our models.
name: jsbsim-climb
description: Trimmed level at 3000 ft, 95 KTAS; thrust to 1500 N at 5 s, pitch holding 95 KTAS
duration: 60 s
dt: 0.01 s
model: jsbsim
world:
  atmosphere: isa
  origin: {latitude_deg: 64.13, longitude_deg: -21.94, altitude: 0 m}
aircraft: c172p
initial:
  altitude: 3000 ft
  speed: 95 kt
  heading: 0 deg
  trim: level
controls:
  limits: {max_thrust: 2200 N}
  hold: {pitch: {true_airspeed: 95 kt}}
  script:
    - {at: 5 s, thrust: {to: 1500 N, over: 2 s}}
outputs: {log_rate: 20 Hz}
