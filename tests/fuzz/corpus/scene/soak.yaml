# The soak scene (bench/soak/run): four 3 mm grains bouncing on a gas inflow in a small box
# with a 3 x 6 x 3 gas grid and a short coupling interval, so that 10^5 coupling steps
# (10 s simulated) take minutes: every message of a coupling step, many times over.
name: soak
description: a few particles on a small gas grid, for the soak benchmark

box:
  lo: [0.0, 0.0, 0.0]
  hi: [0.03, 0.06, 0.03]

gas:
  density: 1.2
  viscosity: 1.8e-5
  inflow_velocity: 0.5

fluid:
  model: mac
  cells: [3, 6, 3]

dem:
  stiffness: 1.0e4
  restitution: 0.5
  friction: 0.1
  threads: 1

particles:
  list:
    - {diameter: 0.003, position: [0.008, 0.010, 0.008]}
    - {diameter: 0.003, position: [0.022, 0.015, 0.008]}
    - {diameter: 0.003, position: [0.008, 0.020, 0.022]}
    - {diameter: 0.003, position: [0.022, 0.025, 0.022]}

coupling:
  interval: 1.0e-4
  drag_law: di_felice

run:
  duration: 10.0

measure:
  probe_low: 0.005
  probe_high: 0.05

output:
  frame_interval: 1.0
