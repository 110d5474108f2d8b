kind: scene
description: 'the nut turned a quarter turn down its stud, 0.3125 mm lower, not yet seated'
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
- id: base
  fixed: true
  shape:
    union:
    - box:
        size: [60, 60, 20]
    - cylinder: {radius: 4, height: 30}
      name: stud
      pose:
        position: [0, 0, 25]
  pose:
    position: [0, 0, 10]
  features:
  - surface: stud
    properties:
      bolt: {pitch: 1.25, diameter: 8, depth: 30}
- id: nut
  shape:
    difference:
    - intersection:
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 0]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 60]
      - box:
          size: [13, 30, 6.5]
        pose:
          rpy: [0, 0, 120]
      name: hex
    - cylinder: {radius: 4, height: 20}
      name: thread
  pose:
    position: [0, 0, 29.9375]
    rpy: [0, 0, -90]
  features:
  - surface: thread
    properties:
      nut: {pitch: 1.25, diameter: 8, depth: 6.5}
  grasps:
  - name: flats
    position: [0, 0, 0]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 20
