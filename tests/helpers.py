"""Helpers shared by the test modules."""

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENES = REPO / "scenes"


def edit(path, old, new, count=1):
    """Replace ``old`` by ``new`` in the file at ``path``; ``old`` must be there."""
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, count))


def write(tmp_path, text, name="bad.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


HEAD = "kind: scene\nmanipulated: block\nobjects:\n" \
       "  - {id: table, fixed: true, shape: {box: {size: [200, 200, 20]}}, pose: {position: [0, 0, -10]}}\n"


def scene_on_table(manipulated: str, objects: str) -> str:
    """A millimetre scene: a 400 mm table top at z = 0, then ``objects`` (YAML
    list items, two spaces in)."""
    return (f"kind: scene\nunits: {{length: mm}}\nmanipulated: {manipulated}\nobjects:\n"
            "  - {id: table, fixed: true, role: table, shape: {box: {size: [400, 400, 20]}}, "
            "pose: {position: [0, 0, -10]}}\n" + objects)


def as_changes(demo: Path, out: Path) -> Path:
    """Write a scene-file demonstration as its first scene and changes of
    state (each later state: the objects whose pose changed, the objects added
    and removed), into ``out``; return the new demonstration file."""
    import yaml

    from apo_kb.files.reading import read_document
    from apo_kb.files.scene_files import scene_documents

    entries = scene_documents(demo)
    docs = [read_document(p).data for p, _, _ in entries]
    out.mkdir(parents=True, exist_ok=True)
    (out / "first.yaml").write_text(yaml.safe_dump(docs[0], sort_keys=False))
    states = [{"scene": "first.yaml"}]
    for (_, manipulated, _), before, after in zip(entries[1:], docs, docs[1:]):
        was = {o["id"]: o for o in before["objects"]}
        now = {o["id"]: o for o in after["objects"]}
        change = {}
        moved = [{"id": k, "pose": o["pose"]} for k, o in now.items() if k in was and o.get("pose") != was[k].get("pose")]
        added = [o for k, o in now.items() if k not in was]
        removed = [k for k in was if k not in now]
        for key, items in (("move", moved), ("add", added), ("remove", removed)):
            if items:
                change[key] = items
        state = {"change": change}
        if manipulated or after.get("manipulated"):
            state["manipulated"] = manipulated or after["manipulated"]
        states.append(state)
    path = out / "demonstration.yaml"
    path.write_text(yaml.safe_dump({"kind": "demonstration", "states": states}, sort_keys=False))
    return path


def observed_pose_errors(out_dir: Path, steps, truth, demo: Path):
    """(object, mm, degrees) of each observed step's pose in ``out_dir``'s
    demonstration against the truth, modulo the part's symmetry (the poses
    that fit as well, cleaned up alike)."""
    import numpy as np

    from apo_kb import load_demonstration
    from apo_kb.observation.registration import pose_error, surface_model, symmetry_axes
    from apo_kb.robot.waypoints import pose_from_json

    worlds, first = load_demonstration(out_dir / "demonstration.yaml"), load_demonstration(demo)[0]
    for k, s in enumerate(steps, 1):
        b = first.objects[s["manipulated"]].body
        model = surface_model(b.vertices, b.triangles)
        equal = [pose_from_json(p) for p in s["equal_fits"]]
        yield (s["manipulated"], *pose_error(model, worlds[k].objects[s["manipulated"]].object2world,
                                              np.array(truth["states"][k][s["manipulated"]]), equal,
                                              symmetry_axes(model)))


def unit_vectors():
    """A hypothesis strategy of unit 3-vectors (3,) float."""
    import numpy as np
    from hypothesis import strategies as st

    return st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.2).map(
        lambda v: np.asarray(v) / np.linalg.norm(v))


def seen_off(world, oid, turn, shift, frame=None):
    """``world`` with ``oid`` turned by ``turn`` (axis, degrees) about its centre
    and shifted by ``shift`` (3,), as an observation off by that; the whole seen
    in ``frame`` (4, 4), default the world's own."""
    import numpy as np

    from apo_kb.geometry.poses import matrix_about_axis

    frame = np.eye(4) if frame is None else frame
    o = world.objects[oid]
    c = o.world_vertices.mean(axis=0)
    r = matrix_about_axis(*turn)
    t = o.object2world.copy()
    t[:3, :3] = r @ t[:3, :3]
    t[:3, 3] = r @ (t[:3, 3] - c) + c + np.asarray(shift)
    poses = {k: frame @ (t if k == oid else v.object2world) for k, v in world.objects.items()}
    return world.with_poses(poses, manipulated=world.manipulated, path=world.path)
