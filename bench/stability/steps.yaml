# Stability map of the two steps (docs/STABILITY.md): the DEM step as a fraction of the
# contact time against the coupling interval (= the gas step), on the resolved 6 mm bed
# bubbling at 1.8 m/s (1.3 x lift-off), 0.25 s each from the settled bed.
#   scripts/study bench/stability/steps.yaml --jobs 2 && bench/stability/classify.py bench/stability/steps.yaml
# About 10 minutes on 2 cores. Needs runs/settle_6mm/bed.h5.
name: stability_steps
velocities: [1.8]
set:
  run.duration: 0.25
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: 6mm
    scene: scenes/bed_6mm.yaml
    reference: scenes/bed_6mm.yaml
grid:
  dem.time_step_fraction: [0.02, 0.05, 0.1, 0.2]
  coupling.interval: [1.0e-3, 2.0e-3, 4.0e-3, 8.0e-3]
