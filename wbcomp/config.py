"""The one configuration system: typed dataclasses from plain dictionaries (:class:`ConfigBase`).

Task files are YAML; every configuration in wbcomp is a frozen dataclass. This module
turns a nested dict (from YAML, or built in code) into those dataclasses, checking every
field against its type annotation, and raises a one-line
:class:`~wbcomp.exceptions.ConfigError` naming the dotted path of the first bad field and
the rule it breaks (``sim.servo.bandwidth: expected a float > 0, got -3``).

It is the shared helper other configuration dataclasses of wbcomp use. To write one::

    from dataclasses import dataclass
    from typing import Annotated, Literal
    from wbcomp.config import ConfigBase, NonNegative, Positive, Range

    @dataclass(frozen=True)
    class StabilizerConfig(ConfigBase):
        gain: Annotated[float, Positive] = 1.0      # [1/s]
        mode: Literal["on", "off"] = "on"
        weights: tuple[float, float, float] = (1.0, 1.0, 4.0)
        limit: Annotated[float, Range(0.0, 0.1)] = 0.02   # [m]

    cfg = StabilizerConfig.from_dict({"gain": 2.0}, path="controller.config")

Supported annotations: ``float`` (finite unless its range allows ``inf``; ints
accepted), ``int``, ``bool``, ``str``, ``Literal[...]``, ``X | None``, ``tuple[X, ...]``,
``tuple[X, Y]`` (fixed length), ``list[X]``, ``dict[str, X]``, nested dataclasses, unions
of dataclasses told apart by a ``type: Literal["name"]`` field, and ``Any`` (passed
through unchecked). Range constraints ride on ``typing.Annotated`` (:class:`Range`,
:data:`Positive`, :data:`NonNegative`, :data:`PositiveOrInf` for a limit that ``inf``
switches off) and apply to every number inside a tuple or list. Unknown keys and
missing required fields are errors. A dataclass may define ``_validate(self, path)`` for
checks across fields; it is called after construction and should raise
:class:`ConfigError` through :func:`fail`.

A nested dataclass field whose default is an instance (``field(default_factory=...)``)
takes a partial mapping as changes to *that* instance, so the keys left out keep the
field's own defaults. Two shorthands hold for every configuration:

* **switches**: a dataclass with an ``enabled: bool`` field also accepts ``true``/``false``
  (YAML ``on``/``off``) for ``{enabled: ...}``, so every feature is switched on or off the
  same way (``stabilizer: off``, ``arm_hold: {enabled: false, ...}``);
* **presets**: a dataclass with a class attribute ``presets`` (name -> instance) accepts a
  ``preset`` key: the other keys are changes to that instance (``{preset: paper,
  impact: {rest_height: 0.1}}``). A dataclass that must also be checked when built directly in code
calls :func:`validate` from its ``__post_init__``; a :class:`ConfigError` (or
:class:`~wbcomp.exceptions.ParameterError`) raised while constructing names a path relative
to the dataclass, and :func:`from_dict` re-roots it under ``path``.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar, Union

from .exceptions import ConfigError, ParameterError

T = TypeVar("T")

__all__ = [
    "ConfigBase",
    "NonNegative",
    "Positive",
    "PositiveOrInf",
    "Range",
    "fail",
    "from_dict",
    "to_dict",
    "validate",
]


@dataclass(frozen=True)
class Range:
    """Closed or open interval a number must lie in (``None`` = unbounded).

    Attributes:
        lo: Lower bound.
        hi: Upper bound.
        lo_open: Exclude ``lo`` itself.
        hi_open: Exclude ``hi`` itself.
        inf: Also accept the infinities the interval holds (``inf`` for ``hi=None``), for
            a float field; without it a float must be finite.
    """

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    inf: bool = False

    def contains(self, x: float) -> bool:
        """Whether ``x`` lies in the interval."""
        if self.lo is not None and (x < self.lo or (self.lo_open and x == self.lo)):
            return False
        return not (self.hi is not None and (x > self.hi or (self.hi_open and x == self.hi)))

    def describe(self) -> str:
        """The interval in words, e.g. ``> 0``, ``in [0, 1]`` or ``> 0 or inf``."""
        text = self._bounds()
        return f"{text} or inf" if self.inf and text and self.hi is None else text

    def _bounds(self) -> str:
        if self.lo is not None and self.hi is not None:
            left = "(" if self.lo_open else "["
            right = ")" if self.hi_open else "]"
            return f"in {left}{self.lo:g}, {self.hi:g}{right}"
        if self.lo is not None:
            return f"{'>' if self.lo_open else '>='} {self.lo:g}"
        if self.hi is not None:
            return f"{'<' if self.hi_open else '<='} {self.hi:g}"
        return ""


#: Strictly positive number.
Positive = Range(0.0, None, lo_open=True)
#: Number >= 0.
NonNegative = Range(0.0, None)
#: Strictly positive number or ``inf`` (a limit that ``inf`` switches off).
PositiveOrInf = Range(0.0, None, lo_open=True, inf=True)


def fail(path: str, rule: str, source: str | None = None) -> typing.NoReturn:
    """Raise a :class:`ConfigError` for field ``path``."""
    raise ConfigError(path or "<root>", rule, source)


class ConfigBase:
    """Mixin giving a configuration dataclass ``from_dict`` and ``to_dict``."""

    #: Dotted path used in error messages when ``from_dict`` is given none (a subclass
    #: sets its usual place in a task file, e.g. ``"walking"``).
    default_path: ClassVar[str] = ""

    @classmethod
    def from_dict(cls: type[T], data: Any, path: str | None = None, source: str | None = None) -> T:
        """Build the dataclass from ``data``, validating every field.

        Args:
            data: Mapping of field name to value (``None`` means all defaults).
            path: Dotted path of ``data`` in the enclosing document, for messages
                (default: the class's ``default_path``).
            source: File the data came from, for messages.

        Raises:
            ConfigError: Unknown key, missing field, wrong type or value out of range.
        """
        if path is None:
            path = getattr(cls, "default_path", "")
        return from_dict(cls, data, path, source)

    def replace(self: T, **changes: Any) -> T:
        """A copy with some fields changed (``dataclasses.replace``; ``__post_init__`` runs)."""
        return dataclasses.replace(self, **changes)  # type: ignore[type-var]

    def to_dict(self) -> dict[str, Any]:
        """Plain-dict form (lists instead of tuples) that ``from_dict`` accepts back."""
        out = to_dict(self)
        if not isinstance(out, dict):  # pragma: no cover - dataclass always gives a dict
            raise TypeError("to_dict of a dataclass must give a dict")
        return out


def _join(path: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{path}.{key}" if path else str(key)
    return f"{path}.{key}" if path else key


def _describe(tp: Any, rng: Range | None = None) -> str:
    """Human description of a type annotation ("a float > 0")."""
    suffix = f" {rng.describe()}" if rng is not None and rng.describe() else ""
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *extra = typing.get_args(tp)
        ranges = [e for e in extra if isinstance(e, Range)]
        return _describe(base, ranges[0] if ranges else rng)
    if tp is float:
        return ("a number" if rng is not None and rng.inf else "a finite number") + suffix
    if tp is int:
        return "an integer" + suffix
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    if tp is Any:
        return "any value"
    if origin is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(tp))
    if origin in (Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        none = len(args) < len(typing.get_args(tp))
        text = " or ".join(_describe(a, rng) for a in args)
        return text + (" or null" if none else "")
    if origin is tuple:
        targs = typing.get_args(tp)
        if len(targs) == 2 and targs[1] is Ellipsis:
            return f"a list of {_plural(targs[0], rng)}"
        if all(a == targs[0] for a in targs):
            return f"a list of {len(targs)} {_plural(targs[0], rng)}"
        return "a list [" + ", ".join(_describe(a, rng) for a in targs) + "]"
    if origin is list:
        return f"a list of {_plural(typing.get_args(tp)[0], rng)}"
    if origin is dict:
        return f"a mapping of names to {_plural(typing.get_args(tp)[1], rng)}"
    if dataclasses.is_dataclass(tp):
        return f"a mapping with keys {', '.join(f.name for f in dataclasses.fields(tp))}"
    return getattr(tp, "__name__", str(tp))


def _plural(tp: Any, rng: Range | None) -> str:
    text = _describe(tp, rng)
    for article in ("a ", "an "):
        if text.startswith(article):
            text = text[len(article) :]
            break
    replacements = {
        "finite number": "finite numbers",
        "number": "numbers",
        "integer": "integers",
        "string": "strings",
        "mapping": "mappings",
    }
    for old, new in replacements.items():
        if text.startswith(old):
            return new + text[len(old) :]
    return text


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _convert(
    tp: Any, value: Any, path: str, source: str | None, rng: Range | None, base: Any = None
) -> Any:
    """Check ``value`` against annotation ``tp`` and return the converted value.

    ``base`` is the field's default instance for a nested dataclass (partial mappings are
    merged onto it).
    """
    origin = typing.get_origin(tp)
    if origin is typing.Annotated:
        base, *extra = typing.get_args(tp)
        ranges = [e for e in extra if isinstance(e, Range)]
        return _convert(base, value, path, source, ranges[0] if ranges else rng)
    if tp is Any:
        return value

    def bad() -> typing.NoReturn:
        fail(path, f"expected {_describe(tp, rng)}, got {_short(value)}", source)

    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            bad()
        x = float(value)
        finite = math.isfinite(x) or (rng is not None and rng.inf and not math.isnan(x))
        if not finite or (rng is not None and not rng.contains(x)):
            bad()
        return x
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            bad()
        if rng is not None and not rng.contains(value):
            bad()
        return int(value)
    if tp is bool:
        if not isinstance(value, bool):
            bad()
        return value
    if tp is str:
        if not isinstance(value, str):
            bad()
        return value
    if origin is typing.Literal:
        if not any(value == a and type(value) is type(a) for a in typing.get_args(tp)):
            bad()
        return value
    if origin in (Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None:
            if type(None) in args:
                return None
            bad()
        options = [a for a in args if a is not type(None)]
        if len(options) == 1:  # ``X | None``: the error of X, with its own path
            return _convert(options[0], value, path, source, rng, base)
        classes = [a for a in options if dataclasses.is_dataclass(a)]
        if classes and len(classes) == len(options):
            return _convert_tagged([typing.cast(type, c) for c in classes], value, path, source)
        for option in options:
            try:
                return _convert(option, value, path, source, rng)
            except ConfigError:
                continue
        bad()
    if origin is tuple or origin is list:
        if not isinstance(value, list | tuple):
            bad()
        args = typing.get_args(tp)
        items: list[Any]
        if origin is list or (len(args) == 2 and args[1] is Ellipsis):
            items = [_convert(args[0], v, _join(path, i), source, rng) for i, v in enumerate(value)]
        else:
            if len(value) != len(args):
                bad()
            items = [
                _convert(a, v, _join(path, i), source, rng)
                for i, (a, v) in enumerate(zip(args, value, strict=True))
            ]
        return items if origin is list else tuple(items)
    if origin is dict:
        if not isinstance(value, Mapping):
            bad()
        _, value_type = typing.get_args(tp)
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                fail(_join(path, str(k)), "keys must be strings", source)
            out[k] = _convert(value_type, v, _join(path, k), source, rng)
        return out
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        if isinstance(value, tp):
            return value
        if isinstance(value, bool) and _has_switch(tp):
            value = {"enabled": value}
        return from_dict(tp, value, path, source, base=base)
    raise TypeError(f"schema: unsupported annotation {tp!r} at {path}")  # programming error


def _has_switch(cls: type) -> bool:
    """Whether dataclass ``cls`` has an ``enabled: bool`` field (``on``/``off`` shorthand)."""
    hints = typing.get_type_hints(cls)
    return any(f.name == "enabled" and hints[f.name] is bool for f in dataclasses.fields(cls))


def _preset(cls: type, data: Mapping[str, Any], path: str, source: str | None) -> Any:
    """The instance named by ``data["preset"]`` in ``cls.presets`` (``None``: no preset)."""
    presets = getattr(cls, "presets", None)
    if presets is None or "preset" not in data:
        return None
    name = data["preset"]
    if not isinstance(name, str) or name not in presets:
        fail(
            _join(path, "preset"), f"expected one of {sorted(presets)}, got {_short(name)}", source
        )
    return presets[name]


def _convert_tagged(classes: list[type], value: Any, path: str, source: str | None) -> Any:
    """Pick the dataclass whose ``type`` Literal matches ``value['type']``."""
    tags: dict[str, type] = {}
    for cls in classes:
        hints = typing.get_type_hints(cls, include_extras=True)
        tag = hints.get("type")
        if tag is None or typing.get_origin(tag) is not typing.Literal:
            raise TypeError(f"schema: {cls.__name__} needs a `type: Literal[...]` field")
        for t in typing.get_args(tag):
            tags[t] = cls
    for cls in classes:
        if isinstance(value, cls):
            return value
    if not isinstance(value, Mapping):
        fail(
            path, f"expected a mapping with a 'type' in {sorted(tags)}, got {_short(value)}", source
        )
    kind = value.get("type")
    if kind not in tags:
        fail(_join(path, "type"), f"expected one of {sorted(tags)}, got {_short(kind)}", source)
    return from_dict(tags[kind], value, path, source)


def from_dict(
    cls: type[T], data: Any, path: str = "", source: str | None = None, base: Any = None
) -> T:
    """Build dataclass ``cls`` from mapping ``data``, validating every field.

    Args:
        cls: A dataclass type whose fields carry type annotations.
        data: Mapping of field name to value; ``None`` means "all defaults".
        path: Dotted path of ``data`` in the enclosing document, used in messages.
        source: File the data came from, used in messages.
        base: Instance of ``cls`` giving the values of the keys missing from ``data``
            (default: the field defaults of ``cls``).

    Returns:
        The constructed (usually frozen) dataclass instance.

    Raises:
        ConfigError: Unknown key, missing required field, wrong type or out of range.
    """
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
        raise TypeError(f"from_dict needs a dataclass type, got {cls!r}")
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        fail(path, f"expected {_describe(cls)}, got {_short(data)}", source)
    preset = _preset(cls, data, path, source)
    if preset is not None:
        base = preset
        data = {k: v for k, v in data.items() if k != "preset"}
    hints = typing.get_type_hints(cls, include_extras=True)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in data:
        if key not in fields:
            valid = ", ".join(("preset", *fields) if hasattr(cls, "presets") else fields)
            fail(_join(path, str(key)), f"unknown key; valid keys: {valid}", source)
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        sub = _join(path, name)
        if name in data:
            default = _default(f) if base is None else getattr(base, name)
            kwargs[name] = _convert(hints[name], data[name], sub, source, None, default)
        elif base is not None:
            kwargs[name] = getattr(base, name)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            fail(sub, f"required field missing ({_describe(hints[name])})", source)
    try:
        obj = cls(**kwargs)
    except ConfigError as exc:  # a __post_init__ check: its path is relative to cls
        rel = "" if exc.path == "<root>" else exc.path
        where = _join(path, rel) if rel else path or "<root>"
        raise ConfigError(where, exc.rule, exc.source or source) from None
    except ParameterError as exc:
        raise ConfigError(_join(path, exc.name), exc.rule, source) from None
    check = getattr(obj, "_validate", None)
    if callable(check):
        try:
            check(path)
        except ConfigError as exc:
            if exc.source is None and source is not None:
                raise ConfigError(exc.path, exc.rule, source) from None
            raise
    return typing.cast(T, obj)


def _default(f: dataclasses.Field[Any]) -> Any:
    """The default instance of a nested dataclass field (``None`` if it has none)."""
    if f.default_factory is not dataclasses.MISSING:
        value = f.default_factory()
    else:
        value = None if f.default is dataclasses.MISSING else f.default
    return value if dataclasses.is_dataclass(value) and not isinstance(value, type) else None


def validate(obj: Any, path: str = "") -> None:
    """Check an already built configuration dataclass against its annotations.

    For dataclasses that must reject bad values also when built directly in code: call it
    from ``__post_init__``. Checks every field like :func:`from_dict` does (without
    converting; a nested dataclass field must hold an instance), then runs
    ``obj._validate(path)`` if defined.

    Raises:
        ConfigError: A field of the wrong type or out of range, naming ``path.field``.
    """
    if not dataclasses.is_dataclass(obj) or isinstance(obj, type):
        raise TypeError(f"validate needs a dataclass instance, got {obj!r}")
    hints = typing.get_type_hints(type(obj), include_extras=True)
    for f in dataclasses.fields(obj):
        if f.init:
            value = getattr(obj, f.name)
            sub = _join(path, f.name)
            converted = _convert(hints[f.name], value, sub, None, None)
            if dataclasses.is_dataclass(converted) and converted is not value:
                fail(sub, f"expected a {type(converted).__name__} instance, got {_short(value)}")
    check = getattr(obj, "_validate", None)
    if callable(check):
        check(path)


def to_dict(obj: Any) -> Any:
    """Plain-data form of a configuration (dataclasses -> dicts, tuples -> lists)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, list | tuple):
        return [to_dict(v) for v in obj]
    if isinstance(obj, Mapping):
        return {k: to_dict(v) for k, v in obj.items()}
    if hasattr(obj, "tolist"):
        return obj.tolist()
    return obj
