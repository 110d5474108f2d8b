kind: scene
description: an M8 bolt screwed into a threaded hole until its head seats (000 Figure 11), 3d-h with bolt-nut
units: {length: mm}
manipulated: bolt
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
- id: body
  fixed: true
  shape:
    difference:
    - box:
        size: [60, 60, 40]
    - cylinder: {radius: 4, height: 30}
      name: hole
      pose:
        position: [0, 0, 5]
  pose:
    position: [0, 0, 20]
  features:
  - surface: hole
    properties:
      nut: {pitch: 1.25, diameter: 8, depth: 25}
- id: bolt
  shape:
    union:
    - cylinder: {radius: 4, height: 20}
      name: shank
      pose:
        position: [0, 0, -10]
    - cylinder: {radius: 7, height: 5}
      name: head
      pose:
        position: [0, 0, 2.5]
  pose:
    position: [0, 0, 40]
  features:
  - surface: shank
    properties:
      bolt: {pitch: 1.25, diameter: 8, depth: 20}
  grasps:
  - name: head
    position: [0, 0, 2.5]
    approach: [0, 0, 1]
    closing: [1, 0, 0]
    opening: 20
