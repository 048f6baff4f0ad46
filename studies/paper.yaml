# The paper's Table 3, extended (docs/STUDY.md): the resolved 4, 3 and 2 mm beds against
# the 6 mm coarse grains standing for them (s = 1.5, 2, 3), and coarse beds of s = 4 and 6
# (1.5 and 1 mm, no resolved reference here: measured against Ergun and the bed weight),
# each with the paper's constant stiffness and with kappa-scaled contacts, and the knobs
# of the paper's open questions on the 3 mm bed. Every point runs until its gradient is
# known to 1% (run.stop_when), at most the paper's 2 s; the resolved references sleep
# below lift-off (run.skip.sleep: their gradient unchanged to 5e-8, docs/PERFORMANCE.md).
# Needs the settled beds: runs/settle_{6,4,3,2}mm/bed.h5 (scenes/settle_*.yaml; the 2 mm
# settle takes 26 minutes on two threads; ../shared/beds/settle_2mm.h5 is a 2 mm bed of the
# looser lattice fill of the settle scenes before, docs/RESULTS.md). The whole study takes days on 2 cores: the resolved
# 2 mm bed costs about 12 s per coupling step while awake (docs/STUDY.md, "Table 3 to s = 6").
name: paper
# The records of its finished points, kept in the tree: the study takes days on 2 cores and
# goes on over sessions on fresh machines (scripts/study: records).
records: studies/records/paper
set:
  run.duration: 2.0
  run.stop_when: {tolerance: 1.0e-2}
# The fastest point of each bed slugs hardest: the resolved and the kappa-scaled 4 mm beds
# at 1.8 m/s, with gas jets of 8-10 m/s, passed the gas's explicit bound at the paper's
# fixed 1 ms (refused at t = 1.27 and 1.46 s). There the coupling interval is automatic, 1 ms
# at most, halved where the gas needs it (docs/STUDY.md). A variant's own interval wins.
anchors:
  fast: &fast {coupling.interval: auto, coupling.max_interval: 1.0e-3}
beds:
  - name: 4mm
    scene: scenes/bed_cg_4mm.yaml
    reference: {scene: scenes/bed_4mm.yaml, set: {run.skip.sleep: true}}
    velocities: [0.4, 0.8, 1.0, 1.2, 1.4, {velocity: 1.8, set: *fast}]
  - name: 3mm
    scene: scenes/bed_cg_3mm.yaml
    reference: {scene: scenes/bed_3mm.yaml, set: {run.skip.sleep: true}}
    velocities: [0.3, 0.6, 0.8, 1.0, 1.2, {velocity: 1.6, set: *fast}]
  - name: 2mm
    scene: scenes/bed_cg_2mm.yaml
    reference: {scene: scenes/bed_2mm.yaml, set: {run.skip.sleep: true}}
    velocities: [0.3, 0.5, 0.7, 0.9, {velocity: 1.2, set: *fast}]
  - name: 1.5mm
    scene: scenes/bed_cg_2mm.yaml
    set: {particles.file_fine_diameter: 0.0015}
    # 0.8 m/s at the fixed 1 ms was refused too (t = 1.54 s, a 10 m/s jet; docs/STUDY.md).
    velocities: [0.2, 0.4, 0.6, {velocity: 0.8, set: *fast}, {velocity: 1.0, set: *fast}]
  - name: 1mm
    scene: scenes/bed_cg_2mm.yaml
    set: {particles.file_fine_diameter: 0.001}
    velocities: [0.1, 0.2, 0.3, 0.5, {velocity: 0.8, set: *fast}]
variants:
  - name: constant_k
  - name: kappa_k
    set: {dem.coarse_contact_scaling: kappa}
  - name: coupling_0.5ms
    set: {coupling.interval: 5.0e-4}
    beds: [3mm]
  - name: coupling_2ms
    set: {coupling.interval: 2.0e-3}
    beds: [3mm]
  - name: step_fraction_0.02
    set: {dem.time_step_fraction: 0.02}
    beds: [3mm]
  - name: step_fraction_0.1
    set: {dem.time_step_fraction: 0.1}
    beds: [3mm]
  - name: porosity_centre
    set: {coupling.porosity_scheme: centre}
    beds: [3mm]
  - name: porosity_divided
    set: {coupling.porosity_scheme: divided}
    beds: [3mm]
  - name: cells_2cm
    set: {fluid.cells: [5, 15, 5]}
    beds: [3mm]
  - name: cells_0.5cm
    set: {fluid.cells: [20, 60, 20]}
    beds: [3mm]
  - name: drag_gidaspow
    set: {coupling.drag_law: gidaspow}
    beds: [3mm]
  - name: scheme_parallel
    set: {coupling.scheme: parallel}
    beds: [3mm]
  - name: linearised_drag
    set: {coupling.linearised_drag: true}
    beds: [3mm]
  - name: skip_on
    set: {run.skip.sleep: true, run.skip.steady_gas: true}
    beds: [3mm]
