# Stability map of the contact law on beds settled at each stiffness (docs/STABILITY.md):
# as bench/stability/contacts.yaml, k_n against e on the resolved 6 mm bed below lift-off
# (1.0 m/s) and bubbling (1.8 m/s), 0.1 s each, but every stiffness starts from the bed
# settled at that stiffness (bench/stability/resettle_6mm.yaml, runs/settle_6mm_k<k>/bed.h5),
# so that what is measured is the stiffness, not the pop of a bed settled at another one.
# Two knobs in one variant (the stiffness and its bed), so the variants are written out,
# named as a grid names them.
#   for k in 1e3 1e5 1e6; do scripts/run bench/stability/resettle_6mm.yaml --out runs/settle_6mm_k$k --set dem.stiffness=$k; done
#   scripts/study bench/stability/contacts_resettled.yaml --jobs 1 && bench/stability/classify.py bench/stability/contacts_resettled.yaml
# About 21 minutes on one core (2026-12-16, loaded VM; the resettling 11 more). Needs runs/settle_6mm/bed.h5 and runs/settle_6mm_k{1e3,1e5,1e6}/bed.h5.
name: stability_contacts_resettled
velocities: [1.0, 1.8]
set:
  run.duration: 0.1
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: 6mm
    scene: scenes/bed_6mm.yaml
    reference: scenes/bed_6mm.yaml
variants:
  - name: stiffness=1.0e3,restitution=0.1
    set: {dem.stiffness: 1.0e3, dem.restitution: 0.1, particles.file: runs/settle_6mm_k1e3/bed.h5}
  - name: stiffness=1.0e3,restitution=0.5
    set: {dem.stiffness: 1.0e3, dem.restitution: 0.5, particles.file: runs/settle_6mm_k1e3/bed.h5}
  - name: stiffness=1.0e3,restitution=1.0
    set: {dem.stiffness: 1.0e3, dem.restitution: 1.0, particles.file: runs/settle_6mm_k1e3/bed.h5}
  - name: stiffness=1.0e4,restitution=0.1
    set: {dem.stiffness: 1.0e4, dem.restitution: 0.1, particles.file: runs/settle_6mm/bed.h5}
  - name: stiffness=1.0e4,restitution=0.5
    set: {dem.stiffness: 1.0e4, dem.restitution: 0.5, particles.file: runs/settle_6mm/bed.h5}
  - name: stiffness=1.0e4,restitution=1.0
    set: {dem.stiffness: 1.0e4, dem.restitution: 1.0, particles.file: runs/settle_6mm/bed.h5}
  - name: stiffness=1.0e5,restitution=0.1
    set: {dem.stiffness: 1.0e5, dem.restitution: 0.1, particles.file: runs/settle_6mm_k1e5/bed.h5}
  - name: stiffness=1.0e5,restitution=0.5
    set: {dem.stiffness: 1.0e5, dem.restitution: 0.5, particles.file: runs/settle_6mm_k1e5/bed.h5}
  - name: stiffness=1.0e5,restitution=1.0
    set: {dem.stiffness: 1.0e5, dem.restitution: 1.0, particles.file: runs/settle_6mm_k1e5/bed.h5}
  - name: stiffness=1.0e6,restitution=0.1
    set: {dem.stiffness: 1.0e6, dem.restitution: 0.1, particles.file: runs/settle_6mm_k1e6/bed.h5}
  - name: stiffness=1.0e6,restitution=0.5
    set: {dem.stiffness: 1.0e6, dem.restitution: 0.5, particles.file: runs/settle_6mm_k1e6/bed.h5}
  - name: stiffness=1.0e6,restitution=1.0
    set: {dem.stiffness: 1.0e6, dem.restitution: 1.0, particles.file: runs/settle_6mm_k1e6/bed.h5}
