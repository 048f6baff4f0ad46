# The demo's study (scripts/demo ends with it; about 5 minutes on 2 cores): the paper's
# resolved 6 mm bed and its 6 mm coarse grains standing for 3 mm (s = 2), across lift-off,
# with two knobs on the resolved bed. Fixed beds stop once their gradient is steady
# (run.stop_when); the fluidised points run 0.3 s, too short for a precise mean (their
# standard errors are in study.csv). Needs runs/settle_6mm/bed.h5 (scripts/demo makes it).
name: quick
set:
  run.duration: 0.3
  run.stop_when: {tolerance: 1.0e-3, min_time: 0.05, window: 0.05}
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: 6mm
    scene: scenes/bed_6mm.yaml
    reference: scenes/bed_6mm.yaml
    velocities: [0.6, 1.2, 1.6]
  - name: cg_3mm
    scene: scenes/bed_cg_3mm.yaml
    velocities: [0.4, 0.8, 1.2]
variants:
  - name: default
    beds: [cg_3mm]
  - name: coupling_2ms
    set: {coupling.interval: 2.0e-3}
    beds: [6mm]
  - name: centre_porosity
    set: {coupling.porosity_scheme: centre}
    beds: [6mm]
