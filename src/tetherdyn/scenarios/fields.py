"""The building blocks of the scenario schema (:mod:`tetherdyn.scenarios.schema`): strict
number, flag, vector and name types with their ranges, and :class:`Strict`, the base model
that forbids unknown keys and runs a table's cross-field checks (``checks``) on the fields
that passed, so one validation reports every problem at once.
"""
from __future__ import annotations

import math
import re
import typing
from collections.abc import Callable, Iterator, Mapping
from enum import Enum
from typing import Annotated, Any, ClassVar, Optional

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    model_validator,
)
from pydantic_core import PydanticCustomError


def Number(lo: Optional[float] = None, hi: Optional[float] = None, *, above: bool = False):
    """A strict, finite float in [lo, hi] (``above=True``: lo excluded)."""
    bounds: dict[str, float] = {}
    if lo is not None:
        bounds["gt" if above else "ge"] = lo
    if hi is not None:
        bounds["le"] = hi
    return Annotated[float, Field(strict=True, allow_inf_nan=False, **bounds)]


Flag = Annotated[bool, Field(strict=True)]
Angle = Number(-360.0, 360.0)  # deg
WindSpeed = Number(0.0, 340.0)  # m/s; the drag model is incompressible (below Mach 1)
Coefficient = Number(0.0, 10.0)  # drag and added-mass coefficients
Coordinate = Number(-1.0e7, 1.0e7)  # m
Vector3 = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]
Mass = Number(0.0, 1.0e10)  # kg
Time = Number(0.0, 1.0e7)  # s (about 116 days)
Interval = Number(1.0e-6, 1.0e7)  # s

NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
NAME_RULE = ("a file stem of 1 to 100 characters: letters A-Z a-z, digits, '.', '_' and '-', "
             "starting with a letter or digit")


def _safe_name(value: str) -> str:
    if not NAME_PATTERN.fullmatch(value):
        raise ValueError(f"must be {NAME_RULE}")
    return value


def check_file_name(value: str) -> str:
    if not value.strip() or "\0" in value or len(value) > 4096:
        raise ValueError("must be a file name (not empty, no NUL byte, at most 4096 characters)")
    return value


def _direction(value: list[float]) -> list[float]:
    if math.hypot(*value) == 0.0:
        raise ValueError("must be a direction, not the zero vector")
    return value


SafeName = Annotated[str, Field(strict=True), AfterValidator(_safe_name)]
FileName = Annotated[str, Field(strict=True), AfterValidator(check_file_name)]
Direction = Annotated[Vector3, AfterValidator(_direction)]


# --------------------------------------------------------------------------- cross-field checks
class _Unknown(Exception):
    """A value a cross-field check needs is itself invalid or missing: skip the check."""


class Values:
    """Read access to a model's values for cross-field checks: the validated model, or the
    raw input of one that failed (then only values that passed field validation)."""

    def __init__(self, model: type[BaseModel], data: Any, bad: tuple[tuple, ...] = ()):
        self.model, self.data, self.bad = model, data, bad

    def __call__(self, *path: str) -> Any:
        """The value at ``path`` (field names, nested tables allowed); raises _Unknown."""
        if any(loc[: len(path)] == path or path[: len(loc)] == loc for loc in self.bad):
            raise _Unknown
        model, node = self.model, self.data
        for name in path:
            field = model.model_fields.get(name) if model is not None else None
            if isinstance(node, Mapping):
                if name in node:
                    node = node[name]
                elif field is not None and not field.is_required():
                    node = field.get_default(call_default_factory=True)
                else:
                    raise _Unknown
            elif isinstance(node, BaseModel):
                node = getattr(node, name)
            else:
                raise _Unknown
            model = model_of(field)
        return node.value if isinstance(node, Enum) else node


def model_of(field: Any) -> Optional[type[BaseModel]]:
    stack = [field.annotation] if field is not None else []
    while stack:
        tp = stack.pop()
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            return tp
        stack.extend(typing.get_args(tp))
    return None


Check = Callable[[Values], Optional[str]]


class Strict(BaseModel):
    """Base: unknown keys are rejected, values are validated on assignment, no float is
    infinite or NaN. A subclass lists its cross-field checks in ``checks``: each takes the
    :class:`Values` and returns a message (starting with the key at fault) or None."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)
    checks: ClassVar[tuple[Check, ...]] = ()

    @model_validator(mode="wrap")
    @classmethod
    def _cross_checked(cls, data: Any, handler: Callable[[Any], Any]) -> Any:
        try:
            obj = handler(data)
        except ValidationError as exc:
            if not isinstance(data, Mapping):
                raise
            errors = exc.errors()
            bad = tuple(tuple(e["loc"]) for e in errors if e["type"] != CROSS_FIELD)
            extra = list(cls._problems(Values(cls, data, bad)))
            if not extra:
                raise
            raise _error(cls, data, errors, extra) from None
        extra = list(cls._problems(Values(cls, obj)))
        if extra:
            raise _error(cls, obj, [], extra)
        return obj

    @classmethod
    def _problems(cls, values: Values) -> Iterator[str]:
        for check in cls.checks:
            try:
                message = check(values)
            except _Unknown:
                continue
            if message:
                yield message


CROSS_FIELD = "cross_field"  # pydantic error type of a failed cross-field check


def _error(cls: type, data: Any, errors: list, messages: list[str]) -> ValidationError:
    """One ValidationError of pydantic's ``errors`` plus the cross-field ``messages``."""
    details = []
    for e in errors:
        detail = {k: e[k] for k in ("type", "loc", "input", "ctx") if k in e}
        if e["type"] == CROSS_FIELD:
            detail["type"] = PydanticCustomError(CROSS_FIELD, "{message}", e["ctx"])
        details.append(detail)
    details += [{"type": PydanticCustomError(CROSS_FIELD, "{message}", {"message": m}), "loc": (),
                 "input": data} for m in messages]
    return ValidationError.from_exception_data(cls.__name__, details)
