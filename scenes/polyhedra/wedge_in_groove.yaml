kind: scene
description: a wide wedge in a right-angled V-groove, resting on its side edges (edge-face twice, 3d-c)
units: {length: mm}
manipulated: wedge
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: groove
    fixed: true
    shape:
      difference:
        - {box: {size: [80, 100, 40]}}
        - {box: {size: [40, 200, 40]}, pose: {position: [0, 0, 20], rpy: [0, 45, 0]}}
    pose: {position: [0, 0, 20]}
  - id: wedge
    # A rhombic prism, 120 degrees at its top and bottom edges, 40 mm wide.
    shape:
      intersection:
        - {box: {size: [200, 60, 20]}, pose: {rpy: [0, 30, 0]}}
        - {box: {size: [200, 60, 20]}, pose: {rpy: [0, -30, 0]}}
    pose: {position: [0, 0, 31.7157]}
