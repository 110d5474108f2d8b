"""``apo-kb locate``: a known part located in one real depth image.

Imports inside functions: numpy and the observation are heavy, and a knowledge
query must not pay for them.
"""

from __future__ import annotations

import re

from ..errors import InputError
from .output import _emit
from .parser import EXIT_NOT_RECOGNISED, EXIT_OK

__all__ = ["cmd_locate", "parse_box", "location_text"]


def parse_box(text: str | None):
    """``X,Y,W,H`` as four whole numbers of pixels, or None."""
    if text is None:
        return None
    m = re.fullmatch(r"\s*(\d{1,5})\s*,\s*(\d{1,5})\s*,\s*(\d{1,5})\s*,\s*(\d{1,5})\s*", text)
    if not m:
        raise InputError(f"expected --box as X,Y,W,H (four whole numbers of pixels, like 218,180,93,133); "
                         f"found {text!r}")
    return tuple(int(g) for g in m.groups())


def _pose_lines(t) -> list[str]:
    from ..geometry.poses import rotation_angle_deg

    rows = [f"    [{' '.join(f'{x:+.5f}' for x in row)}]" for row in t[:3, :3]]
    return ([f"  t  {' '.join(f'{x:.1f}' for x in t[:3, 3])} mm"] + ["  R" + rows[0][3:]] + rows[1:]
            + [f"  (a turn of {rotation_angle_deg(t[:3, :3]):.1f} deg from the camera's axes)"])


def _fit_line(f, inlier) -> str:
    rms = f"rms {f.rms:.2f} mm" if f.rms == f.rms and f.rms != float("inf") else "no rms"
    return (f"{100 * f.inliers:.0f}% of the points within {inlier:.2f} mm ({rms}), "
            f"{100 * f.conflicts:.0f}% of its facing surface in front of what the camera saw")


def location_text(loc, what: str) -> str:
    """The location as a person reads it: the pose, its fit, the alternatives."""
    d = loc.to_dict()
    head = (f"located {what} ({loc.points} points with depth)" if loc.found else
            f"not located {what}: the best pose explains only {100 * loc.fit.inliers:.0f}% of the {loc.points} "
            f"points with depth (at least {100 * loc.min_inliers:.0f}% needed); it is below")
    lines = [head, "pose, model to camera (BOP cam_R_m2c, cam_t_m2c):", *_pose_lines(loc.model2camera)]
    if loc.model2world is not None:
        lines += ["pose, model to world:", *_pose_lines(loc.model2world)]
    lines.append("fit: " + _fit_line(loc.fit, loc.inlier_mm))
    if loc.alternatives:
        shown = min(3, len(loc.alternatives))
        lines.append(f"other poses that were refined: {len(loc.alternatives)}, the best {shown} (all in --json):")
        for a, ad in list(zip(loc.alternatives, d["alternatives"]))[:shown]:
            lines.append(f"  {ad['from_best_mm']:.1f} mm and {ad['from_best_deg']:.1f} deg from the best: "
                         + _fit_line(a, loc.inlier_mm))
    if loc.symmetric:
        lines.append(f"the part's symmetry makes {len(loc.symmetric)} other pose(s) equal to the best "
                     "(in --json)")
    return "\n".join(lines)


def cmd_locate(args) -> int:
    from pathlib import Path

    from ..locating import locate

    loc = locate(args.depth, args.camera, args.model, box=parse_box(args.box), mask=args.mask, image=args.image,
                 inlier_mm=args.inlier, seed=args.seed)
    if args.json:
        _emit({"depth": str(args.depth), "model": str(args.model), **loc.to_dict()})
    else:
        print(location_text(loc, f"{Path(args.model).name} in {Path(args.depth).name}"))
    return EXIT_OK if loc.found else EXIT_NOT_RECOGNISED
