# How the coarse-grain error grows with s (docs/STUDY.md): the settled 6 mm bed standing
# for 4, 3, 2, 1.5 and 1 mm grains (s = 1.5 to 6) below lift-off, at 0.4 and 0.8 of each
# bed's Ergun / bed-weight lift-off velocity, with the paper's constant stiffness and with
# kappa-scaled contacts; the resolved 4 and 3 mm beds as references (asleep once still,
# run.skip.sleep: their gradient unchanged to 5e-8, docs/PERFORMANCE.md). Each point stops
# once its gradient is steady. About 25 minutes on 2 cores, two points at a time. Needs
# runs/settle_{6,4,3}mm/bed.h5.
name: coarse_s
set:
  run.duration: 0.5
  run.stop_when: {tolerance: 1.0e-3, window: 0.05}
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: 4mm
    scene: scenes/bed_cg_4mm.yaml
    reference: {scene: scenes/bed_4mm.yaml, set: {run.skip.sleep: true}}
    velocities: [0.42, 0.84]
  - name: 3mm
    scene: scenes/bed_cg_3mm.yaml
    reference: {scene: scenes/bed_3mm.yaml, set: {run.skip.sleep: true}}
    velocities: [0.35, 0.7]
  - name: 2mm
    scene: scenes/bed_cg_2mm.yaml
    velocities: [0.26, 0.52]
  - name: 1.5mm
    scene: scenes/bed_cg_2mm.yaml
    set: {particles.file_fine_diameter: 0.0015}
    velocities: [0.2, 0.4]
  - name: 1mm
    scene: scenes/bed_cg_2mm.yaml
    set: {particles.file_fine_diameter: 0.001}
    velocities: [0.12, 0.25]
variants:
  - name: constant_k
  - name: kappa_k
    set: {dem.coarse_contact_scaling: kappa}
  # The resolved 2-4 mm beds map porosity by the centre scheme (coupling.porosity_scheme
  # auto: grains of at most 0.4 cells), the 6 mm coarse grains by the smoothed one; this
  # variant compares like with like.
  - name: constant_k_centre
    set: {coupling.porosity_scheme: centre}
