"""The text of a scenario error: a pydantic validation error turned into one line that
names the dotted key, the offending value (as TOML writes it) and what is allowed
(:func:`describe_error`), for :func:`tetherdyn.scenarios.loader.validate_table`.
"""
from __future__ import annotations

import enum
import re
import types
import typing
from typing import Any, Mapping, Optional, Union


def join_key(prefix: str, part: Union[str, int]) -> str:
    """``prefix.part`` for a table key, ``prefix[part]`` for an array index."""
    if isinstance(part, int):
        return f"{prefix}[{part}]"
    return f"{prefix}.{part}" if prefix else str(part)


def toml_value(value: Any, limit: int = 60) -> str:
    """A value as it would look in TOML (shortened)."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, enum.Enum):
        text = repr(value.value)
    elif isinstance(value, str):
        text = repr(value)
    elif isinstance(value, (list, tuple)):
        text = "[" + ", ".join(toml_value(v, limit) for v in value) + "]"
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k} = {toml_value(v, limit)}" for k, v in value.items()) + "}"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _unwrap(tp: Any) -> list[Any]:
    """The leaf types inside Optional / Union / Annotated / list / dict."""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        return _unwrap(typing.get_args(tp)[0])
    if origin is Union or _is_pipe_union(tp):
        return [t for arg in typing.get_args(tp) for t in _unwrap(arg)]
    if origin in (list, tuple, set, frozenset, dict):
        args = typing.get_args(tp)
        return [t for arg in args[-1:] for t in _unwrap(arg)]
    return [tp]


def _is_pipe_union(tp: Any) -> bool:
    return isinstance(tp, getattr(types, "UnionType", ()))


def _is_model(tp: Any) -> bool:
    from pydantic import BaseModel  # noqa: PLC0415 (pydantic on first validation: listing scenarios stays fast)

    return isinstance(tp, type) and issubclass(tp, BaseModel)


def _tag_of(model: Any, tag: str) -> Optional[str]:
    """The name of ``model``'s Literal field that equals ``tag`` (a discriminated-union tag)."""
    for name, field in model.model_fields.items():
        if typing.get_origin(field.annotation) is typing.Literal and tag in typing.get_args(
            field.annotation
        ):
            return name
    return None


class _Where:
    """The dotted key of a pydantic error location and the schema types found there."""

    def __init__(self, root: Any, loc: tuple):
        self.key = ""
        self.models: list[Any] = [root]  # candidate model classes at the current position
        self.leaf: list[Any] = []  # leaf types of the last field reached
        self.tag: Optional[str] = None  # discriminated-union tag passed on the way
        self.discriminator: Optional[str] = None  # ... and the key that holds it
        self.field: Any = None  # FieldInfo of the last field reached
        for part in loc:
            if isinstance(part, int):
                self.key = join_key(self.key, part)
                continue
            field = next(
                (m.model_fields[part] for m in self.models if part in m.model_fields), None
            )
            if field is not None:
                self.key = join_key(self.key, part)
                self.field = field
                self.leaf = _unwrap(field.annotation)
                self.models = [t for t in self.leaf if _is_model(t)]
                continue
            tagged = [m for m in self.models if _tag_of(m, str(part))]
            if tagged:  # a discriminated-union branch: not part of the TOML key
                self.discriminator = _tag_of(tagged[0], str(part))
                self.models = tagged
                self.tag = str(part)
                continue
            self.key = join_key(self.key, part)  # unknown key (or a pydantic-internal step)
            self.leaf, self.field = [], None

    def allowed_keys(self) -> list[str]:
        keys: list[str] = []
        for m in self.models:
            keys.extend(k for k in m.model_fields if k not in keys)
        return keys

    def enum_values(self) -> list[str]:
        return [repr(e.value) for t in self.leaf if isinstance(t, type) and issubclass(t, enum.Enum)
                for e in t]


_TYPE_WORDS = {
    "float_type": "a number",
    "float_parsing": "a number",
    "int_type": "an integer",
    "int_parsing": "an integer",
    "int_from_float": "an integer",
    "bool_type": "true or false",
    "bool_parsing": "true or false",
    "string_type": "a string",
    "string_too_long": "a shorter string",
    "list_type": "an array",
    "tuple_type": "an array",
    "model_type": "a table",
    "model_attributes_type": "a table",
    "dict_type": "a table",
}
_BOUNDS = ("greater_than", "greater_than_equal", "less_than", "less_than_equal")


def describe_error(err: Mapping[str, Any], root: Any) -> str:
    """One line ``key = value: what is allowed`` for one pydantic error."""
    kind = err["type"]
    loc = tuple(err.get("loc", ()))
    ctx = err.get("ctx") or {}
    value = err.get("input")
    where = _Where(root, loc)
    key = where.key or "(top level)"

    if kind == "extra_forbidden":
        parent = _Where(root, loc[:-1])
        allowed = ", ".join(parent.allowed_keys())
        table = f" of [{parent.key}]" if parent.key else ""
        return f"{key}: unknown key{table} (allowed: {allowed})"
    if kind == "missing":
        branch = f" (needed for {where.discriminator} = {where.tag!r})" if where.tag else ""
        return f"{key}: required key is missing{branch}"
    if kind == "union_tag_invalid":
        disc = str(ctx.get("discriminator", "")).strip("'")
        return (
            f"{join_key(where.key, disc)} = {toml_value(ctx.get('tag'))}: "
            f"must be one of {ctx.get('expected_tags')}"
        )
    if kind == "union_tag_not_found":
        disc = str(ctx.get("discriminator", "")).strip("'")
        tags = _union_tags(where)
        return f"{join_key(where.key, disc)}: required key is missing" + (
            f" (one of {tags})" if tags else ""
        )
    if kind in ("enum", "literal_error"):
        values = ", ".join(where.enum_values()) or str(ctx.get("expected", ""))
        return f"{key} = {toml_value(value)}: must be one of {values}"
    if kind in _BOUNDS:
        return f"{key} = {toml_value(value)}: must be {_allowed_range(where.field, ctx)}"
    if kind == "finite_number":
        return f"{key} = {toml_value(value)}: must be a finite number, {_allowed_range(where.field, ctx)}"
    if kind in ("too_short", "too_long"):
        lo, hi = _length_limits(where, ctx)
        n = ctx.get("actual_length")
        want = f"exactly {lo}" if lo == hi and lo is not None else (
            f"at least {lo}" if kind == "too_short" else f"at most {hi}"
        )
        got = f" (got {n})" if n is not None else ""
        return f"{key} = {toml_value(value)}: must have {want} items{got}"
    if kind in _TYPE_WORDS:
        return f"{key} = {toml_value(value)}: must be {_TYPE_WORDS[kind]}"
    if kind in ("value_error", "assertion_error") and where.field is not None and loc:
        return f"{key} = {toml_value(value)}: {ctx.get('error', err.get('msg', ''))}"  # one field's check
    if kind in ("value_error", "assertion_error", "cross_field"):
        msg = str(ctx.get("error", ctx.get("message", err.get("msg", ""))))
        m = re.match(r"([A-Za-z_]\w*)\b", msg)
        if where.key and m and m.group(1) in where.allowed_keys():
            return f"{where.key}.{msg}"  # the message starts with a key of this table
        return f"{where.key}: {msg}" if where.key else msg
    return f"{key} = {toml_value(value)}: {err.get('msg', kind)}"


def _allowed_range(field: Any, ctx: Mapping[str, Any]) -> str:
    """Both bounds of a number field, e.g. ``>= 0.001 and <= 100000`` (pydantic's context
    gives only the one broken)."""
    bounds = {k: v for k, v in ctx.items() if k in ("gt", "ge", "lt", "le")}
    for meta in _metadata(field):
        for name in ("gt", "ge", "lt", "le"):
            if getattr(meta, name, None) is not None:
                bounds.setdefault(name, getattr(meta, name))
    symbols = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}
    parts = [f"{symbols[k]} {bounds[k]:g}" for k in ("gt", "ge", "lt", "le") if k in bounds]
    return " and ".join(parts) if parts else "a finite number"


def _union_tags(where: _Where) -> str:
    tags = []
    for m in where.models:
        for field in m.model_fields.values():
            if typing.get_origin(field.annotation) is typing.Literal:
                tags.extend(repr(a) for a in typing.get_args(field.annotation))
    return ", ".join(tags)


def _length_limits(where: _Where, ctx: Mapping[str, Any]) -> tuple[Optional[int], Optional[int]]:
    """Both length limits of the field (pydantic's context gives only the one broken)."""
    lo, hi = ctx.get("min_length"), ctx.get("max_length")
    for meta in _metadata(where.field):
        lo = getattr(meta, "min_length", None) if lo is None else lo
        hi = getattr(meta, "max_length", None) if hi is None else hi
    return lo, hi


def _metadata(field: Any) -> list[Any]:
    """Constraint objects of a field, including those inside Optional[Annotated[...]]."""
    if field is None:
        return []
    out = list(field.metadata)
    stack = [field.annotation]
    while stack:
        tp = stack.pop()
        origin = typing.get_origin(tp)
        if origin is typing.Annotated:
            args = typing.get_args(tp)
            for meta in args[1:]:
                out.extend(getattr(meta, "metadata", None) or [meta])
            stack.append(args[0])
        elif origin is Union or _is_pipe_union(tp) or origin is list:
            stack.extend(typing.get_args(tp))
    return out
