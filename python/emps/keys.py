"""The machinery of case files, below the schema: reading TOML, the errors that name the file,
the key, the value as written and what is allowed (:class:`CaseError`, :class:`Rule`), how a key is
declared (:func:`key`, :func:`choice`, :class:`Strict`) and how pydantic's errors are translated
into those messages (:func:`validated`). The CLI prints a :class:`CaseError` on one line and exits
with code 2.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Annotated, Any, Literal

import tomllib
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from . import _core

Finite = Annotated[float, Field(allow_inf_nan=False)]
PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Interval = Annotated[list[Finite], Field(min_length=2, max_length=2)]

#: The variants of each model the core implements, by the key that chooses them.
MODELS: dict[str, list[str]] = _core.model_names()
#: Lattice sites (area / l0²) a domain may span: the core's bound (about 12 GB of particles).
MAX_SITES: float = _core.MAX_SITES


def key(default: Any = ..., doc: str = "", unit: str | None = None, **constraints: Any) -> Any:
    """A case-file key: its default (`...` for a required key), description and unit."""
    return Field(default, description=doc, json_schema_extra={"unit": unit} if unit else None, **constraints)


def choice(name: str) -> Any:
    """The `Literal` of the core's variants of model `name`."""
    return Literal[tuple(MODELS[name])]  # type: ignore[valid-type]


class CaseError(Exception):
    """A case file that cannot be run: which file, which key, which value, what is allowed."""

    what = "case file"

    def __init__(self, file: str | Path, key: str, value: Any, allowed: str):
        self.file, self.key, self.value, self.allowed = str(file), key, value, allowed
        shown = as_written(value)
        if len(shown) > 80:
            shown = shown[:77] + "..."
        where = f"key '{one_line(key)}' = {shown}: " if key else ""
        super().__init__(f"error in {self.what} {self.file}: {where}{allowed}")


class Rule(ValueError):
    """A rule that joins keys, broken: the key at fault (relative to the model that checks it),
    its value and what is allowed. Raised by model validators; :func:`validated` names the key
    in full."""

    def __init__(self, key: str, value: Any, allowed: str):
        super().__init__(allowed)
        self.key, self.value, self.allowed = key, value, allowed


def as_written(value: Any) -> str:
    """A value as TOML writes it (`true`, `"text"`, `[1.0, 2.0]`, `{ a = 1 }`)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + one_line(value.replace("\\", "\\\\").replace('"', '\\"')) + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(as_written(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key_as_written(k)} = {as_written(v)}" for k, v in value.items()) + " }"
    return repr(value)


#: The escapes of a TOML basic string's control characters.
_CONTROL_ESCAPES = {"\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def one_line(text: str) -> str:
    """`text` with its control characters escaped as in a TOML basic string, so that a message
    quoting it stays on one line."""
    return "".join(_CONTROL_ESCAPES.get(c) or (f"\\u{ord(c):04x}" if ord(c) < 0x20 or ord(c) == 0x7F else c) for c in text)


def _key_as_written(k: Any) -> str:
    """A table key as TOML writes it: bare where it can be, quoted otherwise."""
    return k if isinstance(k, str) and re.fullmatch(r"[A-Za-z0-9_-]+", k) else as_written(str(k))


def whole(v: float, l0: float) -> bool:
    """Whether v is a whole number of spacings l0."""
    return abs(v / l0 - round(v / l0)) <= 1e-6 * max(1.0, abs(v) / l0)


class Strict(BaseModel):
    """A section: unknown keys are errors, values are never coerced from another type (an integer
    where a number is asked is a number)."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


def _key(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _lookup(data: Any, loc: tuple) -> Any:
    for part in loc:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def _toml_type(value: Any) -> str:
    """What a TOML value is: a boolean, a string, an array, a table, an integer or a float."""
    for kind, name in (
        (bool, "a boolean"),
        (str, "a string"),
        (list, "an array"),
        (dict, "a table"),
        (int, "an integer"),
        (float, "a float"),
    ):
        if isinstance(value, kind):
            return name
    return type(value).__name__


def _allowed(err: dict, model: type[BaseModel], loc: tuple, value: Any) -> str:
    kind = err["type"]
    if kind == "extra_forbidden":
        section: Any = model
        for part in loc[:-1]:
            if isinstance(part, int):
                continue
            ann = section.model_fields[part].annotation
            section = next((a for a in getattr(ann, "__args__", ()) if isinstance(a, type) and issubclass(a, BaseModel)), ann)
        keys = ", ".join(section.model_fields) if isinstance(section, type) and issubclass(section, BaseModel) else ""
        return f"unknown key; the keys allowed here are: {keys}"
    if kind == "missing":
        return "this key is required"
    allowed = {
        "float_type": "a number (a TOML float or integer)",
        "int_type": "a whole number (a TOML integer)",
        "bool_type": "true or false",
        "string_type": "a string",
        "list_type": "an array",
        "model_type": "a table",
        "dict_type": "a table",
    }.get(kind)
    if allowed is not None:
        return f"must be {allowed}, not {_toml_type(value)}"
    message = err["msg"].removeprefix("Value error, ")
    if kind == "literal_error" and not isinstance(value, str):
        message += f", not {_toml_type(value)}"
    return message


def validated(model: type[BaseModel], data: dict, file: str, error: type[CaseError] = CaseError) -> Any:
    """`model` validated from `data`, or `error` naming the first wrong key."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(err["loc"])
        rule = err.get("ctx", {}).get("error")
        if isinstance(rule, Rule):
            prefix = _key(loc)
            full = prefix + ("." if prefix and not rule.key.startswith("[") else "") + rule.key
            raise error(file, full, rule.value, rule.allowed) from None
        value = _lookup(data, loc)
        raise error(file, _key(loc), value, _allowed(err, model, loc, value)) from None


def read_toml(path: str | Path, error: type[CaseError] = CaseError) -> dict:
    """A TOML file's contents, or `error` saying why it cannot be read."""
    path = Path(path)
    if not path.exists():
        raise error(path, "", None, "the file does not exist")
    if not path.is_file():
        raise error(path, "", None, "is not a file")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise error(path, "", None, f"is not a UTF-8 text file (a {error.what} is TOML)") from None
    except OSError as exc:
        raise error(path, "", None, f"cannot be read: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(path, "", None, f"is not valid TOML: {exc}") from None
