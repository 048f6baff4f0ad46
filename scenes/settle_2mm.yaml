# The paper's 2mm bed (PAPER.md Table 2: 291914 particles): created on a regular lattice that
# fills the 0.1 x 0.3 x 0.1 m box, the highest layers first, then settled under gravity
# with no gas. The run stops once the rms particle speed is below run.settle_speed and
# leaves the settled bed in bed.h5, which the bed_* scenes start from.
name: settle_2mm
description: fill and settle the 2mm bed of the paper (DEM only)

box:
  lo: [0.0, 0.0, 0.0]
  hi: [0.1, 0.3, 0.1]

fluid:
  model: none

dem:
  stiffness: 1.0e4       # PAPER.md Table 1, the same for every bed
  restitution: 0.5
  friction: 0.1
  # Twice the default step: the settle's answer is a packing, which the default's 0.05 and
  # 0.1 give alike (docs/PERFORMANCE.md, "The 2 mm settle in 17 minutes"), in half the steps.
  time_step_fraction: 0.1

particles:
  fill:
    count: 291914
    diameter: 0.002
    density: 1000
    spacing: 0.0021      # 1.05 diameters: the lattice must hold all of them in the box
    jitter: 4e-05      # 0.02 diameters, so the bed does not crystallise

coupling:
  interval: 1.0e-3       # how often the DEM reports (there is no gas)

run:
  duration: 3.0
  settle_speed: 1.0e-3   # m/s, rms over particles
  settle_min_time: 0.2

output:
  frame_interval: 0.05
