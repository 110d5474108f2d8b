# Slide a keyed shaft into a hub: like s-to-e, but the key must be turned to the
# keyway before the insertion, so the model is mechanical and outranks s-to-e.
kind: task_models
models:
  - id: s-to-e-keyed
    from: 3d-s
    to: 3d-e
    family: mechanical
    macro: insert-into
    priority: 20
    description: turn the key to the keyway, then insert the shaft along the hub's axis
    conditions:
      - {test: surface-pair, manipulated: [PC], environment: [NC], contact: shank}
      - {test: equal-curvature, contact: shank}
      - {test: mechanical-mate, mate: key-keyway, contact: shank}
    slots:
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: final position of the shaft}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the shaft, key in the keyway"}
      - {symbol: AN, name: approach-direction, type: vector, observe: insertion-axis,
         meaning: "the hub's axis, pointing out toward where the shaft came from"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the shaft travels along the axis into the hub, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: where the insertion starts}
