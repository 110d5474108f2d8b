kind: scene
description: 'an M12 hex nut waiting on the part table beside its bolt, which stands on its head (meshes from CAD, threads modelled)'
units: {length: mm}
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
    step: {file: parts/bolt_m12.step}
    name: bolt
  pose:
    position: [0, 0, 7.79]
    rpy: [180, 0, 0]
- id: nut
  shape:
    step: {file: parts/nut_m12.step}
    name: nut
  pose:
    position: [300, 0, 0]
    rpy: [0, 0, 0]
  grasps:
  - name: flats
    position: [0, 0, 5.4]
    approach: [0, 0, 1]
    closing: [0, 1, 0]
    opening: 30
