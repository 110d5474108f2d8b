kind: scene
description: 'a block balanced with one edge along a fixed round bar: a line contact PL-PC, 3d-a'
units: {length: mm}
manipulated: block
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: bar
    fixed: true
    # Its axis along x at z = 60; its top line at z = 70.
    shape: {cylinder: {radius: 10, height: 200}, name: bar}
    pose: {position: [0, 0, 60], rpy: [0, 90, 0]}
  - id: block
    # Turned 45 degrees about x: its lowest edge, along x, lies on the bar's
    # top line; its centre is 20 / sqrt(2) above that edge.
    shape: {box: {size: [60, 20, 20]}}
    pose: {position: [0, 0, 84.1421356], rpy: [45, 0, 0]}
