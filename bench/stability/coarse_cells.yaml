# Stability map of the coarse ratio and the gas cells (docs/STABILITY.md): the settled 6 mm
# bed as coarse grains standing for 4, 2 and 1 mm grains (s = 1.5, 3, 6:
# particles.file_fine_diameter, as studies/coarse_s.yaml varies s), one map per s, the gas
# cell (0.5, 1, 2 cm: cell-to-particle volume ratios 1.1, 8.8, 71 for the 6 mm grains)
# across and the porosity scheme down. Each bed at 0.8 x its Ergun / bed-weight lift-off
# velocity (fixed, where the porosity sets the gradient), 0.1 s from the settled bed; the
# reference of each s is its scene's defaults (1 cm cells, auto: smoothed).
#   scripts/study bench/stability/coarse_cells.yaml --jobs 1 && bench/stability/classify.py bench/stability/coarse_cells.yaml
# About 10 minutes on one core. Needs runs/settle_6mm/bed.h5.
name: stability_coarse_cells
set:
  run.duration: 0.1
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: s1.5
    scene: scenes/bed_cg_4mm.yaml
    reference: scenes/bed_cg_4mm.yaml
    velocities: [0.84]
  - name: s3
    scene: scenes/bed_cg_2mm.yaml
    reference: scenes/bed_cg_2mm.yaml
    velocities: [0.52]
  - name: s6
    scene: scenes/bed_cg_2mm.yaml
    reference: {scene: scenes/bed_cg_2mm.yaml, set: {particles.file_fine_diameter: 0.001}}
    set: {particles.file_fine_diameter: 0.001}
    velocities: [0.25]
grid:
  fluid.cells: [[20, 60, 20], [10, 30, 10], [5, 15, 5]]
  coupling.porosity_scheme: [centre, divided, smoothed]
