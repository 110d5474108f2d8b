"""STEP files read through OpenCASCADE: each face's analytic surface and its triangles.

A STEP file (ISO 10303-21) holds the part's B-rep: faces on planes, cylinders,
cones, spheres, tori and B-spline surfaces. :func:`read_step` returns them as a
:class:`TessellatedBrep`, every face tessellated by OpenCASCADE's mesher with
the face it came from, and the analytic faces' equations exactly as the file
has them. :mod:`apo_kb.geometry.brep` makes a body of it.

OpenCASCADE comes from ``cadquery-ocp-novtk`` (the ``step`` extra: about 380 MB),
imported when a STEP file is first read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["TessellatedBrep", "read_step", "LINEAR_DEFLECTION_MM", "ANGULAR_DEFLECTION_RAD"]

#: The mesher's chordal error (mm) and angle between neighbouring facets (rad).
LINEAR_DEFLECTION_MM = 0.05
ANGULAR_DEFLECTION_RAD = 0.5


@dataclass(frozen=True)
class TessellatedBrep:
    """A B-rep's faces, tessellated.

    Attributes
    ----------
    vertices : (n, 3) float
    triangles : (m, 3) int
        Wound outward (a reversed face's triangles turned).
    face_of_triangle : (m,) int
    faces : tuple of dict
        Per face: ``kind`` (plane, cylinder, cone, sphere, torus, or other: a
        B-spline or any surface without an equation here) and its equation
        in the file's frame (``point``, ``normal``; ``point``, ``axis``,
        ``radius``; ``point``, ``axis``, ``ref_radius``, ``semi_angle``;
        ``centre``, ``radius``; ``centre``, ``axis``, ``major``, ``minor``),
        ``reversed``.
    """

    vertices: np.ndarray
    triangles: np.ndarray
    face_of_triangle: np.ndarray
    faces: tuple


def read_step(path, where: str, linear: float = LINEAR_DEFLECTION_MM,
              angular: float = ANGULAR_DEFLECTION_RAD) -> TessellatedBrep:
    """The faces of the STEP file at ``path`` (a checked local path), tessellated.

    Raises
    ------
    InputError
        For a file OpenCASCADE cannot read, one with no face, or when
        OpenCASCADE is not installed.
    """
    try:  # OpenCASCADE is heavy (380 MB): only STEP shapes need it
        from OCP.BRep import BRep_Tool
        from OCP.BRepAdaptor import BRepAdaptor_Surface
        from OCP.BRepMesh import BRepMesh_IncrementalMesh
        from OCP.GeomAbs import GeomAbs_Cone, GeomAbs_Cylinder, GeomAbs_Plane, GeomAbs_Sphere, GeomAbs_Torus
        from OCP.IFSelect import IFSelect_RetDone
        from OCP.STEPControl import STEPControl_Reader
        from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
        from OCP.TopExp import TopExp_Explorer
        from OCP.TopLoc import TopLoc_Location
        from OCP.TopoDS import TopoDS
    except ImportError:
        raise InputError(f"{where}: reading STEP files needs OpenCASCADE; install it with "
                         f"pip install 'apo-kb[step]' (cadquery-ocp-novtk)") from None
    reader = STEPControl_Reader()
    if reader.ReadFile(str(path)) != IFSelect_RetDone or reader.TransferRoots() == 0:
        raise InputError(f"{where}: cannot read {path.name} as a STEP file")
    shape = reader.OneShape()
    BRepMesh_IncrementalMesh(shape, float(linear), False, float(angular), True)
    kinds = {GeomAbs_Plane: "plane", GeomAbs_Cylinder: "cylinder", GeomAbs_Cone: "cone",
             GeomAbs_Sphere: "sphere", GeomAbs_Torus: "torus"}
    verts, tris, owner, faces = [], [], [], []
    base = 0
    explorer = TopExp_Explorer(shape, TopAbs_FACE)
    while explorer.More():
        face = TopoDS.Face(explorer.Current())
        explorer.Next()
        loc = TopLoc_Location()
        mesh = BRep_Tool.Triangulation_s(face, loc)
        if mesh is None or mesh.NbTriangles() == 0:
            continue
        t = loc.Transformation()
        nodes = np.array([_xyz(mesh.Node(i).Transformed(t)) for i in range(1, mesh.NbNodes() + 1)])
        tri = np.array([mesh.Triangle(i).Get() for i in range(1, mesh.NbTriangles() + 1)], dtype=np.int64) - 1
        rev = face.Orientation() == TopAbs_REVERSED
        if rev:
            tri = tri[:, ::-1]
        ad = BRepAdaptor_Surface(face)
        kind = kinds.get(ad.GetType(), "other")
        faces.append({"kind": kind, "reversed": bool(rev), **_equation(ad, kind)})
        verts.append(nodes)
        tris.append(tri + base)
        owner.append(np.full(len(tri), len(faces) - 1))
        base += len(nodes)
    if not tris:
        raise InputError(f"{where}: {path.name} has no faces to tessellate")
    return TessellatedBrep(np.vstack(verts), np.vstack(tris), np.concatenate(owner), tuple(faces))


def _xyz(p) -> tuple[float, float, float]:
    return (p.X(), p.Y(), p.Z())


def _equation(ad, kind) -> dict:
    """The analytic surface's equation from OpenCASCADE's adaptor (file frame)."""
    if kind == "plane":
        pos = ad.Plane().Position()
        return {"point": np.array(_xyz(pos.Location())), "normal": np.array(_xyz(pos.Direction()))}
    if kind == "cylinder":
        c = ad.Cylinder()
        ax = c.Axis()
        return {"point": np.array(_xyz(ax.Location())), "axis": np.array(_xyz(ax.Direction())),
                "radius": float(c.Radius())}
    if kind == "cone":
        c = ad.Cone()
        ax = c.Axis()
        return {"point": np.array(_xyz(ax.Location())), "axis": np.array(_xyz(ax.Direction())),
                "ref_radius": float(c.RefRadius()), "semi_angle": float(c.SemiAngle())}
    if kind == "sphere":
        c = ad.Sphere()
        return {"centre": np.array(_xyz(c.Location())), "radius": float(c.Radius())}
    if kind == "torus":
        c = ad.Torus()
        ax = c.Axis()
        return {"centre": np.array(_xyz(ax.Location())), "axis": np.array(_xyz(ax.Direction())),
                "major": float(c.MajorRadius()), "minor": float(c.MinorRadius())}
    return {}
