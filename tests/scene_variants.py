"""Held-out variants of the curved and polyhedral scene kinds: each generator
draws a scene of one kind with random radii, slants and sizes (a bar in a wider
cradle, a ball in a socket, a key in a bore, a ring round a post, ...) and gives
the relation and the set of mating pairs (or None: any pair) its contacts must
have. `tests/world/test_scene_variants.py` loads each, moves some rigidly as a whole and
perturbs the manipulated object's pose by up to 0.5 mm and 0.5 degrees."""

import json
import math

import numpy as np

from apo_kb import build_shape
from apo_kb.geometry.poses import matrix_from_rpy_deg
from normal_sets import random_rotation

HEAD = "kind: scene\nunits: {length: mm}\nmanipulated: %s\nobjects:\n"
TABLE = "  - {id: table, fixed: true, role: table, shape: {box: {size: [400, 400, 20]}}, pose: {position: [0, 0, -10]}}\n"


def _mm(x: float) -> str:
    return f"{x:.6f}"


def _cradle(radius: float, width: float) -> str:
    """A fixed block 40 high whose top (z = 40) a half-round groove along y cuts."""
    return f"""\
  - id: cradle
    fixed: true
    shape:
      difference:
        - {{box: {{size: [{width:.3f}, 50, 40]}}}}
        - {{cylinder: {{radius: {_mm(radius)}, height: 60}}, name: groove, pose: {{position: [0, 0, 20], rpy: [90, 0, 0]}}}}
    pose: {{position: [0, 0, 20]}}
"""


def _v_groove() -> str:
    """A fixed block 40 high with a right-angled V-groove along y, its bottom at
    z = 40 - 20 sqrt(2)."""
    return """\
  - id: groove
    fixed: true
    shape:
      difference:
        - {box: {size: [80, 100, 40]}}
        - {box: {size: [40, 200, 40]}, pose: {position: [0, 0, 20], rpy: [0, 45, 0]}}
    pose: {position: [0, 0, 20]}
"""


def _pulley(major: float, minor: float, thickness: float) -> str:
    """A fixed disc of radius ``major`` round y, its centre at z = 50, with a
    groove of radius ``minor`` round its rim."""
    return f"""\
  - id: pulley
    fixed: true
    shape:
      difference:
        - {{cylinder: {{radius: {_mm(major)}, height: {_mm(thickness)}}}}}
        - {{torus: {{major: {_mm(major)}, minor: {_mm(minor)}}}, name: groove}}
    pose: {{position: [0, 0, 50], rpy: [90, 0, 0]}}
"""


def _countersink(r0: float, r1: float, h: float, cut: float = 1.0) -> str:
    """A fixed plate ``h`` thick, centred on the origin, with a countersink from
    radius ``r0`` to ``r1`` through it (its cone ``cut`` times as tall)."""
    return f"""\
  - id: plate
    fixed: true
    shape:
      difference:
        - box: {{size: [{2*r1+20:.3f}, {2*r1+20:.3f}, {_mm(h)}]}}
        - cone: {{radius_bottom: {_mm(r0)}, radius_top: {_mm(r1)}, height: {_mm(h * cut)}}}
          name: countersink
"""


def bar_in_cradle(rng):
    r = rng.uniform(3, 14); R = r + rng.uniform(0.8, 20)
    bz = 40 - R + r
    return HEAD % "bar" + TABLE + f"""\
{_cradle(R, 2*R+10)}  - id: bar
    shape: {{cylinder: {{radius: {_mm(r)}, height: 120}}, name: bar}}
    pose: {{position: [0, 0, {_mm(bz)}], rpy: [90, 0, 0]}}
""", ("3d-a", {"PC-NC"})


def crossed(rng):
    r1 = rng.uniform(3, 15); r2 = rng.uniform(3, 15); ang = rng.uniform(15, 90)
    return HEAD % "top" + TABLE + f"""\
  - id: bottom
    fixed: true
    shape: {{cylinder: {{radius: {_mm(r1)}, height: 150}}, name: bottom}}
    pose: {{position: [0, 0, {_mm(r1)}], rpy: [90, 0, 0]}}
  - id: top
    shape: {{cylinder: {{radius: {_mm(r2)}, height: 150}}, name: top}}
    pose: {{position: [0, 0, {_mm(2*r1+r2)}], rpy: [0, 90, {ang:.3f}]}}
""", ("3d-a", {"PC-PC"})


def ball_socket(rng):
    r = rng.uniform(3, 15); R = r + rng.uniform(0.8, 15)
    return HEAD % "ball" + TABLE + f"""\
  - id: block
    fixed: true
    shape:
      difference:
        - {{box: {{size: [{2*R+10:.3f}, {2*R+10:.3f}, {R+6:.3f}]}}}}
        - {{sphere: {{radius: {_mm(R)}}}, name: socket, pose: {{position: [0, 0, {(R+6)/2:.3f}]}}}}
    pose: {{position: [0, 0, {(R+6)/2:.3f}]}}
  - id: ball
    shape: {{sphere: {{radius: {_mm(r)}}}, name: ball}}
    pose: {{position: [0, 0, {_mm(6 + r)}]}}
""", ("3d-a", {"PE-NE"})


def ball_bar(rng):
    r = rng.uniform(3, 15); R = rng.uniform(3, 15)
    return HEAD % "ball" + TABLE + f"""\
  - id: bar
    fixed: true
    shape: {{cylinder: {{radius: {_mm(R)}, height: 150}}, name: bar}}
    pose: {{position: [0, 0, {_mm(R)}], rpy: [90, 0, 0]}}
  - id: ball
    shape: {{sphere: {{radius: {_mm(r)}}}, name: ball}}
    pose: {{position: [0, 0, {_mm(2*R + r)}]}}
""", ("3d-a", {"PE-PC"})


def cone_table(rng):
    rb = rng.uniform(8, 30); h = rng.uniform(20, 80)
    half = math.degrees(math.atan2(rb, h))
    pitch = 90 + half  # lay the cone on its side: a generator on the table
    # centre of base at distance: base circle centre lies at height rb*cos(half)
    z = rb * h / (2 * math.hypot(rb, h))
    return HEAD % "cone" + TABLE + f"""\
  - id: cone
    shape: {{cone: {{radius_bottom: {_mm(rb)}, height: {_mm(h)}}}, name: cone}}
    pose: {{position: [0, 0, {_mm(z)}], rpy: [0, {pitch:.6f}, 0]}}
""", ("3d-a", None)


def countersink(rng):
    r0 = rng.uniform(3, 8); r1 = r0 + rng.uniform(4, 15); h = rng.uniform(8, 25)
    return HEAD % "plug" + f"""\
{_countersink(r0, r1, h, 1.01)}  - id: plug
    shape: {{cone: {{radius_bottom: {_mm(r0)}, radius_top: {_mm(r1)}, height: {_mm(h)}}}, name: plug}}
""", ("3d-f", {"PC-NC"})


def ring_table(rng):
    R = rng.uniform(10, 40); r = rng.uniform(2, min(R * 0.6, 12))
    return HEAD % "ring" + TABLE + f"""\
  - id: ring
    shape: {{torus: {{major: {_mm(R)}, minor: {_mm(r)}}}, name: ring}}
    pose: {{position: [0, 0, {_mm(r)}]}}
""", ("3d-a", None)


def tilted_block(rng):
    a, b, c = rng.uniform(20, 60), 40, rng.uniform(30, 80)
    t = rng.uniform(8, 40); tr = math.radians(t)
    # block rotated by pitch t about y: bottom edge on table, a top-left edge touches wall at x = -20
    # corners in xz of a box a x c centred at 0, rotated by t (rpy pitch positive rotates x toward -z)
    R = np.array([[math.cos(tr), 0, math.sin(tr)], [0, 1, 0], [-math.sin(tr), 0, math.cos(tr)]])
    cs = np.array([[sx*a/2, 0, sz*c/2] for sx in (-1, 1) for sz in (-1, 1)]) @ R.T
    dx = -20 - cs[:, 0].min(); dz = -cs[:, 2].min()
    return HEAD % "block" + TABLE + f"""\
  - id: wall
    fixed: true
    shape: {{box: {{size: [20, 400, 150]}}}}
    pose: {{position: [-30, 0, 75]}}
  - id: block
    shape: {{box: {{size: [{_mm(a)}, {b}, {_mm(c)}]}}}}
    pose: {{position: [{_mm(dx)}, 0, {_mm(dz)}], rpy: [0, {t:.6f}, 0]}}
""", ("3d-c", None)


def ball_on_rim(rng):
    h = rng.uniform(3, 15); rb = h + rng.uniform(1, 20)
    z = 70 + math.sqrt(rb*rb - h*h)
    return HEAD % "ball" + TABLE + f"""\
  - id: plate
    fixed: true
    shape:
      difference:
        - {{box: {{size: [100, 100, 20]}}}}
        - {{cylinder: {{radius: {_mm(h)}, height: 40}}, name: hole}}
    pose: {{position: [0, 0, 60]}}
  - id: ball
    shape: {{sphere: {{radius: {_mm(rb)}}}, name: ball}}
    pose: {{position: [0, 0, {_mm(z)}]}}
""", ("3d-f", {"PE-PL"})


def block_edge_bar(rng):
    R = rng.uniform(4, 20); w = rng.uniform(10, 40); ang = rng.uniform(20, 70)
    # box w x w cross-section turned by ang about x: lowest edge at the bar's top line
    a = math.radians(ang)
    # lowest corner of square (±w/2, ±w/2) rotated by a: min z = -(w/2)(cos a + sin a)
    zc = 60 + R + (w/2)*(math.cos(a) + math.sin(a))
    yc = -(w/2)*(math.sin(a) - math.cos(a))
    return HEAD % "block" + TABLE + f"""\
  - id: bar
    fixed: true
    shape: {{cylinder: {{radius: {_mm(R)}, height: 200}}, name: bar}}
    pose: {{position: [0, 0, 60], rpy: [0, 90, 0]}}
  - id: block
    shape: {{box: {{size: [60, {_mm(w)}, {_mm(w)}]}}}}
    pose: {{position: [0, {_mm(yc)}, {_mm(zc)}], rpy: [{ang:.6f}, 0, 0]}}
""", ("3d-a", {"PL-PC"})


def ball_step(rng):
    rb = rng.uniform(5, 20); hs = rng.uniform(1, rb * 0.8)
    x = -math.sqrt(rb*rb - (rb - hs)**2)
    return HEAD % "ball" + TABLE + f"""\
  - id: step
    fixed: true
    shape: {{box: {{size: [40, 100, {_mm(hs)}]}}}}
    pose: {{position: [20, 0, {_mm(hs/2)}]}}
  - id: ball
    shape: {{sphere: {{radius: {_mm(rb)}}}, name: ball}}
    pose: {{position: [{_mm(x)}, 0, {_mm(rb)}]}}
""", ("3d-c", {"PE-PL"})


def cube_corner(rng):
    s = rng.uniform(10, 60); yaw = rng.uniform(-180, 180)
    z = s * math.sqrt(3) / 2
    return HEAD % "cube" + TABLE + f"""\
  - id: cube
    shape: {{box: {{size: [{_mm(s)}, {_mm(s)}, {_mm(s)}]}}}}
    pose: {{position: [0, 0, {_mm(z)}], rpy: [35.26439, 45, 0]}}
""", ("3d-a", {"PL-PL"})


def crossed_ridges(rng):
    w = rng.uniform(10, 30); ang = rng.uniform(20, 90)
    d = w / math.sqrt(2)
    return HEAD % "bar" + TABLE + f"""\
  - id: ridge
    fixed: true
    shape: {{box: {{size: [200, {_mm(w)}, {_mm(w)}]}}}}
    pose: {{position: [0, 0, {_mm(d)}], rpy: [45, 0, 0]}}
  - id: bar
    shape: {{box: {{size: [{_mm(w)}, 120, {_mm(w)}]}}}}
    pose: {{position: [0, 0, {_mm(3*d)}], rpy: [0, 45, {ang - 90:.6f}]}}
""", ("3d-a", {"PL-PL"})


def peg_hole(rng):
    r = rng.uniform(3, 15); R = r * rng.uniform(1.0, 1.015)
    depth = rng.uniform(10, 40)
    return HEAD % "peg" + TABLE + f"""\
  - id: plate
    fixed: true
    shape:
      difference:
        - {{box: {{size: [{4*R+20:.3f}, {4*R+20:.3f}, {_mm(depth)}]}}}}
        - {{cylinder: {{radius: {_mm(R)}, height: {_mm(depth*3)}}}, name: hole}}
    pose: {{position: [0, 0, {_mm(depth/2)}]}}
  - id: peg
    shape: {{cylinder: {{radius: {_mm(r)}, height: {_mm(depth*2)}}}, name: peg}}
    pose: {{position: [0, 0, {_mm(depth + 5)}]}}
""", ("3d-e", None)


def thick_bar_rims(rng):
    M = rng.uniform(25, 60); m = rng.uniform(3, 10); rb = m * rng.uniform(1.15, 2.5); t = 2 * m + rng.uniform(2, 10)
    z = 50 + M + math.sqrt(rb*rb - m*m)
    return HEAD % "bar" + TABLE + f"""\
{_pulley(M, m, t)}  - id: bar
    shape: {{cylinder: {{radius: {_mm(rb)}, height: 120}}, name: bar}}
    pose: {{position: [0, 0, {_mm(z)}], rpy: [0, 90, 0]}}
""", ("3d-c", None)


def bar_groove(rng):
    M = rng.uniform(25, 60); m = rng.uniform(3, 10); t = 2 * m + rng.uniform(2, 10)
    return HEAD % "bar" + TABLE + f"""\
{_pulley(M, m, t)}  - id: bar
    shape: {{cylinder: {{radius: {_mm(m)}, height: 120}}, name: bar}}
    pose: {{position: [0, 0, {_mm(50 + M)}], rpy: [0, 90, 0]}}
""", ("3d-d", {"PC-HY"})


def key_bore(rng):
    R = rng.uniform(8, 25); s_ = R * math.sqrt(2); L = rng.uniform(5, 30)
    return HEAD % "key" + TABLE + f"""\
  - id: plate
    fixed: true
    shape:
      difference:
        - {{box: {{size: [{4*R+10:.3f}, {4*R+10:.3f}, {L+10:.3f}]}}}}
        - {{cylinder: {{radius: {_mm(R)}, height: {L+30:.3f}}}, name: bore}}
    pose: {{position: [0, 0, {(L+10)/2:.3f}]}}
  - id: key
    shape: {{box: {{size: [{_mm(s_)}, {_mm(s_)}, {_mm(L)}]}}}}
    pose: {{position: [0, 0, {(L+10)/2:.3f}], rpy: [0, 0, {rng.uniform(0, 90):.3f}]}}
""", ("3d-e", {"PL-NC"})


def cube_cup(rng):
    R = rng.uniform(14, 30); s_ = R * rng.uniform(0.6, 1.3)
    h = math.sqrt(R*R - s_*s_/2)
    return HEAD % "cube" + TABLE + f"""\
  - id: cup
    fixed: true
    shape:
      difference:
        - {{box: {{size: [{3*R:.3f}, {3*R:.3f}, {R+5:.3f}]}}}}
        - {{sphere: {{radius: {_mm(R)}}}, name: cup, pose: {{position: [0, 0, {(R+5)/2:.3f}]}}}}
    pose: {{position: [0, 0, {(R+5)/2:.3f}]}}
  - id: cube
    shape: {{box: {{size: [{_mm(s_)}, {_mm(s_)}, {_mm(s_)}]}}}}
    pose: {{position: [0, 0, {_mm(R + 5 - h + s_/2)}], rpy: [0, 0, {rng.uniform(0, 90):.3f}]}}
""", ("3d-f", {"PL-NE"})


def steep_plug(rng):
    r0 = rng.uniform(3, 8); r1 = r0 + rng.uniform(5, 15); h = rng.uniform(10, 30)
    k = rng.uniform(0.3, 0.8)  # the plug's radius growth against the seat's
    return HEAD % "plug" + f"""\
{_countersink(r0, r1, h)}  - id: plug
    shape: {{cone: {{radius_bottom: {_mm(r0)}, radius_top: {_mm(r0 + k*(r1-r0))}, height: {_mm(h)}}}, name: plug}}
""", ("3d-f", {"PL-NC"})


def ring_post(rng):
    R = rng.uniform(10, 40); r = rng.uniform(2, min(R * 0.6, 12))
    return HEAD % "ring" + TABLE + f"""\
  - id: post
    fixed: true
    shape: {{cylinder: {{radius: {_mm(R - r)}, height: 60}}, name: post}}
    pose: {{position: [0, 0, 30]}}
  - id: ring
    shape: {{torus: {{major: {_mm(R)}, minor: {_mm(r)}}}, name: ring}}
    pose: {{position: [0, 0, {_mm(r)}]}}
""", ("3d-h", None)


def ball_in_ring(rng):
    # a ball resting in a torus ring lying flat (on the ring's inner side, HY? PE side): a ball of radius rb on a ring hole
    R = rng.uniform(10, 30); r = rng.uniform(2, min(R * 0.5, 8)); rb = (R - r) * rng.uniform(1.2, 2.5)
    # ball centre on the axis: distance from the tube centre circle = rb + r: h^2 + R^2 = (rb + r)^2
    h = math.sqrt((rb + r) ** 2 - R * R)
    return HEAD % "ball" + TABLE + f"""\
  - id: ring
    fixed: true
    shape: {{torus: {{major: {_mm(R)}, minor: {_mm(r)}}}, name: ring}}
    pose: {{position: [0, 0, {_mm(r)}]}}
  - id: ball
    shape: {{sphere: {{radius: {_mm(rb)}}}, name: ball}}
    pose: {{position: [0, 0, {_mm(r + h)}]}}
""", ("3d-f", None)


def wedge_v(rng):
    b = rng.uniform(15, 40); t = rng.uniform(8, 24)
    w = (t / 2) / math.sin(math.radians(b))
    if w > 26: w = 26; t = 2 * w * math.sin(math.radians(b))
    z = 40 - 20 * math.sqrt(2) + w
    return HEAD % "wedge" + TABLE + f"""\
{_v_groove()}  - id: wedge
    shape:
      intersection:
        - {{box: {{size: [200, 60, {_mm(t)}]}}, pose: {{rpy: [0, {b:.6f}, 0]}}}}
        - {{box: {{size: [200, 60, {_mm(t)}]}}, pose: {{rpy: [0, {-b:.6f}, 0]}}}}
    pose: {{position: [0, 0, {_mm(z)}]}}
""", ("3d-c", {"PL-PL"})


def block_ridge(rng):
    w = rng.uniform(10, 30); s_ = rng.uniform(40, 80); yaw = rng.uniform(0, 90); th = rng.uniform(5, 15)
    d = w / math.sqrt(2)
    return HEAD % "plate" + TABLE + f"""\
  - id: ridge
    fixed: true
    shape: {{box: {{size: [{_mm(w)}, 200, {_mm(w)}]}}}}
    pose: {{position: [0, 0, {_mm(d)}], rpy: [0, 45, 0]}}
  - id: plate
    shape: {{box: {{size: [{_mm(s_)}, {_mm(s_)}, {_mm(th)}]}}}}
    pose: {{position: [0, 0, {_mm(2*d + th/2)}], rpy: [0, 0, {yaw:.4f}]}}
""", ("3d-a", {"PL-PL"})


def ring_standing(rng):
    R = rng.uniform(10, 40); r = rng.uniform(2, min(R * 0.6, 12))
    return HEAD % "ring" + TABLE + f"""\
  - id: ring
    shape: {{torus: {{major: {_mm(R)}, minor: {_mm(r)}}}, name: ring}}
    pose: {{position: [0, 0, {_mm(R + r)}], rpy: [90, 0, {rng.uniform(0, 180):.3f}]}}
""", ("3d-a", {"PE-PL"})


def ball_in_cradle(rng):
    r = rng.uniform(3, 14); R = r + rng.uniform(1, 20)
    bz = 40 - R + r
    return HEAD % "ball" + TABLE + f"""\
{_cradle(R, 2*R+10)}  - id: ball
    shape: {{sphere: {{radius: {_mm(r)}}}, name: ball}}
    pose: {{position: [0, 0, {_mm(bz)}]}}
""", ("3d-a", {"PE-NC"})


def bar_in_v(rng):
    r = rng.uniform(4, 18)
    # V-groove of 90 degrees, bottom at z = 40 - 20 sqrt(2); bar axis along y touches both walls
    zb = 40 - 20 * math.sqrt(2)
    z = zb + r * math.sqrt(2)
    return HEAD % "bar" + TABLE + f"""\
{_v_groove()}  - id: bar
    shape: {{cylinder: {{radius: {_mm(r)}, height: 80}}, name: bar}}
    pose: {{position: [0, 0, {_mm(z)}], rpy: [90, 0, 0]}}
""", ("3d-c", {"PC-PL"})


def ball_in_corner(rng):
    r = rng.uniform(3, 20)
    return HEAD % "ball" + TABLE + f"""\
  - id: wall1
    fixed: true
    shape: {{box: {{size: [20, 200, 100]}}}}
    pose: {{position: [-10, 0, 50]}}
  - id: wall2
    fixed: true
    shape: {{box: {{size: [200, 20, 100]}}}}
    pose: {{position: [100, -10, 50]}}
  - id: ball
    shape: {{sphere: {{radius: {_mm(r)}}}, name: ball}}
    pose: {{position: [{_mm(r)}, {_mm(r)}, {_mm(r)}]}}
""", ("3d-f", {"PE-PL"})


def bar_on_groove_rims(rng):
    R = rng.uniform(8, 15); r = R * rng.uniform(1.2, 1.6)
    # a bar thicker than a cradle's groove lying along it, on the groove's two rims (z = 40)
    z = 40 + math.sqrt(r * r - R * R)
    return HEAD % "bar" + TABLE + f"""\
{_cradle(R, 2*R+30)}  - id: bar
    shape: {{cylinder: {{radius: {_mm(r)}, height: 40}}, name: bar}}
    pose: {{position: [0, 0, {_mm(z)}], rpy: [90, 0, 0]}}
""", ("3d-c", None)


def ball_on_three(rng):
    r = rng.uniform(5, 15); d = 2 * r  # three balls touching each other in a triangle, a fourth on top
    h = r * math.sqrt(8.0 / 3.0)
    pts = [(d / math.sqrt(3) * math.cos(a), d / math.sqrt(3) * math.sin(a)) for a in (0, 2 * math.pi / 3, 4 * math.pi / 3)]
    objs = "".join(f"""\
  - id: b{k}
    fixed: true
    shape: {{sphere: {{radius: {_mm(r)}}}, name: b{k}}}
    pose: {{position: [{_mm(x)}, {_mm(y)}, {_mm(r)}]}}
""" for k, (x, y) in enumerate(pts))
    return HEAD % "top" + TABLE + objs + f"""\
  - id: top
    shape: {{sphere: {{radius: {_mm(r)}}}, name: top}}
    pose: {{position: [0, 0, {_mm(r + h)}]}}
""", ("3d-f", {"PE-PE"})


def peg_in_countersink(rng):
    r0 = rng.uniform(3, 8); r1 = r0 + rng.uniform(5, 15); h = rng.uniform(10, 30)
    rp = rng.uniform(r0 + 1, r1 - 3)
    # the cone's radius at z (centred, height h): r0 + (r1-r0) (z + h/2)/h = rp -> z
    z0 = (rp - r0) / (r1 - r0) * h - h / 2
    return HEAD % "peg" + f"""\
{_countersink(r0, r1, h)}  - id: peg
    shape: {{cylinder: {{radius: {_mm(rp)}, height: 30}}, name: peg}}
    pose: {{position: [0, 0, {_mm(z0 + 15)}]}}
""", ("3d-f", {"PL-NC"})


#: Each kind's generator: ``rng -> (scene text, (relation, pairs or None))``.
def small_block_on_ridge(rng, joined: bool = False):
    """A block 5 to 20 on a side, turned at random, lowered onto a ridge (a
    square bar 40 wide on its edge, along y) until it touches: its corners,
    edges and faces come within the tolerance of the crest and both slopes at
    once. ``joined``: the ridge is one solid with a far block, so not convex."""
    w = 40.0
    d = w / math.sqrt(2)
    size, rpy = rng.uniform(5, 20, 3), rng.uniform(-180, 180, 3)
    unit = np.array([[x, y, z] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])
    c = (unit * size) @ matrix_from_rpy_deg(rpy).T
    # the lowest gap over the roof z = 2d - |x|: at a corner, or where an edge crosses x = 0
    gaps = [z - (2 * d - abs(x)) for x, _, z in c if abs(x) <= d]
    for i, j in ((i, j) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1):
        if (c[i, 0] > 0) != (c[j, 0] > 0):
            t = c[i, 0] / (c[i, 0] - c[j, 0])
            gaps.append(c[i, 2] + t * (c[j, 2] - c[i, 2]) - 2 * d)
    ridge = f"{{box: {{size: [{w}, 200, {w}]}}}}"
    if joined:
        ridge = f"{{union: [{ridge}, {{box: {{size: [10, 10, 10]}}, pose: {{position: [0, 0, 150]}}}}]}}"
    return HEAD % "block" + TABLE + f"""\
  - id: ridge
    fixed: true
    shape: {ridge}
    pose: {{position: [0, 0, {_mm(d)}], rpy: [0, 45, 0]}}
  - id: block
    shape: {{box: {{size: [{_mm(size[0])}, {_mm(size[1])}, {_mm(size[2])}]}}}}
    pose: {{position: [0, 0, {_mm(-min(gaps))}], rpy: [{rpy[0]:.6f}, {rpy[1]:.6f}, {rpy[2]:.6f}]}}
""", ("3d-a", {"PL-PL"})


_WALL = """\
  - id: wall
    fixed: true
    shape: {box: {size: [20, 400, 150]}}
    pose: {position: [-30, 0, 75]}
"""


def solid_at_random(rng, kind: str, wall: bool):
    """A box, a cylinder, a frustum or a pointed cone of random size turned at
    random and set down on the table (its lowest point at z = 0) and, with
    ``wall``, against a wall at x = -20: it rests on a corner, an edge, a rim,
    a tip or a side, and the relation is that of the table's normal (3d-a) or
    of the table's and the wall's (3d-c)."""
    spec = {"box": {"box": {"size": rng.uniform(5, 40, 3).round(4).tolist()}},
            "cylinder": {"cylinder": {"radius": round(rng.uniform(3, 20), 4), "height": round(rng.uniform(5, 60), 4)}},
            "frustum": {"cone": {"radius_bottom": round(rng.uniform(3, 20), 4),
                                 "radius_top": round(rng.uniform(0.5, 10), 4), "height": round(rng.uniform(5, 40), 4)}},
            "cone": {"cone": {"radius_bottom": round(rng.uniform(3, 20), 4), "radius_top": 0.0,
                              "height": round(rng.uniform(5, 40), 4)}}}[kind]
    rpy = rng.uniform(-180, 180, 3)
    v = build_shape(spec).vertices @ matrix_from_rpy_deg(rpy).T
    x = -20 - v[:, 0].min() if wall else 0.0
    return HEAD % "part" + TABLE + (_WALL if wall else "") + f"""\
  - id: part
    shape: {json.dumps(spec)}
    pose: {{position: [{_mm(x)}, 0, {_mm(-v[:, 2].min())}], rpy: [{rpy[0]:.6f}, {rpy[1]:.6f}, {rpy[2]:.6f}]}}
""", ("3d-c" if wall else "3d-a", None)


def moved_and_disturbed(world, rng) -> np.ndarray:
    """The whole world moved rigidly (a random turn, a shift of about 100),
    then its manipulated object disturbed (:func:`disturb`); the motion (4, 4)."""
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = random_rotation(rng), rng.normal(size=3) * 100
    for o in world.objects.values():
        o.object2world = t @ o.object2world
    disturb(world, rng)
    return t


def disturb(world, rng):
    """The manipulated object turned by up to 0.5 degrees about a random axis
    and moved by up to 0.5 mm."""
    o = world.object(world.manipulated)
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = math.radians(rng.uniform(0.0, 0.5))
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    turn = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k
    shift = rng.normal(size=3)
    t = o.object2world.copy()
    t[:3, :3] = turn @ t[:3, :3]
    t[:3, 3] += shift / np.linalg.norm(shift) * rng.uniform(0.0, 0.5)
    o.object2world = t


VARIANTS = {
    "bar_in_cradle": bar_in_cradle,
    "crossed": crossed,
    "ball_socket": ball_socket,
    "ball_bar": ball_bar,
    "cone_table": cone_table,
    "countersink": countersink,
    "ring_table": ring_table,
    "tilted_block": tilted_block,
    "ball_on_rim": ball_on_rim,
    "block_edge_bar": block_edge_bar,
    "ball_step": ball_step,
    "cube_corner": cube_corner,
    "crossed_ridges": crossed_ridges,
    "peg_hole": peg_hole,
    "thick_bar_rims": thick_bar_rims,
    "bar_groove": bar_groove,
    "key_bore": key_bore,
    "cube_cup": cube_cup,
    "steep_plug": steep_plug,
    "ring_post": ring_post,
    "ball_in_ring": ball_in_ring,
    "wedge_v": wedge_v,
    "block_ridge": block_ridge,
    "ring_standing": ring_standing,
    "ball_in_cradle": ball_in_cradle,
    "bar_in_v": bar_in_v,
    "ball_in_corner": ball_in_corner,
    "bar_on_groove_rims": bar_on_groove_rims,
    "ball_on_three": ball_on_three,
    "peg_in_countersink": peg_in_countersink,
    "small_block_on_ridge": small_block_on_ridge,
    "box_at_random_on_table": lambda rng: solid_at_random(rng, "box", False),
    "box_at_random_in_corner": lambda rng: solid_at_random(rng, "box", True),
    "frustum_at_random_on_table": lambda rng: solid_at_random(rng, "frustum", False),
    "frustum_at_random_in_corner": lambda rng: solid_at_random(rng, "frustum", True),
    "cone_at_random_in_corner": lambda rng: solid_at_random(rng, "cone", True),
    "cylinder_at_random_in_corner": lambda rng: solid_at_random(rng, "cylinder", True),
}
