"""``apo-kb simulate``: a demonstration's program executed in pybullet, each
step recognised again.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import sys

from .output import _emit, _kb, terminal_write
from .parser import EXIT_NOT_RECOGNISED, EXIT_OK


def _table(results) -> str:
    head = ("step", "part", "relation", "models", "pose error", "peak force", "result")
    rows = [head]
    for r in results:
        models = ", ".join(r.models) if r.models else "-"
        rel = r.relation or "-"
        if r.relation != r.observed_relation:
            rel += f" (observed {r.observed_relation})"
        if r.models != r.observed_models:
            models += f" (observed {', '.join(r.observed_models)})"
        rows.append((r.title, r.manipulated, rel, models,
                     f"{r.position_error_mm:.2f} mm {r.angle_error_deg:.2f} deg",
                     f"{r.peak_force_n:.1f} N", "success" if r.success else "FAILED"))
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
    for r in results:
        lines += [f"  {f}" for f in r.failures]
    return "\n".join(lines)


def _progress(k, n):
    """Steps simulated, on a terminal only."""
    if sys.stderr.isatty():
        terminal_write(f"\rsimulated step {k} of {n}" + ("\n" if k == n else ""))
        sys.stderr.flush()


def cmd_simulate(args) -> int:
    from ..facade import load_cell, simulate
    from ..files.outputs import write_file, write_output_set

    kb = _kb(args)
    cell = load_cell(args.cell)   # a bad cell file fails before anything runs
    recorder = None
    if args.frames or args.gif:
        from ..simulation.frames import FrameRecorder
        recorder = FrameRecorder()

    results = simulate(args.demonstration, kb=kb, cell=cell, on_frame=recorder, on_step=_progress, gui=args.gui)
    written = []
    if recorder is not None and args.frames:
        write_output_set(args.frames, recorder.png_files())
        written.append(f"{len(recorder.frames)} frames to {args.frames}")
    if recorder is not None and args.gif:
        write_file(args.gif, recorder.gif())
        written.append(args.gif)
    if args.json:
        _emit({"steps": [r.to_dict() for r in results], "success": all(r.success for r in results)})
    else:
        print(_table(results))
        if written:
            print(f"wrote {', '.join(written)}")
    return EXIT_OK if all(r.success for r in results) else EXIT_NOT_RECOGNISED
