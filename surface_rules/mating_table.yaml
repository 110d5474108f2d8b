# Which assembly relations a pair of continuous surfaces can form on its own
# (000, Figure 4, rebuilt from the text). Rows are the manipulated object's
# surface class, columns the environment's. Every one of the 36 pairs is listed.
#
#   contact: impossible  no area contact: the surfaces would interpenetrate
#   contact: plain       every contact normal of the pair is the same: 3d-a,
#                        handled by the planar task models
#   contact: curved      the pair can form the listed relations; which one
#                        occurs is decided by the distribution of the contact
#                        normals, not by this table
#
# equal_curvature: a curved pair touches over an area only when its curvatures
# are equal (a bar in a cradle of its own radius); otherwise it touches along a
# line or at a point, which is `otherwise` (a plain 3d-a).
#
# Decisions where the paper is unclear or contradicts itself:
# * PC-HY and HY-PC. The text says first that no hyperbolic surface can touch a
#   positive cylindrical one, then lists both among the 3d-d pairs. A bar lying
#   in a pulley's groove (the inner side of a torus, hyperbolic) with the
#   groove's cross-section radius equal to the bar's touches along a half
#   circle: a real 3d-d. We keep the pairs, as curved 3d-d with equal curvature.
# * An entry lists what the pair forms on its own. A bolt in a blind hole is
#   3d-h, but its PC-NC pair alone is 3d-e; the 3d-h comes with the planar
#   contact of the head or the bottom.
# * Equal curvature is required for every curved pair, including those the
#   text marks without it (PE-HY, HY-PE, HY-HY): two different curvatures meet
#   along a line or at a point, never over an area.
kind: mating_table
# Two curved surfaces have equal curvature (a shaft in its bore, a ball in its
# socket) when the concave one's radius exceeds the convex one's by at most
# radial_clearance (mm), or the two differ by at most relative_tolerance of
# the larger either way (modelling and tessellation). 0.3 mm radial covers the
# ISO 286 hole-basis clearance fits listed up to 18 mm (H11/a11 allows at most
# 0.255 mm radial at 16 mm); a shaft leaning on one side of such a bore is
# still coaxial within the distance tolerance, so it is still the mate.
fit:
  radial_clearance: 0.3
  relative_tolerance: 0.02
  fits: [H7/g6 sliding, H8/f7 running, H9/d9 loose running, H11/c11 loose running, H11/a11 very loose]
entries:
  # manipulated PL
  - {manipulated: PL, environment: PL, contact: plain}
  - {manipulated: PL, environment: PC, contact: plain}
  - {manipulated: PL, environment: NC, contact: impossible}
  - {manipulated: PL, environment: PE, contact: plain}
  - {manipulated: PL, environment: NE, contact: impossible}
  - {manipulated: PL, environment: HY, contact: impossible}
  # manipulated PC (a bar, a bolt)
  - {manipulated: PC, environment: PL, contact: plain}
  - {manipulated: PC, environment: PC, contact: plain}
  - manipulated: PC
    environment: NC
    contact: curved
    relations: [3d-c, 3d-d, 3d-e]
    equal_curvature: true
    otherwise: plain
    note: >-
      a bar in a cradle (3d-d), a peg through a hole (3d-e); a bolt seated in a
      hole is 3d-h only together with the planar contact of its head or tip
  - {manipulated: PC, environment: PE, contact: plain}
  - {manipulated: PC, environment: NE, contact: impossible}
  - manipulated: PC
    environment: HY
    contact: curved
    relations: [3d-d]
    equal_curvature: true
    otherwise: plain
    note: a bar in a pulley groove (see the decision above)
  # manipulated NC (a ring, a nut, a part with a hole)
  - {manipulated: NC, environment: PL, contact: impossible}
  - manipulated: NC
    environment: PC
    contact: curved
    relations: [3d-c, 3d-d, 3d-e]
    equal_curvature: true
    otherwise: plain
    note: a ring slid over a bar, a nut on a bolt
  - {manipulated: NC, environment: NC, contact: impossible}
  - manipulated: NC
    environment: PE
    contact: curved
    relations: [3d-d]
    equal_curvature: true
    otherwise: plain
    note: a half pipe laid over a ball of its radius
  - {manipulated: NC, environment: NE, contact: impossible}
  - {manipulated: NC, environment: HY, contact: impossible}
  # manipulated PE (a ball)
  - {manipulated: PE, environment: PL, contact: plain}
  - {manipulated: PE, environment: PC, contact: plain}
  - manipulated: PE
    environment: NC
    contact: curved
    relations: [3d-d]
    equal_curvature: true
    otherwise: plain
    note: a ball in a half pipe of its radius
  - {manipulated: PE, environment: PE, contact: plain}
  - manipulated: PE
    environment: NE
    contact: curved
    relations: [3d-h, 3d-f]
    equal_curvature: true
    otherwise: plain
    note: a ball in a socket
  - manipulated: PE
    environment: HY
    contact: curved
    relations: [3d-d]
    equal_curvature: true
    otherwise: plain
    note: a ball rolling in a pulley groove
  # manipulated NE (a socket)
  - {manipulated: NE, environment: PL, contact: impossible}
  - {manipulated: NE, environment: PC, contact: impossible}
  - {manipulated: NE, environment: NC, contact: impossible}
  - manipulated: NE
    environment: PE
    contact: curved
    relations: [3d-h, 3d-f]
    equal_curvature: true
    otherwise: plain
    note: a socket put over a ball
  - {manipulated: NE, environment: NE, contact: impossible}
  - {manipulated: NE, environment: HY, contact: impossible}
  # manipulated HY (a grooved wheel, a saddle)
  - {manipulated: HY, environment: PL, contact: impossible}
  - manipulated: HY
    environment: PC
    contact: curved
    relations: [3d-d]
    equal_curvature: true
    otherwise: plain
    note: a pulley set on a bar along its groove (see the decision above)
  - {manipulated: HY, environment: NC, contact: impossible}
  - manipulated: HY
    environment: PE
    contact: curved
    relations: [3d-d]
    equal_curvature: true
    otherwise: plain
    note: a grooved wheel set on a ball
  - {manipulated: HY, environment: NE, contact: impossible}
  - manipulated: HY
    environment: HY
    contact: curved
    relations: [3d-h, 3d-f]
    equal_curvature: true
    otherwise: plain
    note: two saddles of equal curvature
