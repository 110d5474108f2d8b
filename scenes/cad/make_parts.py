"""Build the CAD development set of scenes/cad/ from a parametric CAD library.

    pip install -e '.[cad]'           # build123d and bd_warehouse (OpenCASCADE)
    python scenes/cad/make_parts.py   # rewrites scenes/cad/parts/*.stl and *.step
    python scenes/cad/make_parts.py gear_m2z16   # only the parts named

Each part is written as STEP (the B-rep), as a fine and a coarse STL (chordal
error 0.01 mm and 0.1 mm) and as a published-style OBJ: vertices split at every
face's seam (one normal each, as exporters that write normals per corner do)
and T-junctions left where a triangle was split on one side only. The scenes
of this folder name the coarse STLs or the OBJs; the tests read them as
committed, so neither build123d nor this script is needed to use them.

The nut is turned on its bolt so that the threads are in phase: the angle
whose overlap of the two solids is least, found here once and written into
the scenes.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
#: The gear plate's shafts apart: the gears' centre distance and their backlash.
GEAR_CENTRES = 40.1
PARTS = HERE / "parts"


def parts():
    """name -> build123d solid, in the part's own frame (mm)."""
    from bd_warehouse.fastener import HexHeadScrew, HexNut
    from build123d import Axis, Box, Cylinder, GeomType, Pos, chamfer, fillet

    out = {}
    out["bolt_m12"] = HexHeadScrew("M12-1.75", length=30, fastener_type="iso4017", simple=False)
    out["nut_m12"] = HexNut("M12-1.75", fastener_type="iso4032", simple=False)
    out["bolt_m8"] = HexHeadScrew("M8-1.25", length=25, fastener_type="iso4017", simple=False)
    out["nut_m8"] = HexNut("M8-1.25", fastener_type="iso4032", simple=False)
    # A 9 mm plate with a bore of 16.52 mm, chamfered 1 mm at its top, and a
    # 16 mm peg with a filleted top and a chamfered tip: a sliding fit with
    # 0.26 mm radial clearance (H11/c11 territory).
    plate = Pos(0, 0, 4.5) * (Box(60, 60, 9) - Cylinder(8.26, 9))
    top_rim = plate.edges().filter_by(GeomType.CIRCLE).group_by(Axis.Z)[-1]
    out["plate_bore"] = chamfer(top_rim, 1.0)
    peg = Pos(0, 0, 15) * Cylinder(8.0, 30)
    peg = fillet(peg.edges().group_by(Axis.Z)[-1], 1.0)
    out["peg_16"] = chamfer(peg.edges().group_by(Axis.Z)[0], 0.8)
    # A dowel pin and a plate with a blind hole of its diameter (a locating fit).
    block = Pos(0, 0, 10) * (Box(40, 40, 20) - Pos(0, 0, 5) * Cylinder(5.0, 10))
    out["block_blind_hole"] = chamfer(block.edges().filter_by(GeomType.CIRCLE).group_by(Axis.Z)[-1], 0.5)
    pin = Pos(0, 0, 12) * Cylinder(4.99, 24)
    out["dowel_10"] = chamfer(pin.edges(), 0.5)
    # A spur gear (module 2, 24 teeth, 10 mm wide) with a 12.1 mm bore, and a
    # 12 mm shaft standing in a base plate: the bore slides 10 mm down the shaft.
    from bd_warehouse.gear import SpurGear

    gear = SpurGear(module=2, tooth_count=24, pressure_angle=20, thickness=10, root_fillet=0.5)
    gear = Pos(0, 0, 5) * gear - Pos(0, 0, 5) * Cylinder(6.05, 12)
    out["gear_m2z24"] = chamfer(gear.edges().filter_by(GeomType.CIRCLE).group_by(Axis.Z)[-1]
                                .filter_by(lambda e: e.radius < 7), 0.5)
    base = Pos(0, 0, 5) * Box(50, 50, 10) + Pos(0, 0, 30) * Cylinder(6.0, 40)
    out["shaft_12"] = chamfer(base.edges().filter_by(GeomType.CIRCLE).group_by(Axis.Z)[-1], 0.5)
    # Its mate, module 2 with 16 teeth, and a plate with two 12 mm shafts the
    # two gears' centre distance apart, 2 x (24 + 16) / 2 = 40 mm, and 0.1 mm
    # more: that is the pair's backlash (2 x 0.1 x tan 20 = 0.07 mm).
    pinion = SpurGear(module=2, tooth_count=16, pressure_angle=20, thickness=10, root_fillet=0.5)
    pinion = Pos(0, 0, 5) * pinion - Pos(0, 0, 5) * Cylinder(6.05, 12)
    out["gear_m2z16"] = chamfer(pinion.edges().filter_by(GeomType.CIRCLE).group_by(Axis.Z)[-1]
                                .filter_by(lambda e: e.radius < 7), 0.5)
    plate = (Pos(0, 0, 5) * Box(100, 36, 10) + Pos(-GEAR_CENTRES / 2, 0, 30) * Cylinder(6.0, 40)
             + Pos(GEAR_CENTRES / 2, 0, 30) * Cylinder(6.0, 40))
    out["gear_plate"] = chamfer(plate.edges().filter_by(GeomType.CIRCLE).group_by(Axis.Z)[-1], 0.5)
    return out


def write(name, solid, tolerances=(("coarse", 0.1), ("fine", 0.01))):
    from build123d import export_step, export_stl

    PARTS.mkdir(exist_ok=True)
    export_step(solid, str(PARTS / f"{name}.step"))
    # OpenCASCADE keeps a finer triangulation once made: the coarse one first.
    for tag, tol in tolerances:
        export_stl(solid, str(PARTS / f"{name}_{tag}.stl"), tolerance=tol, angular_tolerance=1.0)


def published_obj(stl: Path, out: Path, seed: int = 0) -> None:
    """The STL written as an exporter that splits vertices per face and leaves
    T-junctions would: every triangle its own three vertices, and one in five
    of the edges inside flat faces split at its middle on one side only (the
    triangle across it is not), as where a face's boundary was subdivided and
    its neighbour's was not. Only flat edges: a curved face's chord has its
    middle off the surface, where no exporter puts a vertex."""
    import trimesh

    tm = trimesh.load(stl, force="mesh")
    rng = np.random.default_rng(seed)
    # Edges inside planar faces of four triangles or more (a strip of a
    # cylinder is a planar quad of two: the middle of its diagonal is off the
    # cylinder).
    in_face = np.zeros(len(tm.faces), dtype=bool)
    for facet in tm.facets:
        if len(facet) >= 4:
            in_face[facet] = True
    inner = (tm.face_adjacency_angles < np.radians(0.01)) & in_face[tm.face_adjacency].all(axis=1)
    flat, edges = tm.face_adjacency[inner], tm.face_adjacency_edges[inner]
    v = tm.vertices[tm.faces].reshape(-1, 3)
    faces = np.arange(len(v)).reshape(-1, 3).tolist()
    extra, taken = [], set()
    for k in rng.choice(len(flat), size=max(len(flat) // 5, 1), replace=False):
        t = int(flat[k, 0])
        if t in taken:
            continue
        taken.add(t)
        ends = {int(x) for x in edges[k]}
        corners = [int(x) for x in tm.faces[t]]
        side = next(i for i in range(3) if {corners[i], corners[(i + 1) % 3]} == ends)
        a, b, c = faces[t][side], faces[t][(side + 1) % 3], faces[t][(side + 2) % 3]
        extra.append((v[a] + v[b]) / 2.0)
        m = len(v) + len(extra) - 1
        faces[t] = [a, m, c]
        faces.append([m, b, c])
    v = np.vstack([v, np.asarray(extra).reshape(-1, 3)])
    with open(out, "w") as fh:
        fh.write(f"# {stl.name} as published: split seams, T-junctions\n")
        fh.writelines(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in v)
        fh.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)


def thread_phase(bolt, nut, bolt2world, nut_height) -> float:
    """The turn of the nut about the bolt's axis (degrees) at which the two
    overlap least, at ``nut_height`` above the bolt's head."""
    import manifold3d as mf
    import trimesh

    def solid(tm, t):
        v = tm.vertices @ t[:3, :3].T + t[:3, 3]
        return mf.Manifold(mf.Mesh64(np.ascontiguousarray(v), np.ascontiguousarray(tm.faces, dtype=np.uint64)))

    b = solid(bolt, bolt2world)

    def overlap(deg):
        t = trimesh.transformations.rotation_matrix(math.radians(deg), [0, 0, 1])
        t[2, 3] = nut_height
        return (b ^ solid(nut, t)).volume()

    coarse = min(range(0, 360, 5), key=overlap)
    fine = min(np.arange(coarse - 5, coarse + 5, 0.25), key=overlap)
    return float(fine % 360), overlap(fine)


def name_faces(step: Path, names: dict) -> None:
    """Give the faces of a STEP file names, as CAD programs that name faces write
    them (``ADVANCED_FACE('hole', ...)``): ``names`` maps (product, surface type,
    k) to a name, k counting that product's faces of that type in file order."""
    import re

    text = step.read_text()
    surface_of = dict(re.findall(r"#(\d+) = (\w+_SURFACE)\(", text))
    # each product's faces follow its PRODUCT entity in the files build123d writes
    starts = [(m.start(), m.group(1)) for m in re.finditer(r"PRODUCT\('([^']*)'", text)]
    seen: dict = {}

    def rename(m):
        product = [p for at, p in starts if at < m.start()][-1]
        kind = surface_of.get(m.group(1), "").replace("_SURFACE", "").lower()
        k = seen.setdefault((product, kind), 0)
        seen[(product, kind)] = k + 1
        name = names.get((product, kind, k))
        return m.group(0) if name is None else m.group(0).replace("ADVANCED_FACE('',", f"ADVANCED_FACE('{name}',")

    text = re.sub(r"#\d+ = ADVANCED_FACE\('',\([^;]*?\),#(\d+),\.[TF]\.\);",
                  rename, text, flags=re.S)
    step.write_text(text)


def assembly(solids) -> None:
    """The dowel in its blind hole as an assembly STEP file: the block and the
    pin as two products, the pin placed in the hole, the hole's faces named."""
    from build123d import Compound, Pos, export_step

    block, pin = solids["block_blind_hole"].moved(Pos(0, 0, 0)), Pos(0, 0, 10) * solids["dowel_10"]
    block.label, pin.label = "block", "dowel"
    path = PARTS / "dowel_block_assembly.step"
    export_step(Compound(children=[block, pin], label="dowel_block"), str(path))
    name_faces(path, {("block", "cylindrical", 0): "hole", ("dowel", "cylindrical", 0): "pin"})


def main(names=()) -> int:
    """Write every part, or only those named (``make_parts.py gear_m2z16``)."""
    solids = parts()
    for name, solid in solids.items():
        if names and name not in names:
            continue
        write(name, solid)
        print(f"wrote {name}")
    if names:
        return 0
    assembly(solids)
    print("wrote dowel_block_assembly")
    for name in ("bolt_m8", "nut_m8", "peg_16", "plate_bore"):
        published_obj(PARTS / f"{name}_coarse.stl", PARTS / f"{name}_published.obj")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
