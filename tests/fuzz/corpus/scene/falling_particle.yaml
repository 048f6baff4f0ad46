# A resolved 2 mm sphere and a 6 mm coarse sphere standing for 2 mm ones (s = 3,
# kappa = 27), released from rest in still air (PAPER.md §1, analytic check). Both must
# reach the terminal velocity of a single 2 mm sphere: the coarse grain drag uses the
# fine diameter's drag coefficient on the coarse area, times s.
name: falling_particle
description: fine and coarse sphere falling to the same terminal velocity in still gas

box:
  lo: [0.0, 0.0, 0.0]
  hi: [0.1, 25.0, 0.1]

gas:
  density: 1.2          # kg/m^3 (PAPER.md Table 1)
  viscosity: 1.8e-5     # Pa s
  velocity: [0, 0, 0]   # still gas

fluid:
  model: uniform
  cells: [1, 25, 1]

dem:
  stiffness: 1.0e4
  restitution: 0.5
  friction: 0.1
  threads: 1            # two particles: threads would only add overhead

particles:
  list:
    - {diameter: 0.002, density: 1000, position: [0.025, 24.5, 0.05]}
    - {diameter: 0.006, fine_diameter: 0.002, density: 1000, position: [0.075, 24.5, 0.05]}

coupling:
  interval: 1.0e-3
  drag_law: single_sphere_dalla_valle

run:
  duration: 3.0

output:
  frame_interval: 0.5
  track: [0, 1]
