# Motion macros (001 section 3.4, 000 section 4.7) and the primitive robot
# commands they expand into. A macro is a sequence of primitive commands whose
# arguments are formulas over the slot symbols of the task model that uses it;
# `parameters` lists the symbols a model must define to use the macro.
#
# Positions are of the manipulated object's body origin in the world frame;
# the program generator adds the grasp offset to get the hand's pose.
kind: macros
primitives:
  - id: move
    description: free-space translation to a position, no contact expected
    text: "MOVES (1, ({tcp}), ({tcp_rpy}))"
    arguments:
      - {name: to, type: vector, description: target position}
  - id: rotate
    description: turn the held object to an orientation
    text: "ROTATES (1, ({centre}), ({tcp}), ({tcp_rpy}))"
    arguments:
      - {name: orientation, type: rotation, description: target orientation}
  - id: approach
    description: translate to a position along a direction (final straight-line motion)
    text: "APPROACHS (1, ({tcp}), ({tcp_rpy}))"
    arguments:
      - {name: to, type: vector, description: target position}
      - {name: along, type: vector, description: direction of travel}
  - id: depart
    description: translate away from the current position along a direction
    text: "DEPARTS (1, ({direction}), {distance})"
    arguments:
      - {name: along, type: vector, description: direction of travel}
      - {name: distance, type: scalar, description: how far}
  - id: move-to-contact
    description: >-
      guarded translation along a direction until contact, then comply to fit
      the faces; with `keep`, pressed lightly along it all the way, so that
      the contacts already made are kept while the part slides in the
      directions they leave free
    fails: no contact within its travel, or the kept contacts not felt
    text: "GUARDS (1, ({tcp}), ({tcp_rpy}), ({direction}), {stop_force_n}, {max_travel})"
    arguments:
      - {name: to, type: vector, description: expected contact position}
      - {name: along, type: vector, description: direction of travel}
      - {name: keep, type: vector, optional: true,
         description: "direction to press in, onto the contacts already made (a zero vector: none)"}
  - id: search-insert
    description: >-
      press the part along a direction toward a position, as a guarded move;
      where the contact force stops it short (its tip on the rim of a hole the
      observation put a little off), move it across the direction on a spiral
      (`search_pitch` apart, out to `search_radius`), pressing at each point,
      until it drops in; then on to the position, where the hole let it in
    fails: no hole within the search, or a jam inside it
    text: "SEARCHS (1, ({tcp}), ({tcp_rpy}), ({direction}), {search_radius}, {search_pitch}, {stop_force_n})"
    arguments:
      - {name: to, type: vector, description: target position}
      - {name: along, type: vector, description: "direction of travel, into the hole"}
  - id: grasp
    description: close the gripper
    fails: the fingers close on nothing, or on one side of the part only
    text: "CLOSE (1)"
    arguments: []
  - id: release
    description: open the gripper, the fingers `opening` apart
    text: "OPEN (1, {opening})"
    arguments: []
  - id: hold
    description: a second hand (or fixture) holds a part in place
    text: "HOLDS (2, ({at}))"
    arguments:
      - {name: at, type: vector, description: where to hold}
  - id: screw
    description: >-
      turn the grasped part about the thread axis and advance it by the pitch per
      turn (a helix), within the wrist's range a cycle; more turns are regrasps
    text: "SCREWS (1, ({axis_point}), ({axis}), {pitch}, {angle_deg}, {handedness}, {torque_nm})"
    arguments:
      - {name: axis, type: vector, description: "direction the part advances (into the thread)"}
      - {name: pitch, type: scalar, description: "advance per turn"}
      - {name: turns, type: scalar, description: "number of turns"}
      - {name: hand, type: scalar, description: "+1 right-hand thread, -1 left-hand"}
      - {name: about, type: vector, description: "a point of the axis (a thread's, a hinge's)"}
  - id: mesh
    description: >-
      press the part along a direction toward a position; where its teeth stand
      on the other gear's, turn it about the axis through `about` along that
      direction, a little each way up to half a tooth (`turns` is one tooth's
      turn), until they drop into the gaps; then on to the position
    fails: the teeth find no gap within half a tooth each way
    text: "MESHS (1, ({tcp}), ({tcp_rpy}), ({direction}), ({about}), {turns}, {stop_force_n})"
    arguments:
      - {name: to, type: vector, description: target position}
      - {name: along, type: vector, description: "direction of travel: the gear's axis, into the mesh"}
      - {name: about, type: vector, description: "a point of the gear's axis"}
      - {name: turns, type: scalar, description: "one tooth's turn, 1 / teeth: the search goes half of it each way"}
  - id: snap
    description: >-
      press the part along a direction to a position through the force of its
      hooks bending (it rises to a peak, then drops as they pass their
      catches); reaching `limit` newtons before the position is a failure
    fails: the hooks do not give below the limit, or no seat within the travel
    text: "SNAPS (1, ({tcp}), ({tcp_rpy}), ({direction}), {limit})"
    arguments:
      - {name: to, type: vector, description: target position}
      - {name: along, type: vector, description: direction of travel}
      - {name: limit, type: scalar, description: "the most force (N) the press may reach"}
macros:
  - id: move
    description: translate the object from its start to its end configuration
    parameters: [NP, NR]
    steps:
      - {command: rotate, orientation: NR}
      - {command: move, to: NP}
  - id: move-to-contact
    description: translate until a face of the environment is met, then fit the faces
    parameters: [NP, NR, AN, AP]
    steps:
      - {command: move, to: AP}
      - {command: rotate, orientation: NR}
      - {command: move-to-contact, to: NP, along: -AN}
  - id: slide-to-contact
    description: >-
      keep the contacts the step's earlier arcs made, pressing onto them, and
      slide in the directions they leave free until the next contact is felt
    parameters: [NP, AN, KN]
    steps:
      - {command: move-to-contact, to: NP, along: -AN, keep: -KN}
  - id: insert-between
    description: align the object between a pair of parallel contact faces, then translate between them
    parameters: [NP, NR, AN, AP]
    steps:
      - {command: move, to: AP}
      - {command: rotate, orientation: NR}
      - {command: approach, to: NP, along: -AN}
  - id: insert-into
    description: >-
      align the object with the insertion axis, then press it along the axis,
      searching across it for the hole where its rim stops the part; where
      the search finds none, back to the approach position and once more
    parameters: [NP, NR, AN, AP]
    steps:
      - {command: move, to: AP}
      - {command: rotate, orientation: NR}
      - command: search-insert
        to: NP
        along: -AN
        on_failure:
          attempts: 1
          steps:
            - {command: move, to: AP}
  - id: screw-into
    description: >-
      hold the nut, align the part with the thread axis at its thread-start
      orientation, move until the threads meet, turn it home
    parameters: [AN, AP, ST, HP, NS, TN, PI, HD]
    steps:
      - {command: hold, at: HP}
      - {command: move, to: AP}
      - {command: rotate, orientation: NS}
      - {command: move-to-contact, to: ST, along: -AN}
      - {command: screw, axis: -AN, pitch: PI, turns: TN, hand: HD, about: ST}
  - id: slide-to-mesh
    description: >-
      align the gear with its shaft at its observed turn, slide it down until its
      teeth meet the other gear's, turn it to mesh as it is pressed on, and on home
    parameters: [NP, NR, AN, AP, ST, TP, TS]
    steps:
      - {command: move, to: AP}
      - {command: rotate, orientation: NR}
      - {command: mesh, to: NP, along: -AN, about: TP, turns: TS}
  - id: push-past-catch
    description: >-
      align the part with the way in, move until its hooks reach the
      environment, press it home through their bending until they snap past
      their catches
    parameters: [NP, NR, AN, AP, ST, SL]
    steps:
      - {command: move, to: AP}
      - {command: rotate, orientation: NR}
      - {command: approach, to: ST, along: -AN}
      - {command: snap, to: NP, along: -AN, limit: SL}
  - id: push-and-twist
    description: >-
      turn the part so that its pins face their slots' entries, push it down
      them until it seats, twist it along the slots (about its origin, on its
      axis) until its pins lock
    parameters: [NP, NR, AN, AP, NS]
    steps:
      - {command: move, to: AP}
      - {command: rotate, orientation: NS}
      - command: search-insert
        to: NP
        along: -AN
        on_failure:
          attempts: 1
          steps:
            - {command: move, to: AP}
      - {command: rotate, orientation: NR}
  - id: turn-about-axis
    description: >-
      turn the grasped part in place about the axis its contacts leave free,
      advancing by the pitch a turn (0: a pure turn), regrasping beyond the wrist's range
    parameters: [TA, TP, TN, PI, HD]
    steps:
      - {command: screw, axis: TA, pitch: PI, turns: TN, hand: HD, about: TP}
  - id: grasp
    description: open, approach the grasp position along the approach direction, close
    parameters: [GP, GN, GD]
    steps:
      - {command: release}
      - {command: move, to: GP + GD * GN}
      - {command: approach, to: GP, along: -GN}
      - {command: grasp}
  - id: ungrasp
    description: open and withdraw the hand along the grasp approach direction
    parameters: [GN, GD]
    steps:
      - {command: release}
      - {command: depart, along: GN, distance: GD}
  - id: transfer
    description: >-
      rise to the safe height, turn the part to its final orientation there (where
      it clears everything), travel across, descend to the approach position
    parameters: [SP, AP, SH, UP, NR]
    steps:
      - {command: move, to: "SP + (SH - dot(SP, UP)) * UP"}
      - {command: rotate, orientation: NR}
      - {command: move, to: "AP + (SH - dot(AP, UP)) * UP"}
      - {command: move, to: AP}
  - id: detach
    description: lift the object off its support along the support's admissible direction
    parameters: [SN, DD]
    steps:
      - {command: depart, along: SN, distance: DD}
