# A mug on a counter in front of the right shoulder, grasped round its body with a
# power grasp (Kamakura PoS).
#
# Anthropometric body: the world origin is on the floor midway between the feet, Y up,
# the subject faces +Z and its left is +X. The right shoulder of a 1.70 m subject is at
# (-0.129 h, 0.818 h, 0) = (-0.219, 1.391, 0) m. See docs/scene-format.md.
units: m
body:
  stature: 1.70
  mass: 65
  sex: male
  arm: right
rom: default
objects:
  - name: mug
    shape: cylinder          # axis along its local +Y: upright with no orientation
    position: [-0.20, 1.00, 0.30]   # standing on a 0.95 m counter, 0.30 m in front
    radius: 0.04
    height: 0.10
  - name: counter            # the counter the mug stands on (drawn in pictures)
    shape: box
    position: [-0.20, 0.475, 0.40]  # top at 0.95 m
    size: [0.60, 0.95, 0.40]
grasp:
  object: mug
  type: PoS
  point:
    # Half-way up (height from the centre), on the mug's right side (-X), where the
    # right hand closes round it, thumb up. Angles around the axis go from local +Z (0)
    # towards local +X (90); 270 = local -X. (On the side facing the subject, 180, the
    # palm would face forward and the wrist extend beyond its limits: infeasible.)
    surface: {height: 0.0, angle: 270}
candidates: {axes: [Y, Z], range: [-90, 90], step: 15}
solver: {method: robust, scan: 72, basins: 3, tolerance: 1.0e-6}
cost:
  preset: marler2009
  weights: {displacement: 1, potential: 0.01, discomfort: 1, density: 3}
output: {directory: out/mug, json: true, bvh: true, render: null}
