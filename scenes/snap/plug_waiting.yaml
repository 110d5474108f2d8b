kind: scene
description: 'a plug waiting on the part table beside its housing'
units: {length: mm}
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: part-table
    fixed: true
    role: part-table
    shape: {box: {size: [200, 200, 20]}}
    pose: {position: [300, 0, -10]}
  - id: housing
    fixed: true
    # a square tube 44 x 44 (walls 4 thick) on a base, 36 high, with a window
    # 10.4 wide and 6 high through each of its walls across x
    shape:
      difference:
        - union:
            - {box: {size: [60, 60, 6]}, name: base, pose: {position: [0, 0, 3]}}
            - {box: {size: [44, 44, 30]}, name: walls, pose: {position: [0, 0, 21]}}
        - {box: {size: [36, 36, 40]}, name: inside, pose: {position: [0, 0, 26]}}
        - {box: {size: [8, 10.4, 6]}, name: window-right, pose: {position: [20, 0, 21]}}
        - {box: {size: [8, 10.4, 6]}, name: window-left, pose: {position: [-20, 0, 21]}}
    features:
      - {surface: window-right.+z, properties: {snap-recess: {width: 10.4, undercut: 1.5}}}
      - {surface: window-left.+z, properties: {snap-recess: {width: 10.4, undercut: 1.5}}}
  - id: plug
    # a cover 44 x 44 x 4 with a grip on top and two hooks hanging 18 mm from
    # its underside inside the walls, each a beam 2 thick and 10 wide with a
    # barb that reaches 1.5 into its window; the barb's whole bottom is cut 30
    # degrees off the vertical, the lead-in that bends the beam in as the plug
    # is pushed down onto the walls' inner edge
    shape:
      union:
        - {box: {size: [44, 44, 4]}, name: cover, pose: {position: [0, 0, 2]}}
        - {box: {size: [24, 12, 14]}, name: grip, pose: {position: [0, 0, 11]}}
        - {box: {size: [2, 10, 18]}, name: beam-right, pose: {position: [16.5, 0, -9]}}
        - {box: {size: [2, 10, 18]}, name: beam-left, pose: {position: [-16.5, 0, -9]}}
        - difference:
            - {box: {size: [2, 10, 5]}, name: barb-right, pose: {position: [18.5, 0, -14.5]}}
            - {box: {size: [4, 12, 4]}, pose: {position: [20.23, 0, -16.27], rpy: [0, 30, 0]}}
        - difference:
            - {box: {size: [2, 10, 5]}, name: barb-left, pose: {position: [-18.5, 0, -14.5]}}
            - {box: {size: [4, 12, 4]}, pose: {position: [-20.23, 0, -16.27], rpy: [0, -30, 0]}}
    pose: {position: [300, 0, 18]}
    features:
      - {surface: barb-right.+z, properties: {snap-hook: {width: 10, undercut: 1.5, force: 10}}}
      - {surface: barb-left.+z, properties: {snap-hook: {width: 10, undercut: 1.5, force: 10}}}
    # the hooks bend in the simulation: each beam and its barb turn on the beam's
    # root against 0.06 N m (about 4 N across at the barb, 15 mm down; pushed
    # on its 30-degree lead-in with friction, some 9 N along the press)
    flex:
      - {region: {box: {size: [6, 12, 18.45]}, pose: {position: [17.5, 0, -9.275]}},
         hinge: {point: [16.5, 0, -0.05], axis: [0, 1, 0]}, torque_nm: 0.06}
      - {region: {box: {size: [6, 12, 18.45]}, pose: {position: [-17.5, 0, -9.275]}},
         hinge: {point: [-16.5, 0, -0.05], axis: [0, 1, 0]}, torque_nm: 0.06}
    grasps:
      - {name: grip, position: [0, 0, 11], approach: [0, 0, 1], closing: [0, 1, 0], opening: 30}
