kind: task_models
models:
  - id: s-to-h-keyed
    from: 3d-s
    to: 3d-h
    family: mechanical
    macro: insert-and-press
    priority: 20
    description: insert the keyed shaft into the hub's blind bore, then press its collar home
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
         meaning: "the bore's axis, pointing out toward where the shaft came from"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: length of the contact along the axis}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: where the insertion starts}
      - {symbol: PF, name: press-force, type: scalar, formula: "40",
         meaning: "force limit of the final press, newtons"}
