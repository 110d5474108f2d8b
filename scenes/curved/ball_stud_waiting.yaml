kind: scene
description: the ball stud waiting on the table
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
    pose: {position: [120, 60, 12]}
    grasps:
      - {name: stem, position: [0, 0, 32], approach: [0, 0, 1], closing: [1, 0, 0], opening: 20}
