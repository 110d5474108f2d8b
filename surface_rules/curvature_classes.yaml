# Curvature classes of a surface patch (000, section 3.2), from its Gaussian
# curvature K and mean curvature M. Sign convention: curvature is positive where
# the surface bends away from its outward normal (the side of a bar, a ball), so
# a convex cylinder has M = +1/(2r) and the wall of a hole M = -1/(2r).
kind: curvature_classes
zero_tolerance:
  # |K| and |M| at or below these count as zero. They are in the scene's length
  # unit (1/unit^2 and 1/unit): the defaults treat a radius above 100 km (in mm)
  # as flat. Fitted curvatures from meshes need larger values; see docs.
  gaussian: 1.0e-10
  mean: 1.0e-5
classes:
  - id: PL
    name: planar
    gaussian: zero
    mean: zero
    example: a table top, a block's face
  - id: PC
    name: positive cylindrical
    gaussian: zero
    mean: positive
    example: the side of a bar or a bolt's shank
  - id: NC
    name: negative cylindrical
    gaussian: zero
    mean: negative
    example: the wall of a hole, a half-round cradle, a nut's thread
  - id: PE
    name: positive elliptic
    gaussian: positive
    mean: positive
    example: a ball, the outer side of a torus
  - id: NE
    name: negative elliptic
    gaussian: positive
    mean: negative
    example: a spherical socket
  - id: HY
    name: hyperbolic
    gaussian: negative
    mean: any
    example: a saddle, the inner side of a torus (a pulley groove)
