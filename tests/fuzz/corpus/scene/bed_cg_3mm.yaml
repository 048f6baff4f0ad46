# The paper's fluidised bed (PAPER.md §4): coarse 6 mm for 3 mm. The settled bed of
# scenes/settle_6mm.yaml (run it first: scripts/run scenes/settle_6mm.yaml) in the
# 0.1 x 0.3 x 0.1 m box on 10 x 30 x 10 gas cells, with gas entering the base at
# gas.inflow_velocity (--set gas.inflow_velocity=0.8 changes it). The bed pressure
# gradient between the probes at 0.02 m and 0.12 m goes to run.h5 and summary.json.
name: bed_cg_3mm
description: fluidised bed, coarse 6 mm for 3 mm

box:
  lo: [0.0, 0.0, 0.0]
  hi: [0.1, 0.3, 0.1]

gas:
  density: 1.2
  viscosity: 1.8e-5
  inflow_velocity: 0.6   # superficial, m/s

fluid:
  model: mac
  cells: [10, 30, 10]

dem:
  stiffness: 1.0e4
  restitution: 0.5
  friction: 0.1

particles:
  file: runs/settle_6mm/bed.h5
  file_fine_diameter: 0.003   # each 6 mm grain stands for 8.0 grains of 3 mm (s = 2.0)

coupling:
  interval: 1.0e-3       # the fluid step
  drag_law: di_felice
  porosity_scheme: auto  # smoothed for 6 mm grains on 1 cm cells, centre for 2 mm

run:
  duration: 2.0

measure:
  probe_low: 0.02
  probe_high: 0.12

output:
  frame_interval: 0.05
