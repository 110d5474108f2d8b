# Curved-surface task models (000 section 3.2, Figure 5). Curved contacts reach
# 3d-c, 3d-d, 3d-f and 3d-h in one direct move-to-contact from a given approach
# direction, where planar faces would need two steps. A model is invoked only
# when (1) the relation transition matches, (2) the global surfaces are curved,
# (3) their curvatures are equal, (4) the pair is a mating pair of the table
# that admits the relation, (2)-(4) on the same contact pair (the variable `pair`
# joins them). Other curved transitions reuse the planar models.
kind: task_models
models:
  - id: s-to-c-curved
    from: 3d-s
    to: 3d-c
    family: curved
    macro: move-to-contact
    priority: 10
    description: a direct move-to-contact into a curved crescent contact (a bar against a cylindrical edge)
    conditions: &curved_conditions
      - {test: curved-surfaces, contact: pair}
      - {test: equal-curvature, contact: pair}
      - {test: mating-pair, contact: pair}
    slots: &curved_slots
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the manipulated object"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the manipulated object"}
      - {symbol: AN, name: approach-direction, type: vector, observe: region-centre,
         meaning: "the centre direction of the admissible directions"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the object travels along AN from clear of the environment to its place, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: "where the final guarded motion starts"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "from observation"}

  - id: s-to-d-curved
    from: 3d-s
    to: 3d-d
    family: curved
    macro: move-to-contact
    priority: 10
    description: >-
      put a bar across half-round cradles (000 Figure 9): approach along the
      centre of the admissible half circle, MOVE TO CONTACT (NP+GP) ALONG (-AN)
    conditions: *curved_conditions
    slots: *curved_slots

  - id: s-to-f-curved
    from: 3d-s
    to: 3d-f
    family: curved
    macro: move-to-contact
    priority: 10
    description: seat a curved part in a curved corner of equal curvature
    conditions: *curved_conditions
    slots: *curved_slots

  - id: s-to-h-curved
    from: 3d-s
    to: 3d-h
    family: curved
    macro: move-to-contact
    priority: 10
    description: seat a ball in a socket of its radius
    conditions: *curved_conditions
    slots: *curved_slots

  # Rims, edges and round surfaces touching at once (a ball dropped into a
  # ring, a bar laid on two rims, a cube lowered into a spherical cup): the
  # planar route's first steps would end in the air, so one move-to-contact
  # along the region's centre, as the part came in. Fewer conditions than the
  # equal-curvature models above, which win where both hold.
  - id: s-to-c-at-once
    from: 3d-s
    to: 3d-c
    family: curved
    macro: move-to-contact
    priority: 5
    description: lay a part on two rims or edges at once, along the centre of the admissible directions
    conditions: &at_once_conditions
      - {test: made-at-once}
    slots: *curved_slots

  - id: s-to-d-at-once
    from: 3d-s
    to: 3d-d
    family: curved
    macro: move-to-contact
    priority: 5
    description: lay a part into rims or edges that hold it on three sides at once
    conditions: *at_once_conditions
    slots: *curved_slots

  - id: s-to-f-at-once
    from: 3d-s
    to: 3d-f
    family: curved
    macro: move-to-contact
    priority: 5
    description: seat a part on a ring, a hole's rim or in a cup, every contact made at once
    conditions: *at_once_conditions
    slots: *curved_slots

  - id: s-to-g-at-once
    from: 3d-s
    to: 3d-g
    family: curved
    macro: move-to-contact
    priority: 5
    description: lay a part into rims or edges that leave it one way out, every contact made at once
    conditions: *at_once_conditions
    slots: *curved_slots

  - id: s-to-h-at-once
    from: 3d-s
    to: 3d-h
    family: curved
    macro: move-to-contact
    priority: 5
    description: seat a part on rims or edges that leave it one way out, every contact made at once
    conditions: *at_once_conditions
    slots: *curved_slots
