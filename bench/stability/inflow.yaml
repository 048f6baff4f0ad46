# Stability map of the inflow velocity (docs/STABILITY.md): v0 from 1 to 3 m/s (0.75 to
# 2.2 x the measured lift-off velocity of 1.39 m/s) across, the coupling interval (= the gas
# step) down, on the resolved 6 mm bed under its lid (dem.walls.y_max: true, the top wall
# 0.1 m above the settled bed's surface), 0.2 s each from the settled bed: at 3 m/s the bed
# is thrown against the lid. The reference of each velocity is the scene at a 0.5 ms
# interval (the scene's 1 ms is a point of the map). The open top (dem.walls.y_max: false) is not built yet: add
# false to the grid once particles leaving the box are removed and counted.
#   scripts/study bench/stability/inflow.yaml --jobs 1 && bench/stability/classify.py bench/stability/inflow.yaml --across v0 --down interval
# About 9 minutes on one core (2026-12-16, loaded VM); 6 min 53 s with the guards, which refuse
# the six points above the gas CFL and stop the 3 m/s ones at the lid (2026-12-16 23:28 UTC). Needs runs/settle_6mm/bed.h5.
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
grid:
  coupling.interval: [1.0e-3, 2.0e-3, 4.0e-3]
  dem.walls.y_max: [true]
