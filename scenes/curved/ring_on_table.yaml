kind: scene
description: 'a ring (a torus) lying flat on the table: its outer side touches along a circle, PE-PL, 3d-a'
units: {length: mm}
manipulated: ring
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: ring
    shape: {torus: {major: 30, minor: 6}, name: ring}
    pose: {position: [0, 0, 6]}
