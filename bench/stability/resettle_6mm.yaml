# The settled 6 mm bed (runs/settle_6mm/bed.h5, settled at k_n = 1e4 N/m) settled again at
# another stiffness, DEM only, until still (rms speed below 1 mm/s): a saved bed keeps its
# overlaps, so restarted at 10x the stiffness every contact pushes with 10x the force that
# held it and the bed pops (docs/STABILITY.md, contact map). bench/stability/contacts_resettled.yaml
# starts each stiffness from its own bed:
#   for k in 1e3 1e5 1e6; do scripts/run bench/stability/resettle_6mm.yaml --out runs/settle_6mm_k$k --set dem.stiffness=$k; done
name: resettle_6mm
description: the settled 6 mm bed settled again at another stiffness (DEM only)

box:
  lo: [0.0, 0.0, 0.0]
  hi: [0.1, 0.3, 0.1]

fluid:
  model: none

dem:
  stiffness: 1.0e4
  restitution: 0.5
  friction: 0.1
  threads: 1

particles:
  file: runs/settle_6mm/bed.h5

coupling:
  interval: 1.0e-3

run:
  duration: 0.4
  settle_speed: 1.0e-3
  settle_min_time: 0.05

output:
  frame_interval: 0.05
