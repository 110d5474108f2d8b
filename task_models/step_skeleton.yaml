# The sections every step's robot program is made of (000 section 4.7): grasp
# the object where it waits, detach it from its support (a-to-s), carry it
# above everything to the approach position (s-to-s), the recognised task
# models' macros (the section without model or macro), and let go. A step done
# in place (a knob turned on its shaft: a revolute model) is not detached nor
# carried: the sections with `in_place: false` are left out of it.
#
# A model section takes its macro and slots from the task model; `bind`
# overrides a slot with another observable. A macro section binds every
# parameter of its macro to an observable. `frame: hand` means the macro's
# positions are of the tool centre point, not of the object's origin.
kind: step_skeleton
sections:
  - id: grasp
    macro: grasp
    frame: hand
    bind: {GP: start-grasp-position, GN: start-grasp-approach, GD: grasp-clearance}
    # a grasp that closes on nothing (the part pushed by the finger that came
    # first): open, back off along the approach, come again, close again
    on_failure:
      attempts: 1
      steps:
        - {command: release}
        - {command: move, to: GP + GD * GN}
        - {command: approach, to: GP, along: -GN}
  - id: a-to-s
    model: a-to-s
    in_place: false
  - id: s-to-s
    model: s-to-s
    in_place: false
  - id: arcs
  - id: ungrasp
    macro: ungrasp
    frame: hand
    bind: {GN: grasp-approach, GD: grasp-clearance}
