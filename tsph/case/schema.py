"""The declarations case files are checked against, and the generic builder that checks them.

A section of a case is a frozen dataclass whose fields carry their allowed range (`option`).
`build` walks a TOML table against those declarations, so unknown keys, wrong types and
out-of-range values all give the same kind of one-line error naming the dotted field path
(`numerics.dp = -1: must be > 0`).  `parse_override` / `apply_override` read `--set` values
into the raw tables; `case_to_dict` writes a built case back as tables.
"""
from __future__ import annotations

import dataclasses
import math
import sys
import typing
from dataclasses import field
from typing import Any

from ..errors import CaseError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

Point = tuple[float, float]  # a polyline's point (`build` checks that an array of them has two or more)



def option(default: Any = dataclasses.MISSING, *, lo=None, hi=None, lo_open=False, hi_open=False,
         choices=None, doc: str = "", factory=None):
    """A case field with its allowed range (inclusive unless *_open) or its allowed choices."""
    meta = dict(lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, choices=choices, doc=doc)
    if factory is not None:
        return field(default_factory=factory, metadata=meta)
    return field(default=default, metadata=meta)


# ----------------------------------------------------------------------------- generic builder
def describe_range(meta: dict) -> str:
    lo, hi = meta["lo"], meta["hi"]
    if lo is not None and hi is not None:
        return f"must be in {'(' if meta['lo_open'] else '['}{lo:g}, {hi:g}{')' if meta['hi_open'] else ']'}"
    if lo is not None:
        return f"must be {'>' if meta['lo_open'] else '>='} {lo:g}"
    return f"must be {'<' if meta['hi_open'] else '<='} {hi:g}"


def _fmt(value: Any) -> str:
    return repr(value) if isinstance(value, str) else str(value).replace("'", "")


def range_problem(value: float, meta: dict) -> str | None:
    """What is wrong with `value` against a field's declared range ("must be in [a, b]"), or None."""
    lo, hi = meta.get("lo"), meta.get("hi")
    bad = not math.isfinite(value)
    if lo is not None:
        bad |= value <= lo if meta["lo_open"] else value < lo
    if hi is not None:
        bad |= value >= hi if meta["hi_open"] else value > hi
    if not bad:
        return None
    return describe_range(meta) if (lo, hi) != (None, None) else "must be finite"


def _check_range(path: str, value: float, meta: dict, shown: Any = None) -> None:
    problem = range_problem(value, meta)
    if problem:
        raise CaseError(f"{path} = {_fmt(value if shown is None else shown)}: {problem}")


def check_option(flag: str, value: float, section: type, name: str) -> None:
    """A command-line option that stands for the case field `section.name`, checked against that
    field's declared range: `--width 10: must be in [64, 7680]`."""
    meta = next(f.metadata for f in dataclasses.fields(section) if f.name == name)
    problem = range_problem(value, meta)
    if problem:
        raise CaseError(f"{flag} {_fmt(value)}: {problem}")


def _number(path: str, value: Any, want: type) -> float | int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (want is int and isinstance(value, float)):
        raise CaseError(f"{path} = {_fmt(value)}: must be {'an integer' if want is int else 'a number'}")
    return want(value)


def _convert(path: str, value: Any, tp: Any, meta: dict) -> Any:
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is typing.Union:  # Optional[X]
        inner = [a for a in args if a is not type(None)][0]
        return None if value is None else _convert(path, value, inner, meta)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise CaseError(f"{path}: must be a table")
        return build(tp, value, path)
    if origin is tuple:
        if not isinstance(value, list):
            raise CaseError(f"{path} = {_fmt(value)}: must be an array")
        if len(args) == 2 and args[1] is Ellipsis:
            if dataclasses.is_dataclass(args[0]):
                return tuple(_convert(f"{path}[{i}]", v, args[0], {}) for i, v in enumerate(value))
            items = tuple(_convert(f"{path}[{i}]", v, args[0], {}) for i, v in enumerate(value))
            if args[0] == Point and len(items) < 2:
                raise CaseError(f"{path}: needs at least two points")
            return items
        if len(value) != len(args):
            raise CaseError(f"{path} = {_fmt(value)}: must have {len(args)} entries")
        return tuple(_convert(f"{path}[{i}]", v, a, {}) for i, (v, a) in enumerate(zip(value, args)))
    if tp in (float, int):
        number = _number(path, value, tp)
        if meta.get("lo") is not None or meta.get("hi") is not None or tp is float:
            _check_range(path, float(number), {**dict(lo=None, hi=None, lo_open=False, hi_open=False), **meta}, value)
        return number
    if tp is bool:
        if not isinstance(value, bool):
            raise CaseError(f"{path} = {_fmt(value)}: must be true or false")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise CaseError(f"{path} = {_fmt(value)}: must be a string")
        choices = meta.get("choices")
        if choices and value not in choices:
            raise CaseError(f"{path} = {value!r}: must be one of {', '.join(map(repr, choices))}")
        return value
    raise TypeError(f"unsupported case field type {tp!r}")  # a programming error, not user input


def build(cls: type, raw: dict, path: str = ""):
    """Build dataclass `cls` from TOML table `raw`, validating every field."""
    hints = typing.get_type_hints(cls)
    known = {f.name: f for f in dataclasses.fields(cls)}
    for key in raw:
        if key not in known:
            where = f"{path}." if path else ""
            raise CaseError(f"{where}{key}: unknown key (allowed: {', '.join(known)})")
    kwargs = {}
    for name, f in known.items():
        sub = f"{path}.{name}" if path else name
        if name in raw:
            kwargs[name] = _convert(sub, raw[name], hints[name], dict(f.metadata))
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            if dataclasses.is_dataclass(hints[name]):
                kwargs[name] = build(hints[name], {}, sub)
            else:
                raise CaseError(f"{sub}: required field is missing")
    return cls(**kwargs)


# ----------------------------------------------------------------------------- overrides
def parse_override(text: str) -> tuple[list[str | int], Any]:
    """`numerics.dp=0.005` -> (['numerics', 'dp'], 0.005).  Values are TOML; bare words are strings.
    Integer path parts index arrays of tables: `geometry.water.0.box=[0,0,1,1]`."""
    if "=" not in text:
        raise CaseError(f"--set {text!r}: expected KEY=VALUE, e.g. numerics.dp=0.005")
    key, value_text = (s.strip() for s in text.split("=", 1))
    if not key:
        raise CaseError(f"--set {text!r}: empty key")
    try:
        value = tomllib.loads(f"v = {value_text}")["v"]
    except tomllib.TOMLDecodeError:
        value = value_text
    parts: list[str | int] = [int(p) if p.isdigit() else p for p in key.split(".")]
    return parts, value


def apply_override(raw: dict, parts: list[str | int], value: Any) -> None:
    node: Any = raw
    for i, part in enumerate(parts[:-1]):
        where = ".".join(map(str, parts[: i + 1]))
        if isinstance(part, int):
            if not isinstance(node, list) or part >= len(node):
                raise CaseError(f"--set {'.'.join(map(str, parts))}: {where} does not exist")
            node = node[part]
        else:
            if not isinstance(node, dict):
                raise CaseError(f"--set {'.'.join(map(str, parts))}: {where} is not a table")
            node = node.setdefault(part, {})
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last > len(node):
            raise CaseError(f"--set {'.'.join(map(str, parts))}: index {last} does not exist")
        if last == len(node):  # one past the end adds an entry: --set geometry.walls.3={...}
            node.append(value)
            return
    elif not isinstance(node, dict):
        raise CaseError(f"--set {'.'.join(map(str, parts))}: parent is not a table")
    node[last] = value


def case_to_dict(obj: Any) -> Any:
    """A Case as the plain tables `case_from_dict` reads (None fields left out): what a run
    folder keeps as case.json, so `tsph run --resume` rebuilds exactly the same case."""
    if dataclasses.is_dataclass(obj):
        return {f.name: case_to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if getattr(obj, f.name) is not None}
    if isinstance(obj, tuple):
        return [case_to_dict(v) for v in obj]
    return obj


def copy_tables(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: copy_tables(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [copy_tables(v) for v in obj]
    return obj
