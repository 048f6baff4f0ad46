# The automatic coupling interval (coupling.interval: auto; docs/STABILITY.md "Automatic
# coupling interval") against fixed ones, on the resolved 6 mm bed below lift-off (0.8 m/s)
# and bubbling (1.8 m/s), 0.25 s each from the settled bed; the reference is the scene's
# fixed 1 ms. A fixed 4 ms is stopped by the gas's guard in the bubbling bed, 8 ms is
# refused up front; under auto with those as the longest interval both run.
#   scripts/study bench/stability/auto.yaml --jobs 1 && bench/stability/classify.py bench/stability/auto.yaml
# About 15 minutes on one core. Needs runs/settle_6mm/bed.h5.
name: stability_auto
velocities: [0.8, 1.8]
set:
  run.duration: 0.25
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: 6mm
    scene: scenes/bed_6mm.yaml
    reference: scenes/bed_6mm.yaml
variants:
  - name: fixed_4ms
    set: {coupling.interval: 4.0e-3}
  - name: fixed_8ms
    set: {coupling.interval: 8.0e-3}
  - name: auto_max_4ms
    set: {coupling.interval: auto, coupling.max_interval: 4.0e-3}
  - name: auto_max_8ms
    set: {coupling.interval: auto, coupling.max_interval: 8.0e-3}
