# The rotational relations (issue 32): beside the ten relations, which say the
# translations a contact state allows, these name the rotations it allows both
# ways, from the cone of twists in six dimensions (apo_kb/geometry/twists.py).
# The first relation whose conditions hold names a state, so the specific ones
# come first. `rotations` counts the free rotations, `pitch` says whether the
# one free rotation must advance along its axis (a screw), `common_point`
# whether three free rotations turn about one point.
kind: rotational_relations
relations:
  - id: free-about-point
    description: turns freely about one point, in every direction
    example: a ball in its socket; a ball stud snapped in
    when: {rotations: 3, common_point: true}
  - id: screw-about-axis
    description: turns about one axis only while it advances along it, on a helix
    example: a nut on a modelled thread
    when: {rotations: 1, pitch: nonzero}
  - id: free-about-axis
    description: turns freely about one axis
    example: a shaft in its bore; a bar in half-round cradles; a lid on its hinge; a block spinning on a table
    when: {rotations: 1}
  - id: free-about-two-axes
    description: turns freely about two independent axes
    example: a disc between two spherical shells
    when: {rotations: 2}
  - id: free-about-every-axis
    description: turns freely about every axis, along the translations it is free in
    example: a free part (3d-s); a ball in a tube of its radius
    when: {rotations: 3}
  - id: fixed
    description: no rotation is free both ways (it may still tip one way)
    example: a block against a wall; a square peg in its hole
    when: {rotations: 0}
