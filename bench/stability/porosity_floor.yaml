# Stability map of the porosity floor (docs/STABILITY.md): coupling.porosity_floor against
# the gas cell (0.5, 1, 2 cm) with the centre scheme (a grain's whole volume in the cell of
# its centre: on 0.5 cm cells one 6 mm grain is 0.88 of a cell, two drive the porosity
# below zero), on the s = 3 coarse bed (6 mm for 2 mm) at 0.8 x its lift-off velocity,
# 0.1 s from the settled bed; the reference is the centre scheme at the scene's 1 cm cells
# and floor 0.1.
#   scripts/study bench/stability/porosity_floor.yaml --jobs 1 && bench/stability/classify.py bench/stability/porosity_floor.yaml
# About 4 minutes on one core (2026-12-16, loaded VM); 2 min 43 s with the floor-share guard,
# which refuses four points at their start (2026-12-16 23:38 UTC). Needs runs/settle_6mm/bed.h5.
name: stability_porosity_floor
set:
  run.duration: 0.1
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: s3
    scene: scenes/bed_cg_2mm.yaml
    reference: scenes/bed_cg_2mm.yaml
    set: {coupling.porosity_scheme: centre}
    velocities: [0.52]
grid:
  fluid.cells: [[20, 60, 20], [10, 30, 10], [5, 15, 5]]
  coupling.porosity_floor: [0.05, 0.1, 0.2, 0.3]
