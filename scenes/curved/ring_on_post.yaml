kind: scene
description: 'a ring lying on the table round a post that fills its hole: a circle on the table (PE-PL) and its inner equator on the post (HY-PC), 3d-h (it can only lift off)'
units: {length: mm}
manipulated: ring
objects:
  - id: table
    fixed: true
    role: table
    shape: {box: {size: [400, 400, 20]}}
    pose: {position: [0, 0, -10]}
  - id: post
    fixed: true
    # The ring's hole: major - minor = 20 - 5 = 15.
    shape: {cylinder: {radius: 15, height: 60}, name: post}
    pose: {position: [0, 0, 30]}
  - id: ring
    shape: {torus: {major: 20, minor: 5}, name: ring}
    pose: {position: [0, 0, 5]}
