# Stability map of the exchange treatment (docs/STABILITY.md) against the coupling interval
# (= the gas step), 0.1 to 10 ms, on the resolved 6 mm bed below lift-off (1.0 m/s) and
# bubbling (1.8 m/s), 0.1 s each from the settled bed. The treatments: implicit (the
# default: serial scheme, drag exchange implicit in the gas momentum), explicit
# (fluid.implicit_exchange: false), linearised drag (coupling.linearised_drag: the DEM
# re-evaluates beta_i (u_i - v) at every substep) and the parallel scheme (gas and particles
# at once on lagged data). The treatment is no single scene key, so the variants are written
# out, named as a grid names them (bench/stability/classify.py reads the knobs off the names).
#   scripts/study bench/stability/exchange.yaml --jobs 1 && bench/stability/classify.py bench/stability/exchange.yaml
# About 16 minutes on one core (2026-12-16, loaded VM). Needs runs/settle_6mm/bed.h5.
name: stability_exchange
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
  - name: exchange=implicit,interval=1.0e-4
    set: {coupling.interval: 1.0e-4}
  - name: exchange=implicit,interval=3.0e-4
    set: {coupling.interval: 3.0e-4}
  - name: exchange=implicit,interval=1.0e-3
    set: {coupling.interval: 1.0e-3}
  - name: exchange=implicit,interval=2.0e-3
    set: {coupling.interval: 2.0e-3}
  - name: exchange=implicit,interval=4.0e-3
    set: {coupling.interval: 4.0e-3}
  - name: exchange=implicit,interval=1.0e-2
    set: {coupling.interval: 1.0e-2}
  - name: exchange=explicit,interval=1.0e-4
    set: {coupling.interval: 1.0e-4, fluid.implicit_exchange: false}
  - name: exchange=explicit,interval=3.0e-4
    set: {coupling.interval: 3.0e-4, fluid.implicit_exchange: false}
  - name: exchange=explicit,interval=1.0e-3
    set: {coupling.interval: 1.0e-3, fluid.implicit_exchange: false}
  - name: exchange=explicit,interval=2.0e-3
    set: {coupling.interval: 2.0e-3, fluid.implicit_exchange: false}
  - name: exchange=explicit,interval=4.0e-3
    set: {coupling.interval: 4.0e-3, fluid.implicit_exchange: false}
  - name: exchange=explicit,interval=1.0e-2
    set: {coupling.interval: 1.0e-2, fluid.implicit_exchange: false}
  - name: exchange=linearised,interval=1.0e-4
    set: {coupling.interval: 1.0e-4, coupling.linearised_drag: true}
  - name: exchange=linearised,interval=3.0e-4
    set: {coupling.interval: 3.0e-4, coupling.linearised_drag: true}
  - name: exchange=linearised,interval=1.0e-3
    set: {coupling.interval: 1.0e-3, coupling.linearised_drag: true}
  - name: exchange=linearised,interval=2.0e-3
    set: {coupling.interval: 2.0e-3, coupling.linearised_drag: true}
  - name: exchange=linearised,interval=4.0e-3
    set: {coupling.interval: 4.0e-3, coupling.linearised_drag: true}
  - name: exchange=linearised,interval=1.0e-2
    set: {coupling.interval: 1.0e-2, coupling.linearised_drag: true}
  - name: exchange=parallel,interval=1.0e-4
    set: {coupling.interval: 1.0e-4, coupling.scheme: parallel}
  - name: exchange=parallel,interval=3.0e-4
    set: {coupling.interval: 3.0e-4, coupling.scheme: parallel}
  - name: exchange=parallel,interval=1.0e-3
    set: {coupling.interval: 1.0e-3, coupling.scheme: parallel}
  - name: exchange=parallel,interval=2.0e-3
    set: {coupling.interval: 2.0e-3, coupling.scheme: parallel}
  - name: exchange=parallel,interval=4.0e-3
    set: {coupling.interval: 4.0e-3, coupling.scheme: parallel}
  - name: exchange=parallel,interval=1.0e-2
    set: {coupling.interval: 1.0e-2, coupling.scheme: parallel}
