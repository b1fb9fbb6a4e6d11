"""JSON output (atomic, flexsim/atomic.py) of plain data: numpy values, NaN and complex numbers made JSON."""

from __future__ import annotations

import json
import math
from json.encoder import encode_basestring_ascii
from pathlib import Path

import numpy as np

from ..atomic import atomic_path


def clean_json(obj):
    """Plain-JSON version of obj: numpy scalars/arrays to Python, NaN/inf to None, complex to [re, im]."""
    if isinstance(obj, dict):
        return {str(k): clean_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        if all(type(v) is float for v in obj):  # the common case at once (a sweep's values): as item by item
            return [v if math.isfinite(v) else None for v in obj]
        return [clean_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean_json(obj.tolist())
    if isinstance(obj, (complex, np.complexfloating)):
        return [clean_json(obj.real), clean_json(obj.imag)]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: str | Path, data) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(dumps(clean_json(data)) + "\n")


def dumps(obj) -> str:
    """``json.dumps(obj, indent=1, allow_nan=False)``, the same text, of clean_json's plain data (dicts with str
    keys, lists, str, int, float, bool, None), written faster: json's encoder takes its pure-Python path item by
    item wherever it indents, where a list of finite floats here is written at once (float.__repr__ joined, as
    json writes each float; results.json is mostly such lists: 1.3 MB for the exact Goland p-k step, 40 against
    ms of CPU). Anything else (a NaN, another type) is json.dumps's own (its text, or its error)."""
    out: list[str] = []
    try:
        _encode(obj, 0, out)
    except _NotPlain:
        return json.dumps(obj, indent=1, allow_nan=False)
    return "".join(out)


class _NotPlain(Exception):
    pass


def _encode(o, level: int, out: list) -> None:
    t = type(o)
    if t is str:
        out.append(encode_basestring_ascii(o))
    elif o is None:
        out.append("null")
    elif o is True:
        out.append("true")
    elif o is False:
        out.append("false")
    elif t is int:
        out.append(int.__repr__(o))
    elif t is float:
        if not math.isfinite(o):
            raise _NotPlain
        out.append(float.__repr__(o))
    elif t is list or t is tuple:
        if not o:
            out.append("[]")
            return
        sep = "\n" + " " * (level + 1)
        if all(type(v) is float for v in o):
            text = list(map(float.__repr__, o))
            if any(x[-1] in "fn" for x in text):  # inf, -inf, nan
                raise _NotPlain
            out.append("[" + sep + ("," + sep).join(text) + "\n" + " " * level + "]")
            return
        out.append("[" + sep)
        for i, v in enumerate(o):
            if i:
                out.append("," + sep)
            _encode(v, level + 1, out)
        out.append("\n" + " " * level + "]")
    elif t is dict:
        if not o:
            out.append("{}")
            return
        sep = "\n" + " " * (level + 1)
        out.append("{" + sep)
        for i, (k, v) in enumerate(o.items()):
            if type(k) is not str:
                raise _NotPlain
            if i:
                out.append("," + sep)
            out.append(encode_basestring_ascii(k) + ": ")
            _encode(v, level + 1, out)
        out.append("\n" + " " * level + "}")
    else:
        raise _NotPlain
