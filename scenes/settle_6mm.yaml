# The paper's 6mm bed (PAPER.md Table 2: 10374 particles), filled as the paper's was: grains
# that fall from a height onto the bed as it builds up. They start on a regular lattice of
# 1.4 diameters, the highest layers first, in a box 0.75 m tall (the 0.3 m box of the bed
# scenes would hold only a lattice of 1.05 diameters, which collapses as a whole into a
# looser bed: 0.606-0.610 away from the walls against Table 2's 0.619-0.626; docs/RESULTS.md,
# "The fill sets the packing"), and settle under gravity with no gas. The run stops once
# the rms particle speed is below run.settle_speed and
# leaves the settled bed in bed.h5, which the bed_* scenes start from.
name: settle_6mm
description: fill and settle the 6mm bed of the paper (DEM only)

box:
  lo: [0.0, 0.0, 0.0]
  hi: [0.1, 0.75, 0.1]   # the bed scenes' box is 0.3 m tall; the settled bed is 0.2 m

fluid:
  model: none

dem:
  stiffness: 1.0e4       # PAPER.md Table 1, the same for every bed
  restitution: 0.5
  friction: 0.1

particles:
  fill:
    count: 10374
    diameter: 0.006
    density: 1000
    spacing: 0.0084      # 1.4 diameters: each layer falls onto the one below
    jitter: 0.00012      # 0.02 diameters, so the bed does not crystallise

coupling:
  interval: 1.0e-3       # how often the DEM reports (there is no gas)

run:
  duration: 3.0
  settle_speed: 1.0e-3   # m/s, rms over particles
  settle_min_time: 0.2

output:
  frame_interval: 0.05
