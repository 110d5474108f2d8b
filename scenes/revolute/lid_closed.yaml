kind: scene
description: 'the lid closed on the box: turned 100 degrees down about its hinge pin'
units: {length: mm}
manipulated: lid
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: box
    fixed: true
    # a box 80 x 60 x 40 with a hinge pin along y behind its back top edge,
    # held at both ends by two lugs; the lid's knuckle turns on the pin between them
    shape:
      union:
        - {box: {size: [80, 60, 40]}, name: body}
        - {cylinder: {radius: 3, height: 70}, name: pin, pose: {position: [-49, 0, 23], rpy: [90, 0, 0]}}
        - {box: {size: [14, 5, 20]}, name: lug-left, pose: {position: [-47, 32.5, 20]}}
        - {box: {size: [14, 5, 20]}, name: lug-right, pose: {position: [-47, -32.5, 20]}}
        # behind the hinge, a round bar between two posts that the open lid leans back on
        - {box: {size: [6, 5, 89.479]}, name: post-left, pose: {position: [-65.319, 32.5, 24.7395]}}
        - {box: {size: [6, 5, 89.479]}, name: post-right, pose: {position: [-65.319, -32.5, 24.7395]}}
        - {cylinder: {radius: 3, height: 70}, name: stop, pose: {position: [-65.319, 0, 69.479], rpy: [90, 0, 0]}}
    pose: {position: [0, 0, 20]}
  - id: lid
    # a plate 100 x 54 x 8 (15 mm over the box's front, where it is held) with a
    # knuckle round the pin: a tube of radius 6 on a bore of radius 3
    shape:
      difference:
        - union:
            - {box: {size: [100, 54, 8]}, name: plate}
            - {cylinder: {radius: 6, height: 54}, name: knuckle, pose: {position: [-54, 0, -1], rpy: [90, 0, 0]}}
        - {cylinder: {radius: 3, height: 54.001}, name: bore, pose: {position: [-54, 0, -1], rpy: [90, 0, 0]}}
    pose: {position: [5, 0, 44], rpy: [0, 0, 0]}
    grasps:
      - {name: front-end, position: [42, 0, 0], approach: [1, 0, 0], closing: [0, 1, 0], opening: 70}
      - {name: front-tilted, position: [42, 0, 0], approach: [0.7071, 0, 0.7071], closing: [0, 1, 0], opening: 70}
