#!/usr/bin/env python3
"""Writes the URDF of each arm described by a DH table in
``python/asmc/data/arms/*.toml`` (Panda, UR5e, Gen3): joints placed from the
manufacturer's DH table, the published limits and masses, simple primitive
shapes of our own (no meshes), and the same wrist sensor and tool as
``sawyer.urdf`` on the flange. The Sawyer's URDF is written by hand.

    python3 urdf/generate.py           # write urdf/<arm>.urdf
    python3 urdf/generate.py --check   # exit 1 if a committed file is stale

The tests check the written files against this script, and their
kinematics against an independent DH product and against MuJoCo.
"""

from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
ARMS = ROOT / "python" / "asmc" / "data" / "arms"
OUT = ROOT / "urdf"

#: Joint damping (N m s/rad) and dry friction (N m) of the big and the wrist
#: joints: the Sawyer model's values (the MuJoCo Menagerie's).
DAMPING = 0.1
FRICTION = (0.3, 0.1)


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def trans(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def offsets(arm: dict) -> tuple[list[np.ndarray], np.ndarray]:
    """The fixed transforms of the URDF: joint i's origin in the frame of
    the link before it (the base link for joint 1), and the flange's in the
    last link. The DH row's joint-angle offset goes into the origin, so a
    URDF joint at q is the DH joint at q + offset."""
    k = arm["kinematics"]
    rows = k["dh"]
    base = np.eye(4)
    if "base_dh" in k:
        a, d, alpha, theta = k["base_dh"]
        base = rot_z(theta) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha)
    origins = []
    if k["convention"] == "modified":  # Rx(α) Tx(a) Tz(d) Rz(θ) before each joint
        for i, (a, d, alpha, theta) in enumerate(rows):
            t = rot_x(alpha) @ trans(a, 0, 0) @ trans(0, 0, d) @ rot_z(theta)
            origins.append(base @ t if i == 0 else t)
        a, d, alpha, theta = k["flange_dh"]
        flange = rot_x(alpha) @ trans(a, 0, 0) @ trans(0, 0, d) @ rot_z(theta)
    else:  # classic: Rz(θ) Tz(d) Tx(a) Rx(α) after each joint's rotation
        after = [trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha) for a, d, alpha, _ in rows]
        for i, row in enumerate(rows):
            before = base if i == 0 else after[i - 1]
            origins.append(before @ rot_z(row[3]))
        flange = after[-1]
    return origins, flange


def rpy(r: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy of a rotation: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    if abs(math.cos(pitch)) > 1e-9:
        return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])
    return math.atan2(-r[1, 2], r[1, 1]), pitch, 0.0


def num(v: float) -> str:
    v = 0.0 if abs(v) < 1e-12 else v
    return f"{v:.12g}"


def origin(t: np.ndarray) -> str:
    xyz = " ".join(num(v) for v in t[:3, 3])
    return f'<origin xyz="{xyz}" rpy="{" ".join(num(v) for v in rpy(t[:3, :3]))}"/>'


def along(p: np.ndarray) -> np.ndarray:
    """A frame at the middle of the segment 0 → p with its z along it."""
    length = float(np.linalg.norm(p))
    z = p / length
    x = np.cross([0.0, 1.0, 0.0], z) if abs(z[1]) < 0.9 else np.cross([1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    t = np.eye(4)
    t[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    t[:3, 3] = p / 2
    return t


def shapes(segment: np.ndarray, radius: float, material: str) -> str:
    """Visual and collision shapes of a link: a cylinder along its segment
    (if it has one) and a housing on its joint axis."""
    parts = [(np.eye(4), f'<cylinder radius="{num(radius)}" length="{num(2 * radius)}"/>')]
    if np.linalg.norm(segment) > 0.02:
        geom = f'<cylinder radius="{num(0.8 * radius)}" length="{num(float(np.linalg.norm(segment)))}"/>'
        parts.append((along(segment), geom))
    out = []
    for t, geom in parts:
        for tag in ("visual", "collision"):
            mat = f'\n      <material name="{material}"/>' if tag == "visual" else ""
            out.append(f"    <{tag}>\n      {origin(t)}\n      <geometry>{geom}</geometry>{mat}\n    </{tag}>")
    return "\n".join(out)


def inertial(mass: float, com: np.ndarray, length: float, radius: float) -> str:
    """A solid cylinder's inertia (about its transverse axes, on all three:
    the approximation the arm files state)."""
    i = mass * (3 * radius**2 + max(length, 0.05) ** 2) / 12
    xyz = " ".join(num(v) for v in com)
    return (
        f'    <inertial>\n      <origin xyz="{xyz}" rpy="0 0 0"/>\n      <mass value="{num(mass)}"/>\n'
        f'      <inertia ixx="{num(i)}" ixy="0" ixz="0" iyy="{num(i)}" iyz="0" izz="{num(i)}"/>\n    </inertial>'
    )


def tool(flange: str) -> str:
    """The wrist sensor, the tool and the tool tip as ``sawyer.urdf`` defines
    them (its text from the sensor's comment to the end), mounted on
    `flange`: one definition for every arm."""
    text = (OUT / "sawyer.urdf").read_text()
    start = text.index("  <!-- wrist force/torque sensor")
    part = text[start:]
    mount = '<parent link="right_hand"/>'
    if part.count(mount) != 1:
        raise ValueError("sawyer.urdf: expected the sensor mounted on right_hand once")
    return "\n" + part.replace(mount, f'<parent link="{flange}"/>')


def urdf(name: str, arm: dict) -> str:
    k, lim, inert = arm["kinematics"], arm["limits"], arm["inertia"]
    origins, flange = offsets(arm)
    n = len(origins)
    links, joints = k["links"], arm["joints"]
    continuous = lim.get("continuous", [False] * n)
    radius = float(inert["radius"])
    sources = "\n".join(f"    - {s}" for s in arm["sources"])
    out = [
        '<?xml version="1.0"?>',
        "<!--",
        f"  {arm['title']} with the wrist force/torque sensor and the 43 x 43 x 10 mm",
        "  contact tool of the asmc paper (as on sawyer.urdf).",
        "",
        f"  Written by urdf/generate.py from python/asmc/data/arms/{name}.toml; edit that",
        "  file, not this one. Joint origins from the manufacturer's DH table, limits",
        "  and masses as published, sources:",
        sources,
        "  Centres of mass where not published and all inertias are approximations",
        "  (solid cylinders); shapes are simple primitives of our own (no meshes).",
        "",
        f"  Frames added below the flange `{k['flange']}` (z out of it): ft_sensor +21.6 mm,",
        "  tool, tool_tip +10 mm along z: the centre of the tool's contact face, z out",
        "  of the tool (into the surface when pressing).",
        "-->",
        f'<robot name="{name}">',
        "  <mujoco>",
        '    <compiler fusestatic="false" discardvisual="false" balanceinertia="true"/>',
        "  </mujoco>",
        "",
        '  <material name="arm"><color rgba="0.85 0.85 0.85 1"/></material>',
        '  <material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>',
        '  <material name="sensor"><color rgba="0.7 0.7 0.7 1"/></material>',
        '  <material name="tool"><color rgba="0.2 0.4 0.8 1"/></material>',
        "",
    ]
    first = origins[0][:3, 3]
    base_com = first / 2
    out += [
        f'  <link name="{links[0]}">',
        inertial(float(inert["base_mass"]), base_com, float(np.linalg.norm(first)), radius),
        shapes(first, radius, "dark"),
        "  </link>",
        "",
    ]
    for i in range(n):
        nxt = origins[i + 1] if i + 1 < n else flange
        segment = nxt[:3, 3]
        if "com" in inert:  # published, in DH frame i = this link's frame times its fixed row
            fixed = nxt if k["convention"] == "classic" else np.eye(4)
            com = (fixed @ np.array([*inert["com"][i], 1.0]))[:3]
        else:
            com = segment / 2
        kind = "continuous" if continuous[i] else "revolute"
        bounds = "" if continuous[i] else f'lower="{num(lim["lower"][i])}" upper="{num(lim["upper"][i])}" '
        friction = FRICTION[0] if lim["effort"][i] >= max(lim["effort"]) / 2 else FRICTION[1]
        out += [
            f'  <joint name="{joints[i]}" type="{kind}">',
            f'    <parent link="{links[i]}"/>',
            f'    <child link="{links[i + 1]}"/>',
            f"    {origin(origins[i])}",
            '    <axis xyz="0 0 1"/>',
            f'    <limit {bounds}effort="{num(lim["effort"][i])}" velocity="{num(lim["velocity"][i])}"/>',
            f'    <dynamics damping="{num(DAMPING)}" friction="{num(friction)}"/>',
            "  </joint>",
            f'  <link name="{links[i + 1]}">',
            inertial(float(inert["mass"][i]), com, float(np.linalg.norm(segment)), radius),
            shapes(segment, radius, "arm" if i % 2 == 0 else "dark"),
            "  </link>",
            "",
        ]
    out += [
        "  <!-- the flange: z out of it -->",
        f'  <joint name="{k["flange"]}_joint" type="fixed">',
        f'    <parent link="{links[n]}"/>',
        f'    <child link="{k["flange"]}"/>',
        f"    {origin(flange)}",
        "  </joint>",
        f'  <link name="{k["flange"]}"/>',
    ]
    return "\n".join(out) + "\n" + tool(k["flange"])


def arms() -> dict[str, dict]:
    """The arm files that carry a DH table, by name."""
    out = {}
    for path in sorted(ARMS.glob("*.toml")):
        arm = tomllib.loads(path.read_text())
        if "kinematics" in arm:
            out[path.stem] = arm
    return out


def main(argv: list[str]) -> int:
    stale = []
    for name, arm in arms().items():
        text = urdf(name, arm)
        path = OUT / arm["urdf"]
        if "--check" in argv:
            if not path.is_file() or path.read_text() != text:
                stale.append(path.name)
        else:
            path.write_text(text)
            print(f"wrote {path.relative_to(ROOT)}")
    if stale:
        print(f"stale (run python3 urdf/generate.py): {', '.join(stale)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
