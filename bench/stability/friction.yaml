# Stability map of the contact law, continued (docs/STABILITY.md): the Coulomb friction mu
# against the restitution e at the paper's k_n = 1e4 N/m, on the resolved 6 mm bed below
# lift-off (1.0 m/s) and bubbling (1.8 m/s), 0.1 s each from the settled bed (settled at
# mu = 0.1).
#   scripts/study bench/stability/friction.yaml --jobs 1 && bench/stability/classify.py bench/stability/friction.yaml
# About 7 minutes on one core (2026-12-16, loaded VM). Needs runs/settle_6mm/bed.h5.
name: stability_friction
velocities: [1.0, 1.8]
set:
  run.duration: 0.1
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: 6mm
    scene: scenes/bed_6mm.yaml
    reference: scenes/bed_6mm.yaml
grid:
  dem.friction: [0.0, 0.1, 0.5, 1.0]
  dem.restitution: [0.1, 0.5, 1.0]
