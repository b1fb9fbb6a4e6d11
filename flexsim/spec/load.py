"""Load an aircraft TOML file into an :class:`AircraftSpec`, with one-line error messages."""

from __future__ import annotations

import difflib
import math
from dataclasses import replace
from pathlib import Path
from typing import Any, get_args, get_origin

import numpy as np
from pydantic import BaseModel, ValidationError
from pydantic_core import PydanticUndefined

from ..errors import SpecError
from .attachment import attach
from .schema import AircraftFile, Invalid
from .toml_file import read_toml
from .types import (AircraftSpec, Component, Compressibility, ControlSurface, Downwash, Engine, LumpedMass,
                    PointLoad, Reference, RigidBody, SlenderBody, Station)

_ARRAYS = ("component", "mass", "engine", "point_load", "station", "control", "step", "study", "parameters", "inputs",
           "reference", "trend")  # arrays of tables, items named
_TABLES = ("reference", "rigid", "compressibility", "section", "speeds", "k_range")


def load_aircraft(path: str | Path, overrides: dict[str, Any] | None = None, data: dict | None = None) -> AircraftSpec:
    """Read an aircraft file, apply ``overrides`` (dotted path -> value, see :func:`_apply_override`),
    validate it and convert it; ``data``: the file as read_toml read it before (a copy is changed), for a caller
    that loads one file many times (a study's points)."""
    data = read_toml(path) if data is None else _copy(data)
    notes: list[str] = []
    for key, value in (overrides or {}).items():
        try:
            _apply_override(data, key, value, notes)
        except _BadPath as e:
            raise SpecError(f"{path}: unknown parameter path {key!r}: {e}") from None
    spec = aircraft_from_dict(data, path)
    if notes:  # the old spelling is read, and said: a reader of today's rule would take root.1 for x
        spec = replace(spec, warnings=spec.warnings + tuple(f"{path}: {n}" for n in notes))
    return replace(spec, overrides=tuple((overrides or {}).items())) if overrides else spec


def _copy(x):
    """A copy of TOML data (its tables and arrays; the values are immutable)."""
    if isinstance(x, dict):
        return {k: _copy(v) for k, v in x.items()}
    return [_copy(v) for v in x] if isinstance(x, list) else x


def aircraft_from_dict(data: dict, source: str | Path) -> AircraftSpec:
    """Validate raw file data (as read from TOML), convert it and check its physics (limits.py); ``source``
    prefixes error messages. The spec's ``warnings`` list the values given but unused and the values outside the
    range of real aircraft."""
    from dataclasses import replace

    from .limits import check_aircraft

    f = validate(AircraftFile, data, source)
    spec = _to_spec(f, Path(source))
    unused = tuple(f"{source}: component {c.name!r}: {w}" for c in f.component for w in c.unused())
    warnings, fine = check_aircraft(spec, source)
    return replace(spec, warnings=unused + warnings, fine_meshes=fine)


def validate(root: type[BaseModel], data: dict, source: str | Path):
    """``root.model_validate(data)``, with pydantic's errors turned into one SpecError line."""
    try:
        return root.model_validate(data)
    except ValidationError as e:
        errors = e.errors()
        more = len(errors) - 1
        suffix = f" (and {more} more problem{'s' if more > 1 else ''})" if more else ""
        raise SpecError(f"{source}: {describe_error(errors[0], data, root)}{suffix}") from None


# ---------------------------------------------------------------- error messages

_PROBLEMS = {
    "greater_than": "must be > {gt}",
    "greater_than_equal": "must be >= {ge}",
    "less_than": "must be < {lt}",
    "less_than_equal": "must be <= {le}",
    "finite_number": "must be a finite number",
    "float_type": "must be a number",
    "float_parsing": "must be a number",
    "int_type": "must be an integer",
    "int_parsing": "must be an integer",
    "int_from_float": "must be an integer",
    "string_type": "must be a string",
    "string_too_short": "must not be empty",
    "string_too_long": "must have at most {max_length} characters",
    "bool_type": "must be true or false",
    "literal_error": "must be {expected}",
    "list_type": "must be a list",
    "model_type": "must be a table",
    "model_attributes_type": "must be a table",
    "dict_type": "must be a table",
}


def describe_error(err: dict, data: Any, root: type[BaseModel] = AircraftFile, kind: str | None = None) -> str:
    """``<item>: <field> <problem> (got <value>)`` for one pydantic error; ``kind``: the step kind of a scenario
    step (the tag of its discriminated union), named in messages about keys."""
    loc, typ, ctx = err["loc"], err["type"], err.get("ctx", {})
    exc = ctx.get("error")
    if isinstance(exc, Invalid):
        loc = loc + exc.loc
    items, rest = _locate(loc, data)
    field = "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in rest).lstrip(".")
    if typ == "union_tag_not_found":
        text = "missing required key 'kind'"
    elif typ == "union_tag_invalid":
        text = f"kind must be one of {ctx.get('expected_tags', '')} (got {ctx.get('tag')!r})"
    elif typ == "missing":
        text = f"missing required key {field!r}"
    elif typ == "extra_forbidden":
        where = f" for a {kind} step" if kind else ""
        text = f"unknown key {field!r}{where}" + _suggest(loc, root, kind)
    else:
        if exc is not None:
            problem = str(exc)
        elif typ in ("too_short", "too_long"):
            n = ctx["min_length" if typ == "too_short" else "max_length"]
            bound = "least" if typ == "too_short" else "most"
            problem = f"must have at {bound} {n} {'entry' if n == 1 else 'entries'} (got {len(err['input'])})"
        else:
            words = _PROBLEMS.get(typ)
            if words is None:
                msg = err["msg"]
                words = msg.replace("Input should be", "must be") if msg.startswith("Input should") else "is invalid"
            bounds = {k: f"{v:g}" if isinstance(v, float) else v for k, v in ctx.items()}
            problem = f"{words.format(**bounds)} (got {_show(err['input'])})"
        if not field:  # the item itself: "component 2 must be a table", "step 'a': <rule>"
            sep = ": " if exc is not None and items else " "
            return f"{', '.join(items)}{sep}{problem}".lstrip()
        text = f"{field} {problem}"
    return f"{', '.join(items)}: {text}" if items else text


def _locate(loc: tuple, data: Any) -> tuple[list[str], list]:
    """Split an error location into item labels (``component 'wing'``, ``station 3``) and the field path."""
    items, node, rest = [], data, list(loc)
    while rest:
        key = rest[0]
        if key in _ARRAYS and len(rest) > 1 and isinstance(rest[1], int):
            node = _child(_child(node, key), rest[1])
            name = node.get("label" if key in ("step", "study") else "name") if isinstance(node, dict) else None
            if key == "station" or not isinstance(name, str):
                items.append(f"{key} {rest[1] + 1}")
            else:
                items.append(f"{key} {name!r}")
            rest = rest[2:]
        elif key in _TABLES and len(rest) > 1 and not (key == "reference" and isinstance(rest[1], int)):
            items.append(key)
            node, rest = _child(node, key), rest[1:]
        else:
            break
    return items, rest


def _child(node: Any, key: str | int) -> Any:
    if isinstance(node, dict):
        return node.get(key)
    if isinstance(node, list) and isinstance(key, int) and key < len(node):
        return node[key]
    return None


def _suggest(loc: tuple, root: type[BaseModel], kind: str | None = None) -> str:
    model = root
    for key in loc[:-1]:
        if model is None:
            return ""
        if isinstance(key, str):
            model = _sub_model(model, key, kind)
    match = difflib.get_close_matches(str(loc[-1]), model.model_fields, n=1) if model else []
    return f" (did you mean {match[0]!r}?)" if match else ""


def _sub_model(model: type[BaseModel], key: str, kind: str | None = None) -> type[BaseModel] | None:
    """The table model of field ``key`` (also inside list[...] or ... | None; of a union of step kinds, the
    one tagged ``kind``), else None."""
    field = model.model_fields.get(key)
    stack = [field.annotation] if field else []
    found = []
    while stack:
        t = stack.pop(0)
        if isinstance(t, type) and issubclass(t, BaseModel):
            found.append(t)
            continue
        stack.extend(a for a in get_args(t) if isinstance(a, type) or get_args(a))
    if kind is not None:
        for t in found:
            tag = t.model_fields.get("kind")
            if tag is not None and kind in get_args(tag.annotation):
                return t
    return found[0] if found else None


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# ---------------------------------------------------------------- overrides

class _BadPath(Exception):
    pass


AXES = ("x", "y", "z")  # a vector's coordinates in a path: root.x, rigid.cg.z, mass.store.offset.y


def _apply_override(data: dict, path: str, value: Any, notes: list[str] | None = None) -> None:
    """Set ``value`` at a dotted ``path``: tables by key, arrays of tables by item name (stations by their number
    counted from 1, as messages count them), a vector's coordinates by axis (``root.x``); absent optional tables and
    lists are created. Read as before issue 24 too: a number into a vector or another list of values, counted
    from 0 (``root.0`` is ``root.x``), with a note in ``notes`` saying how it was read."""
    if isinstance(value, np.ndarray | np.generic):
        value = value.tolist()
    parts = path.split(".")
    node, model, where = data, AircraftFile, ""
    while True:
        part = parts.pop(0)
        if isinstance(node, list):
            vector = len(node) == 3 and all(isinstance(v, int | float) for v in node)
            if vector and part in AXES:
                key, sub = AXES.index(part), None
            elif part.isdigit() and int(part) < len(node):  # the spelling before issue 24, counted from 0
                key, sub = int(part), None
                if notes is not None:
                    head = path.rsplit(".", 1 + len(parts))[0]
                    read = f"as {head + '.' + AXES[key]!r}" if vector else f"as entry {key + 1} of {head!r}"
                    write = "name the axis" if vector else "give the whole list"
                    notes.append(f"override path {path!r} is read {read} (a number into a list counts from 0 in the "
                                 f"spelling before axis names); {write}: in paths only a station's number is a "
                                 "number, counted from 1")
            elif vector:
                raise _BadPath(f"{where} has no coordinate {part!r} (name it x, y or z)")
            else:
                raise _BadPath(f"{where} has no index {part} (it has {len(node)} values, counted from 0; or give "
                               "the whole list)")
        elif isinstance(node, dict) and model is not None and part in model.model_fields:
            key, sub = part, _sub_model(model, part)
            if sub is not None and get_origin(model.model_fields[part].annotation) is list and parts:
                node, key, where = _pick(node.get(part), part, parts.pop(0), where)
        else:
            keys = list(model.model_fields) if isinstance(node, dict) and model is not None else []
            raise _BadPath(f"{where or 'the file'} has no key {part!r}{_did_you_mean(part, keys)}")
        if not parts:
            node[key] = value
            return
        if isinstance(node, dict) and key not in node:
            default = {} if sub is not None else model.model_fields[key].get_default(call_default_factory=True)
            if default is PydanticUndefined:
                raise _BadPath(f"{where or 'the file'} has no {key!r}")
            node[key] = default
        if isinstance(key, str):
            where = f"{where}, {key}" if where else key
        node, model = node[key], sub


def _did_you_mean(word: str, choices) -> str:
    match = difflib.get_close_matches(word, [c for c in choices if isinstance(c, str)], n=1)
    return f" (did you mean {match[0]!r}?)" if match else ""


def _pick(items: Any, key: str, sel: str, where: str) -> tuple[list, int, str]:
    """The item ``sel`` (a name, or a station's number counted from 1) of the array of tables ``key``."""
    items = items if isinstance(items, list) else []
    inside = f" in {where}" if where else ""
    if key == "station":
        if not (sel.isdigit() and 0 < int(sel) <= len(items)):
            first = "; stations count from 1" if sel == "0" else ""
            raise _BadPath(f"no station {sel}{inside} (it has {len(items)}{first})")
        idx, label = int(sel) - 1, f"station {sel}"
    else:
        idx = next((k for k, x in enumerate(items) if isinstance(x, dict) and x.get("name") == sel), None)
        if idx is None:
            names = [x.get("name") for x in items if isinstance(x, dict)]
            raise _BadPath(f"no {key} named {sel!r}{inside}{_did_you_mean(sel, names)}")
        label = f"{key} {sel!r}"
    return items, idx, f"{where}, {label}" if where else label


# ---------------------------------------------------------------- conversion

def _fields(model: BaseModel, exclude: tuple[str, ...] = (), **degrees: str) -> dict:
    """The model's fields as a dict; ``degrees`` maps a radian field name to the file's degree key."""
    out = {k: getattr(model, k) for k in type(model).model_fields if k not in exclude and k not in degrees.values()}
    out.update({name: math.radians(getattr(model, key)) for name, key in degrees.items()})
    return out


def _vec(v: list[float]) -> np.ndarray:
    return np.array(v, dtype=float)


_POLYS = ("flap_polynomials", "chord_polynomials", "torsion_polynomials")


def _slender_body(b) -> SlenderBody | None:
    if b is None or not b.enabled:
        return None
    return SlenderBody(tuple(b.s), tuple(b.radius), b.n_points)


def _downwash(f: AircraftFile) -> Downwash:
    d = f.downwash
    if d.model == "none" or not d.enabled:
        return Downwash()
    parts = f._downwash_parts()
    return Downwash(d.model, tuple(parts["wings"]), tuple(parts["tails"]), d.lag, d.core_radius, d.body_radius,
                    d.deps_dcl)


def _to_spec(f: AircraftFile, source: Path) -> AircraftSpec:
    components = tuple(
        Component(
            **_fields(c, ("root", "station", "control", "slender_body", "panels") + _POLYS, sweep="sweep_deg",
                      dihedral="dihedral_deg", incidence="incidence_deg"),
            slender_body=_slender_body(c.slender_body),
            panels=c.panel_layout(),
            **{k: None if getattr(c, k) is None else tuple(tuple(p) for p in getattr(c, k)) for k in _POLYS},
            root=_vec(c.root),
            stations=tuple(Station(**_fields(s, twist="twist_deg")) for s in c.station),
            controls=tuple(ControlSurface(**_fields(k, max_deflection="max_deg")) for k in c.control),
        )
        for c in f.component
    )
    components = attach(components, {c.name: "root" in c.model_fields_set for c in f.component}, source)
    rigid = None if f.rigid is None else RigidBody(f.rigid.mass, _vec(f.rigid.cg), f.rigid.inertia.tensor())

    def lumped(x, kind: str) -> LumpedMass:
        inertia = np.zeros((3, 3)) if x.inertia is None else x.inertia.tensor()
        return LumpedMass(x.name, kind, x.mass, x.component, x.s, _vec(x.offset), inertia)

    masses = [lumped(m, m.kind) for m in f.mass] + [lumped(e, "engine") for e in f.engine if e.mass > 0]
    engines = tuple(
        Engine(e.name, e.max_thrust, e.component, e.s, _vec(e.offset),
               _vec(e.thrust_axis) / np.linalg.norm(e.thrust_axis), e.follows_structure,
               e.rotor_angular_momentum)
        for e in f.engine
    )
    point_loads = tuple(PointLoad(x.name, x.component, x.s, _vec(x.offset), _vec(x.force), _vec(x.moment), x.follower)
                        for x in f.point_load)
    c = f.compressibility
    return AircraftSpec(
        name=f.name,
        components=components,
        rigid=rigid,
        masses=tuple(masses),
        engines=engines,
        point_loads=point_loads,
        compressibility=Compressibility(c.model, tuple(c.mach), tuple(c.fc)),
        reference=Reference(**_fields(f.reference)),
        body_drag_area=f.body_drag_area,
        downwash=_downwash(f),
        source=source,
        description=f.description,
    )
