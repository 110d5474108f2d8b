"""``apo-kb record`` and ``apo-kb observe``: a demonstration rendered into a
recording, and a recording observed back into world states.

Imports inside functions: scipy, pybullet and the observation are heavy, and a
knowledge query must not pay for them.
"""

from __future__ import annotations

import re
import sys

from ..errors import InputError
from .output import _emit, _kb, terminal_write
from .parser import EXIT_NOT_RECOGNISED, EXIT_OK


def progress(stage: str, done: int, total: int) -> None:
    """A progress line on a terminal only: ``stage done/total``."""
    if sys.stderr.isatty():
        width = 30
        filled = int(width * done / max(total, 1))
        terminal_write(f"\r{stage:<13} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}"
                         + ("\n" if done >= total else ""))
        sys.stderr.flush()


def _size(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d{1,4})\s*[xX]\s*(\d{1,4})\s*", text or "")
    if not m or not (16 <= int(m.group(1)) <= 4096 and 16 <= int(m.group(2)) <= 4096):
        raise InputError(f"expected --size as WIDTHxHEIGHT (16 to 4096 pixels each, like 640x480); found {text!r}")
    return int(m.group(1)), int(m.group(2))


def cmd_record(args) -> int:
    from ..facade import record

    size = _size(args.size)

    def on_frame(k):
        if sys.stderr.isatty() and k % 10 == 0:
            terminal_write(f"\rrecorded {k + 1} frames")
            sys.stderr.flush()

    truth = record(args.demonstration, args.out, cameras=args.cameras, noise_mm=args.noise, fps=args.fps,
                   seed=args.seed, size=size, kb=_kb(args), on_frame=on_frame, elevation_deg=args.elevation)
    if sys.stderr.isatty():
        sys.stderr.write("\n")
    if args.json:
        _emit({"recording": str(args.out), "frames": truth["frames"], "steps": truth["steps"]})
        return EXIT_OK
    print(f"recorded {len(truth['steps'])} steps in {truth['frames']} frames from {args.cameras} camera(s) "
          f"at {args.fps:g} fps, depth noise {args.noise:g} mm")
    for k, s in enumerate(truth["steps"], 1):
        print(f"  step {k}: {s['manipulated']} moved, frames {s['first_frame']}-{s['last_frame']}")
    print(f"wrote {args.out} (true poses in {args.out}/truth/, for evaluation only)")
    return EXIT_OK


def observed_table(steps) -> str:
    """The observer's findings, one row a step."""
    head = ("step", "frames", "moved", "points", "fit rms", "clean-up", "hand", "grasp", "pose chosen by")
    rows = [head]
    for s in steps:
        rows.append((str(s.index), f"{s.segment.first}-{s.segment.last}", s.manipulated, str(s.points),
                     f"{s.rms:.2f} mm", f"{s.cleanup_mm:.2f} mm",
                     "seen" if s.hand is not None else "-", s.grasp or "-", s.chosen_by))
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines += [f"  step {s.index}: {s.problem}" for s in steps if s.problem]
    return "\n".join(lines)


def observed_note(step) -> str:
    """One line of what the observer found in a step: its frames and what chose its pose."""
    how = step.chosen_by
    if step.followed and how == "motion":
        how += f" (the part followed in {step.followed['seen']} of {step.followed['frames']} frames)"
    return f"{step.manipulated} moved in frames {step.segment.first}-{step.segment.last}; its pose chosen by {how}"


def cmd_observe(args) -> int:
    from ..facade import observe

    _, steps = observe(args.recording, out=args.out, kb=_kb(args), on_progress=progress)
    if args.json:
        _emit({"observed": str(args.out), "steps": [s.to_dict() for s in steps]})
    else:
        print(observed_table(steps))
        print(f"wrote {args.out}/demonstration.yaml, {len(steps) + 1} scenes and observation.json")
    return EXIT_NOT_RECOGNISED if any(s.problem for s in steps) else EXIT_OK


def observe_all(root, demonstrations, kb) -> dict:
    """Each built-in demonstration recorded (3 cameras, 1 mm depth noise),
    observed from its frames and compared with its truth: {name: Evaluation}."""
    import tempfile
    from pathlib import Path

    from ..facade import load_demonstration, observe, record
    from ..observation.evaluation import evaluate

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k, rel in enumerate(demonstrations):
            rec = Path(tmp) / f"rec{k}"
            truth = record(root / rel, rec, cameras=3, noise_mm=1.0, seed=0, kb=kb)
            worlds, steps = observe(rec, kb=kb, on_progress=progress)
            out[rel] = evaluate(truth, worlds, steps, load_demonstration(root / rel, kb=kb), kb, kb.gripper())
    return out


def observed_summary(evaluations) -> str:
    """One row a demonstration: what its observation found, against the truth."""
    head = ("demonstration", "steps found", "frame error", "pose error", "same models", "program equal")
    rows = [head]
    for rel, e in evaluations.items():
        rows.append((rel, f"{e.found}/{e.steps}", str(e.frame_error), f"{e.pose_mm:.2f} mm {e.pose_deg:.2f} deg",
                     f"{e.same_models}/{e.steps}", f"{e.program}/{e.steps}"))
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows)
