kind: scene
description: 'the knob turned a quarter turn on its shaft, its pointer along y'
units: {length: mm}
manipulated: knob
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: base
    fixed: true
    shape:
      union:
        - {box: {size: [80, 80, 20]}}
        - {cylinder: {radius: 5, height: 30}, name: shaft, pose: {position: [0, 0, 25]}}
    pose: {position: [0, 0, 10]}
  - id: knob
    # a knob with a pointer on top, on the base's shaft: its blind bore (radius
    # 5, 15 deep) seats on the shaft's top, so it can only turn about z
    shape:
      difference:
        - union:
            - {cylinder: {radius: 15, height: 20}, name: grip}
            - {box: {size: [24, 4, 6]}, name: pointer, pose: {position: [0, 0, 13]}}
        - {cylinder: {radius: 5, height: 15.001}, name: bore, pose: {position: [0, 0, -2.5]}}
    pose: {position: [0, 0, 45], rpy: [0, 0, 90]}
    grasps:
      - {name: grip, position: [0, 0, 0], approach: [0, 0, 1], closing: [0, 1, 0], opening: 40}
