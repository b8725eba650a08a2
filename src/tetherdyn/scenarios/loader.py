"""Read, override, validate and write scenario TOML files.

Public functions:

- :func:`load_scenario` -- a built-in name or a TOML path, plus dotted-key overrides, to a
  validated :class:`~tetherdyn.scenarios.schema.scenario.Scenario`;
- :func:`loads_scenario` -- the same from TOML text;
- :func:`scenario_to_toml` -- a Scenario back to TOML text (round-trips through the loader);
- :func:`list_builtin`, :func:`builtin_text`, :func:`builtin_dir` -- the scenarios shipped
  with the package.

Every failure is a :class:`~tetherdyn.errors.ScenarioError` whose ``problems`` name the dotted
key, the offending value and what is allowed (their text: :mod:`tetherdyn.scenarios.messages`).
The pydantic schema is imported only when a
scenario is validated, so listing the built-ins stays fast.
"""
from __future__ import annotations

import copy
import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Optional, Union

import tomli_w

from tetherdyn.errors import ScenarioError
from tetherdyn.scenarios.messages import describe_error, join_key, toml_value
from tetherdyn.scenarios.named_files import check_named_files

if TYPE_CHECKING:
    from tetherdyn.scenarios.schema.scenario import Scenario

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
    from tetherdyn.scenarios.schema.scenario import Scenario  # noqa: PLC0415 (pydantic on first validation: listing scenarios stays fast)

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
        applied = ", ".join(f"{k} = {toml_value(v)}" for k, v in overrides.items())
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
    from pydantic import ValidationError  # noqa: PLC0415 (pydantic on first validation: listing scenarios stays fast)

    try:
        return model.model_validate(data)
    except ValidationError as exc:
        problems = [describe_error(err, model) for err in exc.errors()]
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
                raise _OverrideProblem(f"{key} = {toml_value(value)}: {done} is not an array")
            if not 0 <= part < len(node):
                raise _OverrideProblem(
                    f"{key} = {toml_value(value)}: index {part} is out of range "
                    f"({done} has {len(node)} entr{'y' if len(node) == 1 else 'ies'})"
                )
        else:
            if not isinstance(node, dict):
                raise _OverrideProblem(f"{key} = {toml_value(value)}: {done} is not a table")
        if last:
            node[part] = value
            return
        if isinstance(part, str) and part not in node:
            node[part] = {}  # unknown tables are then reported by validation
        node = node[part]
        done = join_key(done, part)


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
    data = scenario.model_dump(mode="json", exclude_none=True)
    header = (
        f"# tetherdyn scenario {scenario.name!r}, normalised: every value explicit, SI units\n"
        "# (m, kg, s, N, Pa; angles in degrees where the key ends in _deg).\n"
    )
    return header + tomli_w.dumps(data)
