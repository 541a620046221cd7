# Base of the scene corpus (mocap_samples/scenes/mug.yaml without comments).
units: m
body:
  stature: 1.0e+300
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
grasp:
  object: mug
  type: PoS
  point:
    surface: {height: 0.0, angle: 270}
candidates: {axes: [Y, Z], range: [-90, 90], step: 15}
solver: {method: robust, scan: 72, basins: 3, tolerance: 1.0e-6}
cost:
  preset: marler2009
  weights: {displacement: 1, potential: 0.01, discomfort: 1, density: 3}
output: {directory: out, json: true, bvh: true, render: null}
