"""Read, override, validate and write scenario TOML files.

Public functions:

- :func:`load_scenario` -- a built-in name or a TOML path, plus dotted-key overrides, to a
  validated :class:`~tetherdyn.scenarios.schema.Scenario`;
- :func:`loads_scenario` -- the same from TOML text;
- :func:`scenario_to_toml` -- a Scenario back to TOML text (round-trips through the loader);
- :func:`list_builtin`, :func:`builtin_text`, :func:`builtin_dir` -- the scenarios shipped
  with the package.

Every failure is a :class:`~tetherdyn.errors.ScenarioError` whose ``problems`` name the dotted
key, the offending value and what is allowed. The pydantic schema is imported only when a
scenario is validated, so listing the built-ins stays fast.
"""
from __future__ import annotations

import copy
import enum
import re
import tomllib
import typing
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Optional, Union

from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.named_files import check_named_files

if TYPE_CHECKING:
    from tetherdyn.scenarios.schema import Scenario

__all__ = [
    "load_scenario",
    "loads_scenario",
    "scenario_to_toml",
    "list_builtin",
    "builtin_text",
    "builtin_dir",
    "parse_override",
]

_BUILTIN_PACKAGE = "tetherdyn.scenarios"
_BUILTIN_FOLDER = "builtin"


# --------------------------------------------------------------------------- built-ins
def _builtin_root():
    return resources.files(_BUILTIN_PACKAGE).joinpath(_BUILTIN_FOLDER)


def builtin_dir() -> Optional[Path]:
    """The folder holding the built-in scenarios (None if the package is not on a file system)."""
    path = Path(str(_builtin_root()))
    return path if path.is_dir() else None


def _builtin_names() -> list[str]:
    return sorted(
        entry.name[: -len(".toml")]
        for entry in _builtin_root().iterdir()
        if entry.name.endswith(".toml") and entry.is_file()
    )


def builtin_text(name: str) -> str:
    """The built-in scenario ``name`` as shipped (with its comments)."""
    if name not in _builtin_names():
        raise ScenarioError(
            f"no built-in scenario named {name!r}",
            [f"built-in scenarios: {', '.join(_builtin_names())}"],
        )
    return _builtin_root().joinpath(name + ".toml").read_text(encoding="utf-8")


def list_builtin() -> list[tuple[str, str]]:
    """``(name, description)`` of every built-in scenario, sorted by name."""
    out = []
    for name in _builtin_names():
        try:
            description = str(tomllib.loads(builtin_text(name)).get("description", ""))
        except tomllib.TOMLDecodeError:  # a broken built-in is a bug; still list it
            description = "(unreadable TOML)"
        out.append((name, description))
    return out


# --------------------------------------------------------------------------- loading
def load_scenario(
    source: Union[str, Path], overrides: Optional[Mapping[str, Any]] = None
) -> "Scenario":
    """Load and validate a scenario.

    Parameters
    ----------
    source
        A built-in name (``"vhatb"``; see :func:`list_builtin`) or the path of a TOML file.
        A ``str`` equal to a built-in name means the built-in, even if a file of that name
        exists in the working directory (use ``"./vhatb"`` or a ``Path`` for the file).
    overrides
        Dotted keys to values applied to the parsed TOML before validation, e.g.
        ``{"simulation.duration": 60.0, "tether.elements": 10,
        "environment.gusts[0].amplitude": 5.0}``. Unknown keys are reported like any other
        validation problem.

    Returns
    -------
    Scenario
        With ``source_dir`` (the TOML's directory) and ``toml_text`` set.

    Raises
    ------
    ScenarioError
        Missing file, TOML syntax error, bad override, failed validation, or an unusable
        file named in the scenario (:mod:`tetherdyn.scenarios.named_files`).
    """
    if not isinstance(source, (str, Path)):
        raise TypeError(f"load_scenario: source must be a built-in name (str) or a path, "
                        f"not {type(source).__name__}")
    if isinstance(source, str) and source in _builtin_names():
        text = builtin_text(source)
        label = f"built-in scenario {source!r}"
        source_dir = builtin_dir()
    else:
        path = Path(source)
        if "\0" in str(path):
            raise ScenarioError(f"scenario file {str(path)!r}: a file name cannot hold a NUL byte")
        if not path.is_file():
            what = "is a directory, not a TOML file" if path.is_dir() else "not found"
            raise ScenarioError(
                f"scenario file {str(path)!r} {what}",
                [f"built-in scenarios: {', '.join(_builtin_names())}"],
            )
        text = _read_text(path, f"scenario file {str(path)!r}")
        label = str(path)
        source_dir = path.resolve().parent
    return loads_scenario(text, overrides=overrides, source_dir=source_dir, label=label)


def loads_scenario(
    text: str,
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    source_dir: Optional[Union[str, Path]] = None,
    label: str = "<string>",
) -> "Scenario":
    """Like :func:`load_scenario` but from TOML ``text``; ``source_dir`` resolves relative file
    names in it, ``label`` names it in error messages."""
    from tetherdyn.scenarios.schema import Scenario

    if not isinstance(text, str):
        raise TypeError(f"loads_scenario: text must be a str of TOML, not {type(text).__name__}")
    if overrides is not None and not isinstance(overrides, Mapping):
        raise TypeError("overrides must be a mapping of dotted keys to values, e.g. "
                        f"{{'tether.elements': 10}}, not {type(overrides).__name__}")
    data = _parse_toml(text, label)
    if overrides:
        data = copy.deepcopy(data)
        problems = []
        for key, value in overrides.items():
            try:
                _check_depth(value, f"override {key!r}")
                _set_dotted(data, key, value)
            except _OverrideProblem as exc:
                problems.append(str(exc))
        if problems:
            raise ScenarioError(f"{label}: bad override", problems)
    scenario = validate_table(Scenario, data, f"{label}{' (with overrides)' if overrides else ''}",
                              "the scenario")
    scenario._source_dir = Path(source_dir) if source_dir is not None else None
    check_named_files(scenario)
    if overrides:
        applied = ", ".join(f"{k} = {_fmt(v)}" for k, v in overrides.items())
        scenario._toml_text = (
            f"# {label} with overrides: {applied}\n" + scenario_to_toml(scenario)
        )
    else:
        scenario._toml_text = text
    return scenario


MAX_DEPTH = 32  # tables and arrays nested deeper than this are refused


def _check_depth(value: Any, what: str) -> None:
    """Refuse tables/arrays nested deeper than MAX_DEPTH (no scenario needs more than 4)."""
    stack = [(value, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise _OverrideProblem(f"{what}: tables or arrays nested more than {MAX_DEPTH} deep")
        if isinstance(node, Mapping):
            stack.extend((v, depth + 1) for v in node.values())
        elif isinstance(node, (list, tuple)):
            stack.extend((v, depth + 1) for v in node)


def validate_table(model: Any, data: Any, label: str, what: str) -> Any:
    """``model.model_validate(data)``, or a ScenarioError headed ``label: N problems in what``
    with one line per problem (key = value: what is allowed)."""
    from pydantic import ValidationError

    try:
        return model.model_validate(data)
    except ValidationError as exc:
        problems = [_describe(err, model) for err in exc.errors()]
        n = len(problems)
        raise ScenarioError(f"{label}: {n} problem{'s' if n != 1 else ''} in {what}", problems) from None
    except RecursionError:
        raise ScenarioError(f"{label}: tables or arrays nested too deep") from None


def read_toml_file(path: Path, label: str) -> dict:
    """The TOML file at ``path`` as a dict; ScenarioError (headed ``label``) when it is
    missing, unreadable, not UTF-8, not TOML or nested too deep."""
    if not path.is_file():
        raise ScenarioError(f"{label}: {'is a folder' if path.is_dir() else 'no such file'}")
    return _parse_toml(_read_text(path, label), label)


def _read_text(path: Path, label: str) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{label}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise ScenarioError(f"{label}: cannot read it ({exc.strerror or exc})") from None


def _parse_toml(text: str, label: str) -> dict:
    try:
        data = tomllib.loads(text)
        _check_depth(data, label)
        return data
    except (RecursionError, _OverrideProblem):
        raise ScenarioError(f"{label}: tables or arrays nested more than {MAX_DEPTH} deep") from None
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        lineno = getattr(exc, "lineno", None) or (int(m.group(1)) if m else None)
        colno = getattr(exc, "colno", None) or (int(m.group(2)) if m else None)
        detail = re.sub(r"\s*\(at line \d+, column \d+\)", "", msg) if m else msg
        where = f"{label}, line {lineno}" if lineno else label
        problems = [detail + (f" (column {colno})" if colno else "")]  # the line itself is not echoed
        raise ScenarioError(f"{where}: TOML syntax error", problems) from None


# --------------------------------------------------------------------------- overrides
class _OverrideProblem(Exception):
    pass


_SEGMENT = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _split_key(key: str) -> list[Union[str, int]]:
    """``"environment.gusts[0].amplitude"`` (or ``gusts.0.amplitude``) to its parts."""
    if not isinstance(key, str):
        raise _OverrideProblem(f"{key!r}: an override key must be a string (e.g. 'tether.elements')")
    if not key or key.startswith(".") or key.endswith(".") or ".." in key:
        raise _OverrideProblem(f"{key!r}: not a dotted key (e.g. tether.elements)")
    parts: list[Union[str, int]] = []
    pos = 0
    for m in _SEGMENT.finditer(key):
        between = key[pos : m.start()]
        if between not in ("", "."):
            raise _OverrideProblem(f"{key!r}: not a dotted key (e.g. tether.elements)")
        pos = m.end()
        name, index = m.groups()
        if index is not None:
            parts.append(int(index))
        elif name.isdigit():
            parts.append(int(name))
        else:
            parts.append(name.strip())
    if pos != len(key) or not parts or isinstance(parts[0], int):
        raise _OverrideProblem(f"{key!r}: not a dotted key (e.g. tether.elements)")
    return parts


def _set_dotted(data: dict, key: str, value: Any) -> None:
    parts = _split_key(key)
    node: Any = data
    done = ""
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        if isinstance(part, int):
            if not isinstance(node, list):
                raise _OverrideProblem(f"{key} = {_fmt(value)}: {done} is not an array")
            if not 0 <= part < len(node):
                raise _OverrideProblem(
                    f"{key} = {_fmt(value)}: index {part} is out of range "
                    f"({done} has {len(node)} entr{'y' if len(node) == 1 else 'ies'})"
                )
        else:
            if not isinstance(node, dict):
                raise _OverrideProblem(f"{key} = {_fmt(value)}: {done} is not a table")
        if last:
            node[part] = value
            return
        if isinstance(part, str) and part not in node:
            node[part] = {}  # unknown tables are then reported by validation
        node = node[part]
        done = _join(done, part)


def parse_override(item: str) -> tuple[str, Any]:
    """``"KEY=VALUE"`` to ``(key, value)``; VALUE is read as a TOML value (``10``, ``1.5e3``,
    ``true``, ``[0, 0, 1]``, ``"text"``), and taken as a plain string if it is not one
    (so ``simulation.initial=vertical`` works)."""
    key, sep, raw = item.partition("=")
    key, raw = key.strip(), raw.strip()
    if not sep or not key:
        raise ScenarioError(f"--set {item!r}: expected KEY=VALUE, e.g. tether.elements=10")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
        _check_depth(value, f"--set {key}")
    except tomllib.TOMLDecodeError:
        value = raw
    except (RecursionError, _OverrideProblem):
        raise ScenarioError(f"--set {key}: tables or arrays nested more than {MAX_DEPTH} deep") from None
    return key, value


# --------------------------------------------------------------------------- writing
def scenario_to_toml(scenario: "Scenario") -> str:
    """Serialise ``scenario`` (every value explicit, None values omitted) to TOML text that
    :func:`loads_scenario` turns back into an equal scenario."""
    import tomli_w

    data = scenario.model_dump(mode="json", exclude_none=True)
    header = (
        f"# tetherdyn scenario {scenario.name!r}, normalised: every value explicit, SI units\n"
        "# (m, kg, s, N, Pa; angles in degrees where the key ends in _deg).\n"
    )
    return header + tomli_w.dumps(data)


# --------------------------------------------------------------------------- error text
def _join(prefix: str, part: Union[str, int]) -> str:
    if isinstance(part, int):
        return f"{prefix}[{part}]"
    return f"{prefix}.{part}" if prefix else str(part)


def _fmt(value: Any, limit: int = 60) -> str:
    """A value as it would look in TOML (shortened)."""
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, enum.Enum):
        text = repr(value.value)
    elif isinstance(value, str):
        text = repr(value)
    elif isinstance(value, (list, tuple)):
        text = "[" + ", ".join(_fmt(v, limit) for v in value) + "]"
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k} = {_fmt(v, limit)}" for k, v in value.items()) + "}"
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
    import types

    return isinstance(tp, getattr(types, "UnionType", ()))


def _is_model(tp: Any) -> bool:
    from pydantic import BaseModel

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
                self.key = _join(self.key, part)
                continue
            field = next(
                (m.model_fields[part] for m in self.models if part in m.model_fields), None
            )
            if field is not None:
                self.key = _join(self.key, part)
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
            self.key = _join(self.key, part)  # unknown key (or a pydantic-internal step)
            self.leaf, self.field = [], None

    def allowed_keys(self) -> list[str]:
        keys: list[str] = []
        for m in self.models:
            keys.extend(k for k in m.model_fields if k not in keys)
        return keys

    def enum_values(self) -> list[str]:
        return [repr(e.value) for t in self.leaf if isinstance(t, type) and issubclass(t, enum.Enum) for e in t]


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


def _describe(err: Mapping[str, Any], root: Any) -> str:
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
            f"{_join(where.key, disc)} = {_fmt(ctx.get('tag'))}: "
            f"must be one of {ctx.get('expected_tags')}"
        )
    if kind == "union_tag_not_found":
        disc = str(ctx.get("discriminator", "")).strip("'")
        tags = _union_tags(where)
        return f"{_join(where.key, disc)}: required key is missing" + (
            f" (one of {tags})" if tags else ""
        )
    if kind in ("enum", "literal_error"):
        values = ", ".join(where.enum_values()) or str(ctx.get("expected", ""))
        return f"{key} = {_fmt(value)}: must be one of {values}"
    if kind in _BOUNDS:
        return f"{key} = {_fmt(value)}: must be {_allowed_range(where.field, ctx)}"
    if kind == "finite_number":
        return f"{key} = {_fmt(value)}: must be a finite number, {_allowed_range(where.field, ctx)}"
    if kind in ("too_short", "too_long"):
        lo, hi = _length_limits(where, ctx)
        n = ctx.get("actual_length")
        want = f"exactly {lo}" if lo == hi and lo is not None else (
            f"at least {lo}" if kind == "too_short" else f"at most {hi}"
        )
        got = f" (got {n})" if n is not None else ""
        return f"{key} = {_fmt(value)}: must have {want} items{got}"
    if kind in _TYPE_WORDS:
        return f"{key} = {_fmt(value)}: must be {_TYPE_WORDS[kind]}"
    if kind in ("value_error", "assertion_error") and where.field is not None and loc:
        return f"{key} = {_fmt(value)}: {ctx.get('error', err.get('msg', ''))}"  # one field's check
    if kind in ("value_error", "assertion_error", "cross_field"):
        msg = str(ctx.get("error", ctx.get("message", err.get("msg", ""))))
        m = re.match(r"([A-Za-z_]\w*)\b", msg)
        if where.key and m and m.group(1) in where.allowed_keys():
            return f"{where.key}.{msg}"  # the message starts with a key of this table
        return f"{where.key}: {msg}" if where.key else msg
    return f"{key} = {_fmt(value)}: {err.get('msg', kind)}"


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
