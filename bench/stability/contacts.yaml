# Stability map of the contact law (docs/STABILITY.md): the normal stiffness k_n against the
# restitution e on the resolved 6 mm bed below lift-off (1.0 m/s, 0.75 x its measured
# lift-off velocity of 1.39 m/s) and bubbling (1.8 m/s), 0.1 s each from the settled bed
# (settled at k_n = 1e4 N/m). The DEM step follows the contact time (0.05 t_c), so the cost
# grows as sqrt(k_n): a k_n = 1e6 point takes ten times the DEM steps of the reference.
#   scripts/study bench/stability/contacts.yaml --jobs 1 && bench/stability/classify.py bench/stability/contacts.yaml
# About 16 minutes on one core (2026-12-16, loaded VM). Needs runs/settle_6mm/bed.h5.
name: stability_contacts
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
  dem.stiffness: [1.0e3, 1.0e4, 1.0e5, 1.0e6]
  dem.restitution: [0.1, 0.5, 1.0]
