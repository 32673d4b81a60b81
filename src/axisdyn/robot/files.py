"""Robot files: URDF (serial chains) and axisdyn's TOML. Errors name the joint or link and the field."""

from __future__ import annotations

import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import Field, ValidationError

from axisdyn.config.loader import ConfigError, _format_validation
from axisdyn.config.schema import Acceleration, Angle, Inertia, Length, Mass, Section
from axisdyn.errors import ParameterError
from axisdyn.robot.model import STANDARD_GRAVITY, Joint, Link, SerialRobot
from axisdyn.robot.spatial import dh_transform, rpy_matrix, transform

FloatArray = np.ndarray


# -- inertial bookkeeping -------------------------------------------------------------------------
def _inertia_tensor(ixx: float, ixy: float, ixz: float, iyy: float, iyz: float, izz: float) -> FloatArray:
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def combine_inertials(parts: list[tuple[float, FloatArray, FloatArray]]) -> tuple[float, FloatArray, FloatArray]:
    """Mass, centre of mass and inertia at it of rigidly joined parts (each: m, com, I at com, one frame).

    >>> point = np.zeros((3, 3))
    >>> m, c, i = combine_inertials([(1.0, np.array([1.0, 0, 0]), point), (1.0, np.array([-1.0, 0, 0]), point)])
    >>> m, c.tolist(), np.diag(i).tolist()
    (2.0, [0.0, 0.0, 0.0], [0.0, 2.0, 2.0])
    """
    mass = sum(p[0] for p in parts)
    if mass == 0:
        return 0.0, np.zeros(3), sum((p[2] for p in parts), np.zeros((3, 3)))
    com = np.sum([p[0] * p[1] for p in parts], axis=0) / mass
    inertia = np.zeros((3, 3))
    for m, c, i in parts:
        d = c - com
        inertia += i + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def _moved(m: float, com: FloatArray, inertia: FloatArray, t: FloatArray) -> tuple[float, FloatArray, FloatArray]:
    """An inertial expressed in the frame in which ``t`` places its own frame."""
    r = t[:3, :3]
    return m, r @ com + t[:3, 3], r @ inertia @ r.T


def _link(name: str, m: float, com: FloatArray, inertia: FloatArray) -> Link:
    sym = 0.5 * (inertia + inertia.T)
    c = (float(com[0]), float(com[1]), float(com[2]))
    rows = tuple((float(r[0]), float(r[1]), float(r[2])) for r in sym)
    return Link(name, float(m), c, rows)


# -- URDF -------------------------------------------------------------------------------------------
def _floats(text: str | None, n: int, where: str, default: tuple[float, ...]) -> FloatArray:
    if text is None:
        return np.array(default, dtype=float)
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        raise ConfigError([f"{where}: expected {n} numbers, got {text!r}"]) from None
    if len(values) != n:
        raise ConfigError([f"{where}: expected {n} numbers, got {text!r}"])
    return np.array(values)


def _origin(el: ET.Element | None, where: str) -> FloatArray:
    if el is None:
        return np.eye(4)
    xyz = _floats(el.get("xyz"), 3, f"{where} origin xyz", (0.0, 0.0, 0.0))
    rpy = _floats(el.get("rpy"), 3, f"{where} origin rpy", (0.0, 0.0, 0.0))
    return transform(rpy_matrix(rpy), xyz)


def _urdf_inertial(link: ET.Element) -> tuple[float, FloatArray, FloatArray]:
    name = link.get("name", "?")
    inertial = link.find("inertial")
    if inertial is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    mass_el = inertial.find("mass")
    where = f"link '{name}' inertial"
    try:
        mass = float(mass_el.get("value", "0")) if mass_el is not None else 0.0
    except ValueError:
        raise ConfigError([f"{where} mass: not a number"]) from None
    if not mass >= 0:
        raise ConfigError([f"{where} mass: must be >= 0 kg, got {mass:g}"])
    t = _origin(inertial.find("origin"), where)
    i_el = inertial.find("inertia")
    values = {k: 0.0 for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    if i_el is not None:
        for k in values:
            try:
                values[k] = float(i_el.get(k, "0"))
            except ValueError:
                raise ConfigError([f"{where} inertia {k}: not a number"]) from None
    inertia = _inertia_tensor(**values)
    return _moved(mass, np.zeros(3), inertia, t)


def parse_urdf(text: str, source: str = "<urdf>") -> SerialRobot:
    """A serial robot from URDF text; fixed joints are merged into their parent link."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise ConfigError([f"{source}: invalid XML: {exc}"]) from None
    if root.tag != "robot":
        raise ConfigError([f"{source}: the root element must be <robot>, got <{root.tag}>"])
    links = {el.get("name", ""): el for el in root.findall("link")}
    joints = root.findall("joint")
    children: dict[str, ET.Element] = {}
    by_parent: dict[str, list[ET.Element]] = {}
    for j in joints:
        jname = j.get("name", "?")
        jtype = j.get("type", "")
        if jtype not in ("revolute", "continuous", "prismatic", "fixed"):
            raise ConfigError(
                [f"joint '{jname}': type '{jtype}' is not supported (revolute, continuous, prismatic, fixed)"]
            )
        if j.find("mimic") is not None:
            raise ConfigError([f"joint '{jname}': mimic joints are not supported"])
        parent_el, child_el = j.find("parent"), j.find("child")
        if parent_el is None or child_el is None:
            raise ConfigError([f"joint '{jname}': needs <parent link=…> and <child link=…>"])
        parent, child = parent_el.get("link", ""), child_el.get("link", "")
        for role, ln in (("parent", parent), ("child", child)):
            if ln not in links:
                raise ConfigError([f"joint '{jname}': {role} link '{ln}' is not defined"])
        if child in children:
            raise ConfigError(
                [
                    f"joint '{jname}': link '{child}' already has parent joint "
                    f"'{children[child].get('name')}' (closed loops are not supported)"
                ]
            )
        children[child] = j
        by_parent.setdefault(parent, []).append(j)
    for parent, js in by_parent.items():
        if len(js) > 1:
            raise ConfigError(
                [
                    f"link '{parent}': has {len(js)} child joints "
                    f"({', '.join(j.get('name', '?') for j in js)}); only serial chains are supported"
                ]
            )
    roots = [ln for ln in links if ln not in children]
    if len(roots) != 1:
        raise ConfigError([f"{source}: expected one root link, found {len(roots)} ({', '.join(roots)})"])

    moving: list[dict[str, Any]] = []
    # inertial parts of the current body, in its frame; base parts are dropped (the base does not move)
    current_parts: list[tuple[float, FloatArray, FloatArray]] = []
    acc = np.eye(4)  # current link frame relative to the current body's frame
    link_name = roots[0]
    while True:
        current_parts.append(_moved(*_urdf_inertial(links[link_name]), acc))
        js = by_parent.get(link_name, [])
        if not js:
            break
        j = js[0]
        jname = j.get("name", "?")
        origin = acc @ _origin(j.find("origin"), f"joint '{jname}'")
        child = j.find("child").get("link", "")  # type: ignore[union-attr]
        if j.get("type") == "fixed":
            acc = origin
        else:
            if moving:
                moving[-1]["parts"] = current_parts
            axis_el = j.find("axis")
            axis = _floats(
                axis_el.get("xyz") if axis_el is not None else None, 3, f"joint '{jname}' axis", (1.0, 0.0, 0.0)
            )
            limit = j.find("limit")
            lower = upper = None
            if limit is not None and j.get("type") != "continuous":
                lo, hi = limit.get("lower"), limit.get("upper")
                lower = float(lo) if lo is not None else None
                upper = float(hi) if hi is not None else None
            moving.append(
                {
                    "name": jname,
                    "type": "prismatic" if j.get("type") == "prismatic" else "revolute",
                    "origin": origin,
                    "axis": axis,
                    "link": child,
                    "lower": lower,
                    "upper": upper,
                }
            )
            current_parts = []
            acc = np.eye(4)
        link_name = child
    if not moving:
        raise ConfigError([f"{source}: no revolute, continuous or prismatic joint"])
    moving[-1]["parts"] = current_parts
    out = []
    for spec in moving:
        m, c, i = combine_inertials(spec["parts"])
        try:
            out.append(
                Joint(
                    spec["name"],
                    spec["type"],
                    spec["origin"],
                    spec["axis"],
                    _link(spec["link"], m, c, i),
                    lower=spec["lower"],
                    upper=spec["upper"],
                )
            )
        except ParameterError as exc:
            raise ConfigError([f"joint '{spec['name']}': {exc}"]) from None
    return SerialRobot(root.get("name", "robot"), tuple(out))


# -- TOML -------------------------------------------------------------------------------------------
class InertiaSpec(Section):
    """Inertia tensor at the centre of mass, link frame [kg·m²]."""

    ixx: Inertia = 0.0
    iyy: Inertia = 0.0
    izz: Inertia = 0.0
    ixy: Inertia = 0.0
    ixz: Inertia = 0.0
    iyz: Inertia = 0.0


class LinkSpec(Section):
    name: str | None = None
    mass: Mass = Field(description="[kg]")
    com: list[Length] = Field(default_factory=lambda: [0.0, 0.0, 0.0], description="centre of mass, link frame [m]")
    inertia: InertiaSpec = Field(default_factory=InertiaSpec)


class OriginSpec(Section):
    xyz: list[Length] = Field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy: list[Angle] = Field(default_factory=lambda: [0.0, 0.0, 0.0])


class DHSpec(Section):
    """Standard (distal) Denavit–Hartenberg row: link i frame = Rz(θ + q)·Tz(d + q)·Tx(a)·Rx(α)."""

    a: Length = 0.0
    alpha: Angle = 0.0
    d: Length = 0.0
    theta: Angle = 0.0


class JointSpec(Section):
    name: str
    type: Literal["revolute", "continuous", "prismatic"]
    origin: OriginSpec | None = None
    axis: list[float] | None = None
    dh: DHSpec | None = None
    lower: float | None = None
    upper: float | None = None
    link: LinkSpec


class RobotSpec(Section):
    name: str = "robot"
    description: str = ""
    gravity: list[Acceleration] = Field(default_factory=lambda: [0.0, 0.0, -STANDARD_GRAVITY])
    joints: list[JointSpec] = Field(min_length=1)
    payload: LinkSpec | None = None


def _vec3(values: list[float], where: str) -> FloatArray:
    if len(values) != 3:
        raise ConfigError([f"{where}: expected 3 values, got {len(values)}"])
    return np.array(values, dtype=float)


def robot_from_dict(data: dict[str, Any], source: str = "<robot>") -> SerialRobot:
    try:
        spec = RobotSpec.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(_format_validation(exc)) from None
    joints = []
    for k, js in enumerate(spec.joints):
        where = f"joints.{k} ('{js.name}')"
        ls = js.link
        inertia = _inertia_tensor(
            ls.inertia.ixx, ls.inertia.ixy, ls.inertia.ixz, ls.inertia.iyy, ls.inertia.iyz, ls.inertia.izz
        )
        com = _vec3(ls.com, f"{where}.link.com")
        mass = ls.mass
        if k == len(spec.joints) - 1 and spec.payload is not None:
            p = spec.payload
            p_inertia = _inertia_tensor(
                p.inertia.ixx, p.inertia.ixy, p.inertia.ixz, p.inertia.iyy, p.inertia.iyz, p.inertia.izz
            )
            mass, com, inertia = combine_inertials(
                [(mass, com, inertia), (p.mass, _vec3(p.com, "payload.com"), p_inertia)]
            )
        if js.dh is not None:
            if js.origin is not None or js.axis is not None:
                raise ConfigError([f"{where}: give either dh or origin/axis, not both"])
            origin, axis = np.eye(4), np.array([0.0, 0.0, 1.0])
            post = dh_transform(js.dh.a, js.dh.alpha, js.dh.d, js.dh.theta)
        else:
            o = js.origin or OriginSpec()
            origin = transform(rpy_matrix(_vec3(o.rpy, f"{where}.origin.rpy")), _vec3(o.xyz, f"{where}.origin.xyz"))
            axis = _vec3(js.axis if js.axis is not None else [0.0, 0.0, 1.0], f"{where}.axis")
            post = np.eye(4)
        try:
            link = _link(ls.name or f"link_{js.name}", mass, com, inertia)
            joints.append(
                Joint(
                    js.name,
                    "prismatic" if js.type == "prismatic" else "revolute",
                    origin,
                    axis,
                    link,
                    post=post,
                    lower=js.lower,
                    upper=js.upper,
                )
            )
        except ParameterError as exc:
            raise ConfigError([f"{where}: {exc}"]) from None
    try:
        g = _vec3(spec.gravity, "gravity")
        return SerialRobot(spec.name, tuple(joints), (float(g[0]), float(g[1]), float(g[2])))
    except ParameterError as exc:
        raise ConfigError([str(exc)]) from None


def load_robot(path: str | Path) -> SerialRobot:
    """A robot from ``.toml`` or ``.urdf`` / ``.xml``."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError([f"{p}: cannot read the robot file ({exc.strerror or exc})"]) from None
    if p.suffix.lower() in (".urdf", ".xml"):
        return parse_urdf(text, str(p))
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError([f"{p}: invalid TOML: {exc}"]) from None
    return robot_from_dict(data, str(p))
