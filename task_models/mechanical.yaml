# Mechanical task models (000 section 3.3): a part pushed in until its
# cantilever hooks snap past their catches (a snap-hook on a snap-recess of
# its width); a gear slid onto its shaft into
# mesh with another (the pitch cylinders touch and the gear-mesh mate holds:
# one module, the centre distance); a bolt (PC surface with a bolt
# property) into a nut or threaded hole (NC surface with a nut property) of the
# same thread. Retrieval: (1) 3d-e or 3d-h from the contact normals, (2) a PC-NC
# pair of equal curvature, (3) bolt and nut properties that mate, (2) and (3) on
# the same contact (the variable `thread` joins them). A bolt into an
# unthreaded hole fails (3) and falls back to the planar insert, no screwing.
# The extra slots hold the screwdriver's direction and the nut's hold position,
# both observed from the hand. The thread is consistent: the guarded move stops
# where the threads first meet (the overlap DE above the final pose), and the
# TN = DE / PI turns from there end at the observed orientation.
kind: task_models
models:
  - id: s-to-e-bolt-nut
    from: 3d-s
    to: 3d-e
    family: mechanical
    macro: screw-into
    priority: 20
    description: screw a bolt through a nut held by the second hand
    conditions: &bolt_nut_conditions
      - {test: surface-pair, manipulated: [PC], environment: [NC], contact: thread}
      - {test: equal-curvature, contact: thread}
      - {test: mechanical-mate, mate: bolt-nut, contact: thread}
    slots: &bolt_nut_slots
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the bolt"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the bolt"}
      - {symbol: AN, name: approach-direction, type: vector, observe: insertion-axis,
         meaning: "the thread axis, pointing out of the nut toward where the bolt came from"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the object travels along AN from clear of the environment to its place, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: "where the bolt is aligned with the thread axis"}
      - {symbol: PI, name: pitch, type: scalar, observe: thread-pitch,
         meaning: "the mated thread's pitch"}
      - {symbol: DE, name: engagement, type: scalar, observe: thread-engagement,
         meaning: "the axial overlap of the threads in the final pose"}
      - {symbol: ST, name: thread-start, type: vector, formula: NP + DE * AN,
         meaning: "where the thread first engages: the guarded move stops there"}
      - {symbol: TN, name: turns, type: scalar, formula: DE / PI,
         meaning: "turns from first engagement to the final pose"}
      - {symbol: NS, name: start-orientation, type: rotation, observe: thread-start-orientation,
         meaning: "the orientation at first engagement, so that the turns end at the observed one"}
      - {symbol: HD, name: handedness, type: scalar, observe: thread-handedness,
         meaning: "+1 right-hand thread, -1 left-hand"}
      - {symbol: SD, name: driver-direction, type: vector, observe: driver-direction,
         meaning: "approach direction of the screwdriver, from the observed hand"}
      - {symbol: HP, name: hold-position, type: vector, observe: hold-position,
         meaning: "where to hold the nut, from the observed hand"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "grasp point of the chosen grasp, in the world frame"}

  - id: s-to-h-bolt-nut
    from: 3d-s
    to: 3d-h
    family: mechanical
    macro: screw-into
    priority: 20
    description: screw a bolt into a threaded hole until its head seats (000 Figure 11)
    conditions: *bolt_nut_conditions
    slots: *bolt_nut_slots

  - id: s-to-h-nut-on-bolt
    from: 3d-s
    to: 3d-h
    family: mechanical
    macro: screw-into
    priority: 20
    description: >-
      screw a nut down a bolt or stud until it seats (the four nuts of 000 section 4):
      the same as s-to-h-bolt-nut with the thread's roles the other way round
    conditions:
      - {test: surface-pair, manipulated: [NC], environment: [PC], contact: thread}
      - {test: equal-curvature, contact: thread}
      - {test: mechanical-mate, mate: bolt-nut, contact: thread}
    slots: *bolt_nut_slots

  - id: s-to-h-gear-mesh
    from: 3d-s
    to: 3d-h
    family: mechanical
    macro: slide-to-mesh
    priority: 20
    description: >-
      slide a gear down its shaft onto its seat, its teeth into another gear's
      gaps: turned to mesh where the teeth meet
    conditions: &gear_mesh_conditions
      - {test: surface-pair, manipulated: [PC], environment: [PC], contact: teeth}
      - {test: mechanical-mate, mate: gear-mesh, contact: teeth}
    slots: &gear_mesh_slots
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the gear"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the gear: its teeth in the other gear's gaps"}
      - {symbol: AN, name: approach-direction, type: vector, observe: insertion-axis,
         meaning: "the shaft's axis, pointing out of the seat toward where the gear came from"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the gear travels along AN from clear of the shaft to its place, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: "where the gear is aligned with the shaft"}
      - {symbol: ME, name: mesh-engagement, type: scalar, observe: mesh-engagement,
         meaning: "how far the teeth overlap along the axis in the final pose"}
      - {symbol: ST, name: mesh-start, type: vector, formula: NP + ME * AN,
         meaning: "where the teeth first meet: the mesh search starts there"}
      - {symbol: TP, name: gear-axis-point, type: vector, observe: mesh-axis-point,
         meaning: "a point of the gear's axis in the final pose"}
      - {symbol: TS, name: tooth-turns, type: scalar, observe: mesh-tooth-turns,
         meaning: "one tooth's turn of the gear, 1 / teeth"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "grasp point of the chosen grasp, in the world frame"}

  - id: s-to-e-gear-mesh
    from: 3d-s
    to: 3d-e
    family: mechanical
    macro: slide-to-mesh
    priority: 20
    description: >-
      slide a gear along its shaft into mesh with another where nothing seats it
      (a shaft through it, a gear held by its fit): turned to mesh where the teeth meet
    conditions: *gear_mesh_conditions
    slots: *gear_mesh_slots

  - id: s-to-i-snap-fit
    from: 3d-s
    to: 3d-i
    family: mechanical
    macro: push-past-catch
    priority: 20
    description: >-
      push a part into its place until its cantilever hooks snap past their
      catches: enclosed, it leaves only as it came, by bending them back
    conditions:
      - {test: surface-pair, manipulated: [PL, PC], environment: [PL, NC], contact: catch}
      - {test: mechanical-mate, mate: snap-fit, contact: catch}
    slots:
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the part"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the part"}
      - {symbol: AN, name: approach-direction, type: vector, observe: insertion-axis,
         meaning: "the way in: the direction its contacts push it out, summed by area"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the part travels along AN from clear of the environment to its place, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: "where the part is aligned with the way in"}
      - {symbol: SE, name: snap-engagement, type: scalar, observe: snap-engagement,
         meaning: "how far the part travels from where it first reaches into the environment to its place"}
      - {symbol: ST, name: snap-start, type: vector, formula: NP + SE * AN,
         meaning: "where the hooks meet the environment: the press starts there"}
      - {symbol: SF, name: snap-force, type: scalar, observe: snap-push-force,
         meaning: "the push (N) that bends all its hooks past their catches"}
      - {symbol: SL, name: press-limit, type: scalar, formula: 1.5 * SF,
         meaning: "the most force the press may reach: half as much again"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "grasp point of the chosen grasp, in the world frame"}

  - id: s-to-i-bayonet
    from: 3d-s
    to: 3d-i
    family: mechanical
    macro: push-and-twist
    priority: 20
    description: >-
      push a part down the entries of its bayonet slots and twist it along them
      until its pins lock under the overhangs: enclosed, it leaves only turned
      back (the twist is about the part's origin, which lies on its axis)
    conditions:
      - {test: surface-pair, manipulated: [PC], environment: [PL, NC], contact: lock}
      - {test: mechanical-mate, mate: bayonet, contact: lock}
    slots:
      - {symbol: NP, name: object-position, type: vector, observe: object-position,
         meaning: "final position of the part"}
      - {symbol: NR, name: object-orientation, type: rotation, observe: object-orientation,
         meaning: "final orientation of the part: its pins locked"}
      - {symbol: AN, name: approach-direction, type: vector, observe: insertion-axis,
         meaning: "the way in: the direction its contacts push it out, summed by area"}
      - {symbol: AD, name: approach-distance, type: scalar, observe: approach-distance,
         meaning: "how far the part travels along AN from clear of the environment to its place, plus the gripper clearance"}
      - {symbol: AP, name: approach-position, type: vector, formula: NP + AD * AN,
         meaning: "where the part is aligned with the way in"}
      - {symbol: NS, name: entry-orientation, type: rotation, observe: bayonet-entry-orientation,
         meaning: "the orientation in which its pins face the slots' entries: NR turned back by the twist"}
      - {symbol: GP, name: grasp-position, type: vector, observe: grasp-position,
         meaning: "grasp point of the chosen grasp, in the world frame"}
