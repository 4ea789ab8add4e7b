"""Planar two-link arms from URDF files (read with xml.etree; no ROS needed).

The chain must have exactly two revolute (or continuous) joints with parallel axes normal to the
plane of motion (z), and the links must lie in that plane along the +y axis at zero joint angles
(the convention of (3.12)); the link lengths are the distances from the second joint's origin and
from the first joint after it (the tool frame). A joint axis of -z turns the angles clockwise, as
(3.12) measures them in the common frame; +z turns them counter-clockwise, which is the mirrored arm
of (3.1). ``mirrored=None`` takes the mirroring from the axes.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import List, Optional, Sequence

import numpy as np

from . import _core
from .errors import InputError

__all__ = ["arm_from_urdf"]


def _origin(joint: ET.Element) -> np.ndarray:
    o = joint.find("origin")
    xyz = (o.get("xyz") if o is not None else None) or "0 0 0"
    try:
        v = np.array([float(x) for x in xyz.split()], float)
    except ValueError:
        v = np.array([])
    if v.shape != (3,):
        raise InputError(f"joint {joint.get('name')!r}: origin xyz must be three numbers, got {xyz!r}")
    rpy = (o.get("rpy") if o is not None else None) or "0 0 0"
    r = [float(x) for x in rpy.split()]
    if abs(r[0]) > 1e-9 or abs(r[1]) > 1e-9:
        raise InputError(f"joint {joint.get('name')!r}: origin rpy tilts the plane of motion (non-planar chain)")
    return v


def arm_from_urdf(path: Path | str, base_m: Sequence[float] = (0.0, 0.0), mirrored: Optional[bool] = None,
                  elbow: "_core.Elbow" = _core.Elbow.Positive) -> "_core.ArmParams":
    """ArmParams of the planar two-link chain in the URDF at ``path``; InputError names what is wrong."""
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        raise InputError(f"{path}: cannot read URDF: {e}") from None
    if root.tag != "robot":
        raise InputError(f"{path}: not a URDF (root element {root.tag!r}, expected 'robot')")
    joints: List[ET.Element] = root.findall("joint")
    by_parent = {j.find("parent").get("link"): j for j in joints if j.find("parent") is not None}
    children = {j.find("child").get("link") for j in joints if j.find("child") is not None}
    roots = [link.get("name") for link in root.findall("link") if link.get("name") not in children]
    if len(roots) != 1:
        raise InputError(f"{path}: expected one root link, found {len(roots)}")
    chain: List[ET.Element] = []
    link = roots[0]
    while link in by_parent:
        j = by_parent[link]
        chain.append(j)
        link = j.find("child").get("link")
    revolute = [j for j in chain if j.get("type") in ("revolute", "continuous")]
    others = [j for j in chain if j.get("type") not in ("revolute", "continuous", "fixed")]
    if others:
        raise InputError(f"{path}: joint {others[0].get('name')!r} of type {others[0].get('type')!r}: "
                         "only revolute joints make a planar two-link arm")
    if len(revolute) != 2:
        raise InputError(f"{path}: expected 2 revolute joints in the chain, found {len(revolute)}")
    signs = []
    for j in revolute:
        ax = j.find("axis")
        axis = np.array([float(x) for x in ((ax.get("xyz") if ax is not None else None) or "1 0 0").split()])
        if np.linalg.norm(axis[:2]) > 1e-9 * np.linalg.norm(axis):
            raise InputError(f"{path}: joint {j.get('name')!r} axis {axis.tolist()} is not normal to the plane "
                             "(non-planar chain)")
        signs.append(np.sign(axis[2]))
    if signs[0] != signs[1]:
        raise InputError(f"{path}: the two joint axes point opposite ways; (3.12) needs both turning the same way")
    i2 = chain.index(revolute[1])
    after = chain[i2 + 1:]
    if not after:
        raise InputError(f"{path}: no tool frame after joint {revolute[1].get('name')!r} to measure the second link")
    l2_vec, l3_vec = _origin(revolute[1]), _origin(after[0])
    for name, v in (("first", l2_vec), ("second", l3_vec)):
        if abs(v[2]) > 1e-9:
            raise InputError(f"{path}: the {name} link leaves the plane of motion (z offset {v[2]:g} m)")
        if abs(v[0]) > 1e-9 or v[1] <= 0:
            raise InputError(f"{path}: the {name} link must point along +y at zero joint angles (3.12), got "
                             f"{v[:2].tolist()} m")
    l2, l3 = float(np.linalg.norm(l2_vec)), float(np.linalg.norm(l3_vec))
    if not (l2 > 0 and l3 > 0 and math.isfinite(l2 + l3)):
        raise InputError(f"{path}: link lengths must be > 0, got {l2:g} m and {l3:g} m")
    if mirrored is None:
        mirrored = bool(signs[0] > 0)
    return _core.ArmParams(l2, l3, np.asarray(base_m, float), bool(mirrored), elbow)
