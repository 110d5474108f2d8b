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

__all__ = ["TessellatedBrep", "StepPart", "read_step", "step_parts", "LINEAR_DEFLECTION_MM", "ANGULAR_DEFLECTION_RAD"]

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
        ``reversed``, and ``name``: the name the file gives the face, or ''.
    """

    vertices: np.ndarray
    triangles: np.ndarray
    face_of_triangle: np.ndarray
    faces: tuple


@dataclass(frozen=True)
class StepPart:
    """One part (a product that is no assembly) of a STEP file.

    Attributes
    ----------
    name : str
        The product's name, made unique within the file (``peg``, ``peg-2``
        for a second instance).
    part2file : (4, 4) float
        The part's placement in the file's frame, through every assembly
        above it.
    """

    name: str
    part2file: np.ndarray


def _ocp(where):
    try:  # OpenCASCADE is heavy (380 MB): only STEP shapes need it
        import OCP  # noqa: F401
    except ImportError:
        raise InputError(f"{where}: reading STEP files needs OpenCASCADE; install it with "
                         f"pip install 'apo-kb[step]' (cadquery-ocp-novtk)") from None


def _read(path, where):
    """The file read into an XCAF document: (reader, shape tool)."""
    _ocp(where)
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.STEPCAFControl import STEPCAFControl_Reader
    from OCP.TCollection import TCollection_ExtendedString
    from OCP.TDocStd import TDocStd_Document
    from OCP.XCAFDoc import XCAFDoc_DocumentTool

    doc = TDocStd_Document(TCollection_ExtendedString("XCAF"))
    reader = STEPCAFControl_Reader()
    reader.SetNameMode(True)
    if reader.ReadFile(str(path)) != IFSelect_RetDone or not reader.Transfer(doc):
        raise InputError(f"{where}: cannot read {path.name} as a STEP file")
    # the document must outlive its labels: the tool keeps it
    return reader, XCAFDoc_DocumentTool.ShapeTool_s(doc.Main()), doc


def _label_name(label) -> str:
    from OCP.TCollection import TCollection_AsciiString
    from OCP.TDataStd import TDataStd_Name
    attr = TDataStd_Name()
    if label.FindAttribute(TDataStd_Name.GetID_s(), attr):
        return TCollection_AsciiString(attr.Get()).ToCString().strip()
    return ""


def _leaves(tool) -> list[tuple[str, np.ndarray, object]]:
    """Every part of the document: (unique name, part2file, its shape in its own frame)."""
    from OCP.collections import Sequence_TDF_Label
    from OCP.TDF import TDF_Label
    from OCP.TopLoc import TopLoc_Location

    out, seen = [], {}

    def walk(label, above, depth):
        labels = Sequence_TDF_Label()
        if label is None:
            tool.GetFreeShapes(labels)
        else:
            tool.GetComponents_s(label, labels)
        for i in range(1, labels.Length() + 1):
            lab = labels.Value(i)
            ref = TDF_Label()
            if not (tool.IsReference_s(lab) and tool.GetReferredShape_s(lab, ref)):
                ref = lab
            here = above.Multiplied(tool.GetLocation_s(lab))
            if tool.IsAssembly_s(ref) and depth < 32:
                walk(ref, here, depth + 1)
                continue
            base = _label_name(ref) or _label_name(lab) or "part"
            seen[base] = seen.get(base, 0) + 1
            name = base if seen[base] == 1 else f"{base}-{seen[base]}"
            t = here.Transformation()
            m = np.eye(4)
            for r in range(3):
                for c in range(4):
                    m[r, c] = t.Value(r + 1, c + 1)
            out.append((name, m, tool.GetShape_s(ref)))

    walk(None, TopLoc_Location(), 0)
    return out


def step_parts(path, where) -> list[StepPart]:
    """The parts of the STEP file at ``path`` (a checked local path), each with
    its placement: what ``apo-kb import`` makes a scene of.

    Raises
    ------
    InputError
        For a file OpenCASCADE cannot read or one with no part.
    """
    _, tool, _doc = _read(path, where)
    parts = [StepPart(name, m) for name, m, _ in _leaves(tool)]
    if not parts:
        raise InputError(f"{where}: {path.name} holds no part")
    return parts


def read_step(path, where: str, part: str | None = None, linear: float = LINEAR_DEFLECTION_MM,
              angular: float = ANGULAR_DEFLECTION_RAD) -> TessellatedBrep:
    """The faces of the STEP file at ``path`` (a checked local path), tessellated:
    the whole file as placed in it, or with ``part`` that part in its own frame.

    Raises
    ------
    InputError
        For a file OpenCASCADE cannot read, one with no face, a ``part`` the
        file does not hold (the message lists those it does), or when
        OpenCASCADE is not installed.
    """
    reader, tool, _doc = _read(path, where)
    if part is None:
        shape = reader.Reader().OneShape()
    else:
        leaves = _leaves(tool)
        found = [sh for name, _, sh in leaves if name == part]
        if not found:
            names = ", ".join(repr(name) for name, _, _ in leaves[:20]) or "none"
            raise InputError(f"{where}: expected a part of {path.name}; found no part named {part!r} "
                             f"(its parts: {names})")
        shape = found[0]
    return _tessellated(shape, reader.Reader().WS().TransferReader(), path, where, linear, angular)


def _tessellated(shape, transfer, path, where, linear, angular) -> TessellatedBrep:
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.GeomAbs import GeomAbs_Cone, GeomAbs_Cylinder, GeomAbs_Plane, GeomAbs_Sphere, GeomAbs_Torus
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS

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
        faces.append({"kind": kind, "reversed": bool(rev), "name": _face_name(transfer, face), **_equation(ad, kind)})
        verts.append(nodes)
        tris.append(tri + base)
        owner.append(np.full(len(tri), len(faces) - 1))
        base += len(nodes)
    if not tris:
        raise InputError(f"{where}: {path.name} has no faces to tessellate")
    return TessellatedBrep(np.vstack(verts), np.vstack(tris), np.concatenate(owner), tuple(faces))


def _face_name(transfer, face) -> str:
    """The name the file gives a face (``ADVANCED_FACE('bore', ...)``), or ''."""
    entity = transfer.EntityFromShapeResult(face, 1)
    if entity is None or not hasattr(entity, "Name"):
        return ""
    name = entity.Name()
    return "" if name is None else name.ToCString().strip()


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
