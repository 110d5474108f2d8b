kind: scene
description: 'the peg pushed through the bore (0.26 mm radial clearance) onto the table: a sliding fit mates, 3d-h'
units: {length: mm}
manipulated: peg
objects:
- id: table
  fixed: true
  role: table
  shape:
    box:
      size: [400, 400, 20]
  pose:
    position: [0, 0, -10]
- id: part-table
  fixed: true
  role: part-table
  shape:
    box:
      size: [200, 200, 20]
  pose:
    position: [300, 0, -10]
- id: plate
  fixed: true
  shape:
    mesh: {file: parts/plate_bore_coarse.stl}
    name: plate
  pose:
    position: [0, 0, 0]
- id: peg
  shape:
    mesh: {file: parts/peg_16_coarse.stl}
    name: peg
  pose:
    position: [0, 0, 0]
  grasps:
  - name: shank
    position: [0, 0, 22]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 30
