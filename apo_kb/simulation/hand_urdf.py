"""The robot's URDF with its hand's collision geometry taken from the gripper
file, so that the simulated gripper is the one grasp choice and path checks
planned with (``grippers/*.yaml``): two finger boxes and a palm box, the tool
centre point at the gripper's ``tcp_offset``. The visual meshes stay, so frames
still show the robot's own hand.

pybullet_data's Panda has coarse finger hulls whose tips end 12.8 mm short of
its grasp target and whose inner faces are 60 mm apart when fully open, not the
hand's 80 mm: a grasp planned for the real hand would miss in the simulation.

Imports inside functions: scipy, manifold3d, pybullet and the simulation are heavy,
and a knowledge query must not pay for them.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET

import numpy as np

from ..errors import InputError

__all__ = ["robot_urdf", "pad_lever_m"]

#: A finger pad: spheres of this radius at this pitch, their tips this far
#: ahead of the finger's box (mm).
PAD_SPHERE_MM = 1.5
PAD_PITCH_MM = 4.0
PAD_RECESS_MM = 0.3
#: A built hand's finger links as pybullet_data's Panda's: their mass (kg) and
#: a friction anchor on their contacts, which keeps a held part from creeping
#: (their soft contact is removed, as the Panda's, below). With a box's mass
#: (0.02 kg) and no anchor, parts wobbled and crept degrees in the xArm's
#: fingers on their way across, and a dowel, pegs, a gear and the 000
#: assembly's head-1 missed their places; the Panda's fingers held them still.
FINGER_MASS_KG = 0.1


def _n(v, digits: int = 7) -> str:
    """A number as pybullet's URDF reader takes it: fixed point (it reads 1e-17 as an error)."""
    text = f"{float(v):.{digits}f}".rstrip("0").rstrip(".")
    return "0" if text in ("", "-0") else text


def _v(values) -> str:
    return " ".join(_n(v) for v in values)


def _box(parent, size_m, xyz_m):
    col = ET.SubElement(parent, "collision")
    ET.SubElement(col, "origin", rpy="0 0 0", xyz=_v(xyz_m))
    geo = ET.SubElement(col, "geometry")
    ET.SubElement(geo, "box", size=_v(size_m))


def _sphere(parent, radius_m, xyz_m):
    col = ET.SubElement(parent, "collision")
    ET.SubElement(col, "origin", rpy="0 0 0", xyz=_v(xyz_m))
    geo = ET.SubElement(col, "geometry")
    ET.SubElement(geo, "sphere", radius=_n(radius_m))


def _finger(link, side, length, t, w, z_mid):
    """A finger: its box, recessed by ``PAD_RECESS_MM`` behind a pad of small
    spheres whose tips are the finger's inner face. pybullet's box-on-hull
    contact keeps one or two points a finger, where it likes: two pads 14 mm
    apart squeezed a block with a couple that turned it in the grasp; the
    spheres' points spread the squeeze over the pad like a pressure."""
    recess, r = PAD_RECESS_MM * 1e-3, PAD_SPHERE_MM * 1e-3
    _box(link, (w, t - recess, length), (0.0, side * (t + recess) / 2.0, z_mid))
    across = max(2, int(round(w / (PAD_PITCH_MM * 1e-3))))
    along = max(2, int(round(length / (PAD_PITCH_MM * 1e-3))))
    for i in range(across):
        x = (i + 0.5) / across * (w - 2 * r) - (w - 2 * r) / 2.0
        for k in range(along):
            z = z_mid - length / 2.0 + r + k / (along - 1) * (length - 2 * r)
            _sphere(link, r, (x, side * r, z))


def _link(root, name, mass_kg, size_m, xyz_m=(0.0, 0.0, 0.0)):
    """A link with a box's inertia and look (its collision shapes come later)."""
    link = ET.SubElement(root, "link", name=name)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", rpy="0 0 0", xyz=_v(xyz_m))
    ET.SubElement(inertial, "mass", value=_n(mass_kg))
    a, b, c = size_m
    ET.SubElement(inertial, "inertia", ixx=_n(mass_kg * (b * b + c * c) / 12, 12), ixy="0", ixz="0",
                  iyy=_n(mass_kg * (a * a + c * c) / 12, 12), iyz="0", izz=_n(mass_kg * (a * a + b * b) / 12, 12))
    if all(v > 0 for v in size_m):
        visual = ET.SubElement(link, "visual")
        ET.SubElement(visual, "origin", rpy="0 0 0", xyz=_v(xyz_m))
        ET.SubElement(ET.SubElement(visual, "geometry"), "box", size=_v(size_m))
    return link


def _joint(root, name, kind, parent, child, xyz_m=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), axis=None, upper=0.0):
    j = ET.SubElement(root, "joint", name=name, type=kind)
    ET.SubElement(j, "parent", link=parent)
    ET.SubElement(j, "child", link=child)
    ET.SubElement(j, "origin", rpy=_v(rpy), xyz=_v(xyz_m))
    if axis is not None:
        ET.SubElement(j, "axis", xyz=_v(axis))
        ET.SubElement(j, "limit", effort="100", lower="0", upper=_n(upper), velocity="0.2")
    return j


def _build_hand(root, cell, gripper) -> None:
    """A parallel hand on the cell's mount link, in the Panda's hand's layout
    (its z toward the fingertips, the fingers sliding along its y), of the
    gripper file's palm and fingers: a palm link, two prismatic fingers that
    open to the cell's ``finger_max`` each, the TCP link (placed by the caller)."""
    from ..geometry.poses import rpy_deg_from_matrix
    links = {link.get("name") for link in root.iter("link")}
    if cell.hand_mount not in links:
        raise InputError(f"{cell.where or 'cell'}: expected robot.hand.mount to be a link of {cell.robot}; "
                         f"found {cell.hand_mount!r}, and its links are {', '.join(sorted(links))}")
    taken = sorted(links & {*cell.hand_links, "apo_tcp"})
    if taken:
        raise InputError(f"{cell.where or 'cell'}: expected {cell.robot} to have no link named {taken[0]} "
                         f"(robot.hand.mount builds one)")
    mm = 1e-3
    pose = cell.hand_in_mount_mm if cell.hand_in_mount_mm is not None else np.eye(4)
    px, py, _ = (v * mm for v in gripper.palm)
    length, t, w = (v * mm for v in (gripper.finger_length, gripper.finger_thickness, gripper.finger_width))
    base = (gripper.tcp_offset + gripper.tip_depth) * mm - length     # where the fingers start
    hand, left, right = cell.hand_links
    # the palm's look reaches down to the flange; its collision box is the gripper file's (below)
    _link(root, hand, 0.5, (py, px, base), (0.0, 0.0, base / 2.0))
    _joint(root, "apo_hand_mount", "fixed", cell.hand_mount, hand, pose[:3, 3] * mm,
           np.radians(rpy_deg_from_matrix(pose[:3, :3])))
    for name, joint, side in ((left, cell.finger_joint_names[0], 1.0), (right, cell.finger_joint_names[1], -1.0)):
        finger = _link(root, name, FINGER_MASS_KG, (w, t, length), (0.0, side * t / 2, length / 2))
        ET.SubElement(ET.SubElement(finger, "contact"), "friction_anchor")
        _joint(root, joint, "prismatic", hand, name, (0.0, 0.0, base), axis=(0.0, side, 0.0), upper=cell.finger_max)
    _link(root, "apo_tcp", 0.0, (0.0, 0.0, 0.0))
    _joint(root, cell.tcp_joint, "fixed", hand, "apo_tcp")


def pad_lever_m(gripper) -> float:
    """The torsional friction lever (m) of a finger pad, pybullet's spinning
    friction: a square pad's pressure turns about its centre with a mean lever
    of a third of its width."""
    return gripper.finger_width / 3.0 / 1000.0


def _urdf_path(cell, data_path: str) -> str:
    """The cell's URDF, below the cell file's folder, pybullet_data or a folder
    of ``APO_KB_ROOTS`` (a cell file may come from anyone: what it names
    elsewhere is not read, and the message is the same as for no file)."""
    from pathlib import Path

    from ..files.scene_files import mesh_roots

    home = Path(cell.where).parent if cell.where else Path.cwd()
    roots = mesh_roots(home) + [Path(data_path).resolve()]
    places = [Path(cell.robot)] if os.path.isabs(cell.robot) else [home / cell.robot, Path(data_path) / cell.robot]
    for src in places:
        real = src.resolve()
        if any(real.is_relative_to(r) for r in roots) and real.is_file():
            return str(src)
    raise InputError(f"{cell.where or 'cell'}: expected the robot's URDF {cell.robot} below the cell file's "
                     "folder, in pybullet_data or in a folder of APO_KB_ROOTS; found none that can be used")


def _parsed_urdf(src: str, cell):
    """The URDF's XML root, read as a file of limited size and refused when it
    declares entities (an XML bomb: a URDF has no use for a DOCTYPE)."""
    from ..files.reading import read_bytes

    raw = read_bytes(src, "URDF file")
    where = cell.where or "cell"
    if b"<!DOCTYPE" in raw or b"<!ENTITY" in raw:
        raise InputError(f"{where}: expected a URDF without a DOCTYPE or entities; found one in {src}")
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        raise InputError(f"{where}: expected the robot's URDF {src} to be XML; found {exc}") from None
    if root.tag != "robot":
        raise InputError(f"{where}: expected a URDF (a <robot> element) in {src}; found <{root.tag}>")
    return root


def robot_urdf(cell, gripper, data_path: str, workdir: str) -> str:
    """Path of the cell's URDF rewritten with ``gripper``'s hand (see the
    module docstring); the cell's URDF unchanged when it names no hand links."""
    src = _urdf_path(cell, data_path)
    root = _parsed_urdf(src, cell)
    if not cell.hand_links:
        return src
    if cell.hand_mount:
        _build_hand(root, cell, gripper)
    tree = ET.ElementTree(root)
    base = os.path.dirname(src)
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name.startswith("package://"):
            name = name[len("package://"):]
        if not os.path.isabs(name):
            mesh.set("filename", os.path.join(base, name))
    links = {link.get("name"): link for link in root.iter("link")}
    joints = {j.get("name"): j for j in root.iter("joint")}
    hand, left, right = cell.hand_links
    missing = [n for n in (hand, left, right) if n not in links]
    if missing or cell.tcp_joint not in joints:
        raise InputError(f"{cell.where or 'cell'}: expected links {', '.join(cell.hand_links)} and joint "
                         f"{cell.tcp_joint} in {cell.robot}; found no {', '.join(missing or [cell.tcp_joint])}")
    for name in (hand, left, right):
        for col in links[name].findall("collision"):
            links[name].remove(col)
        # The Panda's fingers are soft contacts (stiffness 30000 N/m): under a
        # 35 N squeeze they sink 1.2 mm and let the part creep out of the grasp.
        for contact in links[name].findall("contact"):
            for soft in contact.findall("stiffness") + contact.findall("damping"):
                contact.remove(soft)
    mm = 1e-3
    tcp = gripper.tcp_offset * mm
    length, t, w, d = (v * mm for v in (gripper.finger_length, gripper.finger_thickness,
                                        gripper.finger_width, gripper.tip_depth))
    px, py, pz = (v * mm for v in gripper.palm)
    # The finger joints sit at the hand's z = finger_base (0.0584 m on the Panda).
    finger_base = float(joints[cell.finger_joint_names[0]].find("origin").get("xyz").split()[2])
    z_mid = tcp + d - length / 2.0 - finger_base
    _finger(links[left], 1.0, length, t, w, z_mid)
    _finger(links[right], -1.0, length, t, w, z_mid)
    # The TCP's x (closing) is the hand's y, its y the hand's -x.
    _box(links[hand], (py, px, pz), (0.0, 0.0, tcp + d - length - pz / 2.0))
    joints[cell.tcp_joint].find("origin").set("xyz", _v((0.0, 0.0, tcp)))
    out = os.path.join(workdir, "robot.urdf")
    # one element a line: pybullet's reader failed on the built hand's
    # elements written on one line of 40,000 characters
    ET.indent(tree)
    tree.write(out)
    return out
