# A tiny bed for the tests of scripts/study: 80 grains of 6 mm poured from a lattice into a
# 3 x 9 x 3 cm box with gas from the base (a few seconds of wall time per 0.05 s).
name: tiny_bed
description: a tiny poured bed with gas, for tests

box:
  lo: [0.0, 0.0, 0.0]
  hi: [0.03, 0.09, 0.03]

gas:
  density: 1.2
  viscosity: 1.8e-5
  inflow_velocity: 0.5

fluid:
  model: mac
  cells: [3, 9, 3]

dem:
  stiffness: 1.0e4
  restitution: 0.5
  friction: 0.1

particles:
  fill:
    diameter: 0.006
    count: 80
    region: {lo: [0.0, 0.0, 0.0], hi: [0.03, 0.034, 0.03]}
    spacing: 0.0066
    jitter: 0.0002

coupling:
  interval: 1.0e-3
  drag_law: di_felice

run:
  duration: 0.05

measure:
  probe_low: 0.005
  probe_high: 0.025

output:
  frame_interval: 0.02
