"""What a robot must be told about the tool on its flange: the tool frame
(where the controller acts) and the load (what it carries), both read from
the URDF the controller's chain comes from.

A robot's own model ends at its flange; the wrist sensor and the tool
beyond it are the user's. libfranka's ``setEE`` and ``setLoad``, a UR's
``set_tcp`` / ``set_payload``, a Kinova's tool configuration all take the
same two things, in the flange frame.

Example::

    from asmc.robots import tool
    from asmc.sim import arms

    panda = arms.load("panda")
    t = tool.from_urdf(panda.urdf, panda.base, "panda_link8", panda.tip)
    assert abs(t.flange_to_tool[2, 3] - 0.0316) < 1e-9   # sensor + tool, along the flange's z
    assert abs(t.mass - 0.1133) < 1e-9                   # the sensor's and the tool's masses
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import asmc


class ToolError(ValueError):
    """The URDF has no fixed path from the flange to the tool; the message names the links."""


@dataclass(frozen=True)
class Tool:
    """A tool on a flange (SI units, flange frame F)."""

    #: The tool frame in the flange frame, 4 × 4 homogeneous.
    flange_to_tool: np.ndarray
    #: The load beyond the flange: mass (kg), centre of mass in F (m) and
    #: inertia about the centre of mass in F's axes (kg·m², 3 × 3).
    mass: float
    com: np.ndarray
    inertia: np.ndarray


def from_urdf(urdf: str | Path, base: str, flange: str, tip: str) -> Tool:
    """The tool from `flange` to `tip` in `urdf` (its chain from `base`):
    the frame from the chains' poses, the load summed over the links past
    `flange` up to `tip`, which must hang from it by fixed joints."""
    mass, com, inertia = _load(ET.parse(urdf).getroot(), flange, tip)  # (checks the joints are fixed)
    full = asmc.Chain.from_urdf(str(urdf), base, tip)
    to_flange = asmc.Chain.from_urdf(str(urdf), base, flange)
    q = np.zeros(full.dof)
    flange_to_tool = np.linalg.inv(_homogeneous(*to_flange.pose(q))) @ _homogeneous(*full.pose(q))
    return Tool(flange_to_tool, mass, com, inertia)


def _homogeneous(p: np.ndarray, r: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = r, p
    return t


def _rpy(rpy: np.ndarray) -> np.ndarray:
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _origin(element: ET.Element | None) -> np.ndarray:
    t = np.eye(4)
    if element is not None:
        t[:3, :3] = _rpy(np.array(element.get("rpy", "0 0 0").split(), dtype=float))
        t[:3, 3] = np.array(element.get("xyz", "0 0 0").split(), dtype=float)
    return t


def _attr(element: ET.Element, child: str, name: str, default: str | None = None) -> str:
    """`name` of `element`'s first `child`; a missing one is a ToolError."""
    found = element.find(child)
    value = found.get(name, default) if found is not None else default
    if value is None:
        raise ToolError(f"URDF: <{element.tag} name={element.get('name')!r}> has no <{child} {name}=…>")
    return value


def _load(robot: ET.Element, flange: str, tip: str) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and inertia (about it) of the links after
    `flange` up to `tip`, in the flange frame (parallel-axis theorem)."""
    joints = {_attr(j, "child", "link"): j for j in robot.iter("joint")}
    links = {link.get("name"): link for link in robot.iter("link")}
    path, link = [], tip
    while link != flange:  # tip back to the flange
        if link not in joints:
            raise ToolError(f"{tip} does not hang from {flange}")
        if joints[link].get("type") != "fixed":
            raise ToolError(f"{tip} does not hang from {flange} by fixed joints: {joints[link].get('name')} moves")
        path.append(link)
        link = _attr(joints[link], "parent", "link")
    frame, parts = np.eye(4), []
    for link in reversed(path):
        frame = frame @ _origin(joints[link].find("origin"))
        inertial = links[link].find("inertial")
        if inertial is None:
            continue
        at = frame @ _origin(inertial.find("origin"))
        g = {k: float(_attr(inertial, "inertia", k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        tensor = np.array(
            [[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]], [g["ixz"], g["iyz"], g["izz"]]]
        )
        m = float(_attr(inertial, "mass", "value"))
        parts.append((m, at[:3, 3], at[:3, :3] @ tensor @ at[:3, :3].T))
    mass = sum(m for m, _, _ in parts)
    if mass == 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = sum(i + m * (np.dot(c - com, c - com) * np.eye(3) - np.outer(c - com, c - com)) for m, c, i in parts)
    return mass, np.asarray(com), np.asarray(inertia)
