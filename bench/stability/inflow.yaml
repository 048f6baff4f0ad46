# Stability map of the inflow velocity (docs/STABILITY.md): v0 from 1 to 3 m/s (0.75 to
# 2.2 x the measured lift-off velocity of 1.39 m/s) across, the coupling interval (= the gas
# step) down, on the resolved 6 mm bed, 0.2 s each from the settled bed, twice: under its lid
# (bed 6mm: dem.walls.y_max: true, the top wall 0.1 m above the settled bed's surface; at
# 3 m/s the bed is thrown against it) and with an open top (bed 6mm_open: y_max: false, the
# grains that leave the box removed and counted). The reference of each velocity is its
# bed's scene at a 0.5 ms interval (the scene's 1 ms is a point of the map).
#   scripts/study bench/stability/inflow.yaml --jobs 1 && bench/stability/classify.py bench/stability/inflow.yaml --across v0 --down interval
# About 7 to 9 minutes per bed on one core (2026-12-16, loaded VM: the lid's 6 min 53 s with the guards,
# which refuse the six points above the gas CFL and stop the 3 m/s ones at the lid). Needs runs/settle_6mm/bed.h5.
name: stability_inflow
velocities: [1.0, 1.5, 2.0, 2.5, 3.0]
set:
  run.duration: 0.2
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: 6mm
    scene: scenes/bed_6mm.yaml
    reference: {scene: scenes/bed_6mm.yaml, set: {coupling.interval: 5.0e-4}}
  - name: 6mm_open
    scene: scenes/bed_6mm.yaml
    set: {dem.walls.y_max: false}
    reference: {scene: scenes/bed_6mm.yaml, set: {coupling.interval: 5.0e-4, dem.walls.y_max: false}}
grid:
  coupling.interval: [1.0e-3, 2.0e-3, 4.0e-3]
