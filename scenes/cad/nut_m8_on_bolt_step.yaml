kind: scene
description: 'the M8 nut screwed down its bolt onto the head: the threads mate from their geometry alone (no pitch stated), 3d-h'
units: {length: mm}
manipulated: nut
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
- id: bolt
  fixed: true
  shape:
    step: {file: parts/bolt_m8.step}
    name: bolt
  pose:
    position: [0, 0, 5.54]
    rpy: [180, 0, 0]
- id: nut
  shape:
    step: {file: parts/nut_m8.step}
    name: nut
  pose:
    position: [0, 0, 5.54]
    rpy: [0, 0, 177.5]
  grasps:
  - name: flats
    position: [0, 0, 3.4]
    approach: [0, 0, 1]
    closing: [0, 1, 0]
    opening: 25
