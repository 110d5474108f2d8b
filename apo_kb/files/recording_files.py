"""Recording folders (docs/observation.md): written by ``apo-kb record``, read by
the observer, and the layout a real RGB-D recording is brought in.

::

    REC/recording.json            kind: recording; cameras, frames (id, time_s), files
    REC/models.yaml               kind: model_library: the objects, without poses
    REC/initial_scene.yaml        the first world state (a scene file)
    REC/cameras/<id>/scene_camera.json   BOP: {"<frame id>": {cam_K, cam_R_w2c, cam_t_w2c, depth_scale}}
    REC/cameras/<id>/gray/000000.png     8-bit grey (or rgb/000000.png, turned grey)
    REC/cameras/<id>/depth/000000.png    16-bit depth, depth_scale mm a unit, 0 missing
    REC/truth/truth.json          true poses and step frames (evaluation only)

Imports inside functions: Pillow and the observation's numpy work are heavy, and a
knowledge query must not pay for them.
"""

from __future__ import annotations

import functools
import io
import json
import logging
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .outputs import _clear_leftovers, _discard, _real
from .reading import read_bytes, read_json_document
from .schema import load_schema, schema_errors

__all__ = ["Recording", "load_recording", "RecordingWriter", "check_recording_target", "is_recording"]

log = logging.getLogger("apo_kb.files")

#: Largest recording.json read, bytes: 100,000 frames (the schema's most) take 5 MB.
RECORDING_BYTES = 16 * 1024 * 1024

#: Largest image read, pixels (Pillow's decompression-bomb guard, made strict).
MAX_IMAGE_PIXELS = 4096 * 4096


def is_recording(path) -> bool:
    """True for a folder holding ``recording.json``."""
    return Path(path).is_dir() and (Path(path) / "recording.json").is_file()


def _inside(base: Path, rel: str, doc, at) -> Path:
    p = base / rel
    if not p.resolve().is_relative_to(base.resolve()):
        raise doc.error(f"expected a file inside the recording folder {base}; found {rel!r}", at, cls=InputError)
    return p


@dataclass
class Recording:
    """A recording folder, read lazily: images are decoded when asked for.

    Attributes
    ----------
    path : Path
    cameras : list of Camera
    frame_ids : list of int
    times : (n,) float
        Seconds.
    library : Path
        The model library file.
    initial_scene : Path
    description : str
    """

    path: Path
    cameras: list
    frame_ids: list
    times: np.ndarray
    library: Path
    initial_scene: Path
    description: str = ""

    @functools.cached_property
    def _root(self) -> Path:
        """The folder with its links resolved: what every image must lie in."""
        return self.path.resolve()

    def _image(self, cam, folder: str, k: int) -> np.ndarray:
        from PIL import Image
        Image.MAX_IMAGE_PIXELS = MAX_IMAGE_PIXELS
        fid = self.frame_ids[k]
        base = self.path / "cameras" / cam.id
        names = [base / folder / f"{fid:06d}.png"]
        if folder == "gray":
            names.append(base / "rgb" / f"{fid:06d}.png")
        # A link out of the recording is as good as no file, and gets the same
        # message: what an error says must not tell what lies outside.
        inside = [n for n in names if n.resolve().is_relative_to(self._root)]
        f = next((n for n in inside if n.is_file()), names[0])
        if f not in inside:
            raise InputError("expected a readable PNG image; found none that can be used", file=str(f))
        try:
            img = Image.open(io.BytesIO(read_bytes(f, "PNG image")))
            arr = np.asarray(img.convert("L") if folder == "gray" and img.mode not in ("L",) else img)
        except InputError:
            raise
        except Exception as exc:  # Pillow raises many kinds for a damaged file
            raise InputError(f"expected a PNG image; found one Pillow cannot read ({type(exc).__name__}: {exc})",
                             file=str(f)) from None
        if arr.shape[:2] != (cam.size[1], cam.size[0]):
            raise InputError(f"expected an image of {cam.size[0]}x{cam.size[1]} pixels; found "
                             f"{arr.shape[1] if arr.ndim > 1 else 0}x{arr.shape[0]}", file=str(f))
        return arr

    def grey(self, cam, k: int) -> np.ndarray:
        """Frame ``k``'s grey image (h, w) uint8 from camera ``cam``."""
        a = self._image(cam, "gray", k)
        return a.astype(np.uint8) if a.ndim == 2 else a[:, :, 0].astype(np.uint8)

    def depth_mm(self, cam, k: int) -> np.ndarray:
        """Frame ``k``'s depth (h, w) float mm from camera ``cam``; 0 where missing."""
        a = self._image(cam, "depth", k)
        if a.ndim != 2:
            raise InputError(f"expected a one-channel 16-bit depth image; found {a.ndim} channels",
                             file=str(self.path / "cameras" / cam.id / "depth"))
        return a.astype(np.float64) * cam.depth_scale


def load_recording(path) -> Recording:
    """Read and check a recording folder's ``recording.json`` and its cameras.

    Raises
    ------
    InputError
        For a missing or malformed file, located; a camera whose parameters change
        between frames; frames out of time order.
    """
    from ..observation.cameras import check_camera
    if not isinstance(path, (str, os.PathLike)):
        raise InputError(f"expected a recording folder as a path; found {type(path).__name__}")
    base = Path(path)
    if not base.is_dir() or not (base / "recording.json").is_file():
        found = "a folder without one" if base.is_dir() else "no folder"
        raise InputError(f"{base}: expected a recording folder (holding recording.json); found {found}")
    doc = read_json_document(base / "recording.json", "recording file", cls=InputError, limit=RECORDING_BYTES)
    most = load_schema("recording")["properties"]["frames"]["maxItems"]
    frames = doc.data.get("frames") if isinstance(doc.data, dict) else None
    if isinstance(frames, list) and len(frames) > most:  # before the schema check, which is slow on a million
        raise doc.error(f"expected at most {most} frames; found {len(frames)}", ("frames",), cls=InputError)
    problems = schema_errors(doc, kinds=("recording",))
    if problems:
        raise InputError(str(problems[0]))
    data = doc.data
    ids = [f["id"] for f in data["frames"]]
    if len(set(ids)) < len(ids):
        k = next(i for i, fid in enumerate(ids) if fid in ids[:i])
        raise doc.error(f"expected a frame id once; found id {ids[k]} again", ("frames", k, "id"), cls=InputError)
    times = np.array([f["time_s"] for f in data["frames"]], float)
    if np.any(np.diff(times) <= 0):
        k = int(np.argmax(np.diff(times) <= 0)) + 1
        raise doc.error(f"expected frames in increasing time; found {times[k]:g} s after {times[k - 1]:g} s",
                        ("frames", k, "time_s"), cls=InputError)
    size = data.get("image_size")
    cameras = []
    for i, cid in enumerate(data["cameras"]):
        f = _inside(base, f"cameras/{cid}/scene_camera.json", doc, ("cameras", i))
        entries = read_json_document(f, "camera file (scene_camera.json)").data
        if not isinstance(entries, dict) or not entries or not all(isinstance(e, dict) for e in entries.values()):
            raise InputError("expected a mapping of frame ids to camera entries (BOP scene_camera.json); found "
                             f"{type(entries).__name__}", file=str(f))
        first = next(iter(entries.values()))
        if any({k: first.get(k) for k in ("cam_K", "cam_R_w2c", "cam_t_w2c")} !=
               {k: e.get(k) for k in ("cam_K", "cam_R_w2c", "cam_t_w2c")} for e in entries.values()):
            raise InputError("expected a fixed camera (the same entry for every frame); found entries that differ",
                             file=str(f))
        wh = _image_size(first.get("width_height", size), size, f, doc)
        cameras.append(check_camera(cid, first, wh, str(f)))
    return Recording(base, cameras, [f["id"] for f in data["frames"]], times,
                     _inside(base, data["library"], doc, ("library",)),
                     _inside(base, data["initial_scene"], doc, ("initial_scene",)), data.get("description", ""))


def _image_size(wh, size, camera_file, doc) -> list:
    """A camera's ``width_height``, checked: two whole numbers of pixels, as the
    recording's ``image_size`` says where it says one."""
    if wh is None:
        raise doc.error("expected image_size [width, height] (or width_height in the camera file); found none",
                        (), cls=InputError)
    if not (isinstance(wh, list) and len(wh) == 2 and all(type(v) is int and 8 <= v <= 4096 for v in wh)):
        raise InputError(f"expected width_height as two whole numbers of pixels from 8 to 4096; found {wh!r}",
                         file=str(camera_file))
    if size is not None and list(size) != wh:
        raise doc.error(f"expected image_size to be the cameras' width_height {wh}; found {size} "
                        f"(width_height of {camera_file})", ("image_size",), cls=InputError)
    return wh


def _png(arr: np.ndarray) -> bytes:
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(arr).save(buf, format="PNG", compress_level=1)
    return buf.getvalue()


def check_recording_target(target) -> None:
    """A recording replaces its folder whole: refuse a folder that holds
    anything but an earlier recording (a demonstration's scenes, a user's files)."""
    target = _real(target)
    if target.is_dir() and not (target / "recording.json").is_file() and any(target.iterdir()):
        raise InputError(f"{target}: expected a new folder or an earlier recording to replace; found a folder "
                         "holding other files (a recording replaces its folder whole)")


class RecordingWriter:
    """Write a recording folder as one set: into a folder beside the target,
    renamed into place by :meth:`finish` (an interrupted recording leaves nothing)."""

    def __init__(self, target):
        self.target = _real(target)
        if self.target.exists() and not self.target.is_dir():
            raise InputError(f"{self.target}: expected a folder for the recording; found a file")
        check_recording_target(self.target)
        self.tmp = self.target.parent / f".{self.target.name}.partial-{os.getpid()}"
        self.frames: list = []
        self.cameras: dict = {}
        try:
            self.target.parent.mkdir(parents=True, exist_ok=True)
            _clear_leftovers(self.target)
            _discard(self.tmp)
            self.tmp.mkdir()
            if self.target.is_dir():  # a recording replaced keeps its folder's mode
                os.chmod(self.tmp, self.target.stat().st_mode & 0o7777)
        except OSError as exc:
            raise InputError(f"{self.target}: cannot write the recording: {exc.strerror}") from None

    def frame(self, index: int, time_s: float, cam, grey, depth_units) -> None:
        """Store one camera's images of frame ``index``."""
        base = self.tmp / "cameras" / cam.id
        try:
            if cam.id not in self.cameras:
                (base / "gray").mkdir(parents=True)
                (base / "depth").mkdir()
                self.cameras[cam.id] = cam
            (base / "gray" / f"{index:06d}.png").write_bytes(_png(grey))
            (base / "depth" / f"{index:06d}.png").write_bytes(_png(depth_units))
        except OSError as exc:
            self.abort()
            raise InputError(f"{self.target}: cannot write the recording: {exc.strerror}") from None
        if not self.frames or self.frames[-1]["id"] != index:
            self.frames.append({"id": index, "time_s": round(float(time_s), 6)})

    def finish(self, description: str, library: dict, initial_scene: dict, truth: dict) -> None:
        """Write the metadata and move the folder into place."""
        import yaml
        meta = {"kind": "recording", "version": 1, "description": description, "units": {"length": "mm"},
                "cameras": list(self.cameras),
                "image_size": list(next(iter(self.cameras.values())).size),
                "frames": self.frames, "library": "models.yaml", "initial_scene": "initial_scene.yaml",
                "truth": "truth/truth.json"}
        try:
            for cid, cam in self.cameras.items():
                entry = dict(cam.to_bop(), width_height=list(cam.size))
                (self.tmp / "cameras" / cid / "scene_camera.json").write_text(
                    json.dumps({str(f["id"]): entry for f in self.frames}), encoding="utf-8")
            (self.tmp / "recording.json").write_text(json.dumps(meta, indent=1), encoding="utf-8")
            (self.tmp / "models.yaml").write_text(yaml.safe_dump(library, sort_keys=False), encoding="utf-8")
            (self.tmp / "initial_scene.yaml").write_text(yaml.safe_dump(initial_scene, sort_keys=False),
                                                         encoding="utf-8")
            (self.tmp / "truth").mkdir()
            (self.tmp / "truth" / "truth.json").write_text(json.dumps(truth, indent=1), encoding="utf-8")
            if self.target.exists():
                previous = self.target.parent / f".{self.target.name}.previous-{os.getpid()}"
                os.rename(self.target, previous)
                os.rename(self.tmp, self.target)
                shutil.rmtree(previous, ignore_errors=True)
            else:
                os.rename(self.tmp, self.target)
        except OSError as exc:
            self.abort()
            raise InputError(f"{self.target}: cannot write the recording: {exc.strerror}") from None

    def abort(self) -> None:
        """Remove the partial folder."""
        _discard(self.tmp)


def observed_demonstration_files(initial_scene: dict, worlds, steps, source: str) -> dict:
    """The files of an observed demonstration: ``demonstration.yaml`` (the first
    state's scene, then each step's change: the moved object's observed pose and
    the hand), one scene a state (the first state's document with the observed
    poses and hand: a folder of scenes, and each state for ``apo-kb recognize``)
    and ``observation.json`` (what the observer found in each step).

    Parameters
    ----------
    initial_scene : dict
        The first state's scene document.
    worlds : list of World
        The observed states, the first one first.
    steps : list of ObservedStep
    source : str
        The recording, for the descriptions.
    """
    import copy

    import yaml

    from ..geometry.poses import quaternion_from_matrix
    from ..geometry.vectors import json_rounded

    files, states = {}, []
    for k, w in enumerate(worlds):
        doc = copy.deepcopy(initial_scene)
        for o in doc["objects"]:
            t = w.objects[o["id"]].object2world
            if not o.get("fixed", False):
                o["pose"] = {"position": json_rounded(t[:3, 3]), "quaternion": json_rounded(quaternion_from_matrix(t[:3, :3]))}
        name = "s00_initial.yaml"   # two digits: a folder of scenes is taken in name order
        if k:
            st = steps[k - 1]
            doc["description"] = f"observed in {source}: step {k}, {st.manipulated} moved (frames " \
                                 f"{st.segment.first}-{st.segment.last})"
            doc["manipulated"] = st.manipulated
            doc.pop("hand", None)
            if w.hand is not None:
                doc["hand"] = {"position": json_rounded(w.hand)}
            name = f"s{k:02d}_{st.manipulated}.yaml"
        if k:  # the demonstration gives each later state as a change: linear in its length
            moved = next(o for o in doc["objects"] if o["id"] == steps[k - 1].manipulated)
            change = {"move": [{"id": moved["id"], "pose": moved["pose"]}]} | \
                ({"hand": doc["hand"]} if "hand" in doc else {})
            states.append({"change": change, "manipulated": moved["id"], "note": doc["description"]})
        else:
            states.append({"scene": name})
        files[name] = yaml.safe_dump(doc, sort_keys=False)
    files["demonstration.yaml"] = yaml.safe_dump({"kind": "demonstration",
                                                  "description": f"observed from the recording {source}",
                                                  "states": states}, sort_keys=False)
    files["observation.json"] = json.dumps({"recording": source, "steps": [s.to_dict() for s in steps]}, indent=1)
    return files
