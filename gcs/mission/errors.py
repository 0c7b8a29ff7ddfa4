"""Turn a pydantic ValidationError into one line: file, key path, what was expected."""

from __future__ import annotations

import types
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

_MAX_VALUE_CHARS = 60


def _short(value: Any) -> str:
    text = repr(value)
    text = " ".join(text.split())
    return text if len(text) <= _MAX_VALUE_CHARS else text[: _MAX_VALUE_CHARS - 3] + "..."


def _model_types(annotation: Any) -> list[type[BaseModel]]:
    """BaseModel classes reachable through Optional/Union/Annotated/list wrappers."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    out: list[type[BaseModel]] = []
    origin = typing.get_origin(annotation)
    if origin is typing.Annotated:
        return _model_types(typing.get_args(annotation)[0])
    if origin in (typing.Union, types.UnionType, list, tuple):
        for arg in typing.get_args(annotation):
            out.extend(_model_types(arg))
    return out


def _has_kind(model: type[BaseModel], tag: str) -> bool:
    field = model.model_fields.get("kind")
    return field is not None and tag in typing.get_args(field.annotation)


def _clean_path(loc: tuple[Any, ...], model: type[BaseModel], data: Any
                ) -> tuple[str, list[type[BaseModel]]]:
    """Key path as written in the file (discriminator tags dropped) and the models
    that the last key's parent may be."""
    parts: list[str] = []
    current: Any = data
    candidates: list[type[BaseModel]] = [model]
    for item in loc:
        if isinstance(item, int):
            parts.append(f"[{item}]")
            current = current[item] if isinstance(current, list) and item < len(current) else None
            continue
        if isinstance(current, dict) and item not in current and current.get("kind") == item:
            # pydantic's tag of a discriminated union, not a key in the file
            tagged = [c for c in candidates if _has_kind(c, item)]
            candidates = tagged or candidates
            continue
        parts.append(f".{item}" if parts else str(item))
        next_candidates: list[type[BaseModel]] = []
        for cand in candidates:
            field = cand.model_fields.get(str(item))
            if field is not None:
                next_candidates.extend(_model_types(field.annotation))
        parent_candidates = candidates
        candidates = next_candidates or parent_candidates
        current = current.get(item) if isinstance(current, dict) else None
    return "".join(parts), candidates


def _parent_fields(loc: tuple[Any, ...], model: type[BaseModel], data: Any) -> list[str]:
    _, candidates = _clean_path(loc[:-1], model, data)
    names: list[str] = []
    for cand in candidates:
        for name in cand.model_fields:
            if name not in names:
                names.append(name)
    return names


def format_validation_error(exc: ValidationError, source: Path | str,
                            model: type[BaseModel], data: Any) -> str:
    """One line for the first error of ``exc`` (the one the user fixes first)."""
    err = exc.errors(include_url=False)[0]
    loc = tuple(err.get("loc", ()))
    path, _ = _clean_path(loc, model, data)
    kind = err.get("type", "")
    msg = str(err.get("msg", "invalid value"))
    value = err.get("input")
    if kind == "extra_forbidden":
        allowed = [f for f in _parent_fields(loc, model, data) if f != str(loc[-1])]
        text = f"unknown key (expected one of: {', '.join(allowed)})" if allowed else "unknown key"
        return f"{source}: {path}: {text}"
    if kind == "missing" and loc and isinstance(loc[-1], int):
        parent, _ = _clean_path(loc[:-1], model, data)
        return f"{source}: {parent}: too few items (item [{loc[-1]}] is missing)"
    if kind == "missing":
        return f"{source}: {path}: missing required key"
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
        # Cross-field checks name their own key path at model level.
        return f"{source}: {path + ': ' if path else ''}{msg}"
    if kind == "union_tag_invalid":
        ctx = err.get("ctx", {})
        return (f"{source}: {path}.kind: expected one of {ctx.get('expected_tags', '')}, "
                f"got {_short(ctx.get('tag'))}")
    if kind == "union_tag_not_found":
        return f"{source}: {path}: missing required key 'kind'"
    msg = msg.replace("Input should be", "expected").replace("Input", "value")
    return f"{source}: {path or '<top level>'}: {msg} (got {_short(value)})"
