kind: scene
description: 'a conical plug steeper than its countersink, resting on the rim of its narrow end: a circle of contact PL-NC, the seat''s normals all round, 3d-f (it can only leave upwards)'
units: {length: mm}
manipulated: plug
objects:
  - id: plate
    fixed: true
    # The countersink's radius grows from 5 to 15 over 20.2 mm (26.3 degrees).
    shape:
      difference:
        - box: {size: [60, 60, 20]}
        - cone: {radius_bottom: 5, radius_top: 15, height: 20.2}
          name: countersink
    pose: {position: [0, 0, 0]}
  - id: plug
    # From radius 5 to 12 over 20 mm (19.3 degrees): only its lower rim,
    # at z = -10, meets the countersink (5.05 there).
    shape: {cone: {radius_bottom: 5, radius_top: 12, height: 20}, name: plug}
    pose: {position: [0, 0, 0]}
