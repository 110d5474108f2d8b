kind: scene
description: a ball stud snapped into a socket that holds its ball past the equator (3d-i, PE-NE)
units: {length: mm}
manipulated: stud
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: socket
    fixed: true
    shape:
      difference:
        - {box: {size: [60, 60, 30]}}
        - {sphere: {radius: 12}, name: socket, pose: {position: [0, 0, 11]}}
    pose: {position: [0, 0, 15]}
  - id: stud
    shape:
      union:
        - {sphere: {radius: 12}, name: ball}
        - {cylinder: {radius: 5, height: 30}, name: stem, pose: {position: [0, 0, 25]}}
    pose: {position: [0, 0, 26]}
    grasps:
      - {name: stem, position: [0, 0, 32], approach: [0, 0, 1], closing: [1, 0, 0], opening: 20}
