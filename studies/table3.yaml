# The paper's Table 3 on a short window: the wall time of the resolved 4, 3 and 2 mm beds
# over that of the 6 mm coarse grains standing for them (s = 1.5, 2, 3), with the paper's
# constant stiffness and with kappa-scaled contacts, at one fixed-bed velocity each (about
# half of lift-off), without skipping, for 0.02 s of gas (20 coupling steps: the resolved
# 2 mm bed costs about 12 s a step here, so 2 s would take 7 h). The time of a short
# window includes the start (reading the bed, the first mapping), which favours the
# resolved beds slightly; docs/STUDY.md gives the per-step costs beside it.
# Needs runs/settle_{6,4,3,2}mm/bed.h5.
name: table3
set:
  run.duration: 0.02
  dem.threads: 2
  fluid.threads: 2
beds:
  - name: 4mm
    scene: scenes/bed_cg_4mm.yaml
    reference: scenes/bed_4mm.yaml
    velocities: [0.5]
  - name: 3mm
    scene: scenes/bed_cg_3mm.yaml
    reference: scenes/bed_3mm.yaml
    velocities: [0.4]
  - name: 2mm
    scene: scenes/bed_cg_2mm.yaml
    reference: scenes/bed_2mm.yaml
    velocities: [0.3]
  - name: 1.5mm
    scene: scenes/bed_cg_2mm.yaml
    set: {particles.file_fine_diameter: 0.0015}
    velocities: [0.25]
  - name: 1mm
    scene: scenes/bed_cg_2mm.yaml
    set: {particles.file_fine_diameter: 0.001}
    velocities: [0.15]
variants:
  - name: constant_k
  - name: kappa_k
    set: {dem.coarse_contact_scaling: kappa}
