# Every knob of the paper's open questions against the resolved 6 mm bed at its default
# settings (docs/STUDY.md): coupling interval, DEM step fraction, porosity scheme, gas
# cells, drag law, scheme, linearised drag, skipping. Four velocities across lift-off
# (1.39 m/s measured): fixed beds stop once steady, the others once their mean is known to
# 1% or at 0.4 s. One thread per process, two points at a time: about 35 minutes on 2
# cores. Needs runs/settle_6mm/bed.h5.
name: knobs_6mm
# The records of its finished points, kept in the tree (scripts/study: records).
records: studies/records/knobs_6mm
velocities: [0.4, 1.0, 1.3, 1.7]
set:
  run.duration: 0.4
  run.stop_when: {tolerance: 1.0e-2}
  dem.threads: 1
  fluid.threads: 1
beds:
  - name: 6mm
    scene: scenes/bed_6mm.yaml
    reference: scenes/bed_6mm.yaml
variants:
  - name: coupling_0.5ms
    set: {coupling.interval: 5.0e-4}
  - name: coupling_2ms
    set: {coupling.interval: 2.0e-3}
  - name: step_fraction_0.02
    set: {dem.time_step_fraction: 0.02}
  - name: step_fraction_0.1
    set: {dem.time_step_fraction: 0.1}
  - name: step_fraction_0.2   # above the DEM's stable bound: refused, with the largest value it allows
    set: {dem.time_step_fraction: 0.2}
  - name: porosity_centre
    set: {coupling.porosity_scheme: centre}
  - name: porosity_divided
    set: {coupling.porosity_scheme: divided}
  - name: cells_2cm
    set: {fluid.cells: [5, 15, 5]}
  - name: cells_0.5cm
    set: {fluid.cells: [20, 60, 20]}
  - name: cells_0.5cm_0.25ms   # the gas step of 0.5 cm cells within the explicit viscous limit
    set: {fluid.cells: [20, 60, 20], coupling.interval: 2.5e-4}
  - name: drag_gidaspow
    set: {coupling.drag_law: gidaspow}
  - name: scheme_parallel
    set: {coupling.scheme: parallel}
  - name: linearised_drag
    set: {coupling.linearised_drag: true}
  - name: skip_on
    set: {run.skip.sleep: true, run.skip.steady_gas: true}
