"""The reference table of every configuration field: path, type, default, unit, source.

The table is read from the configuration dataclasses themselves — the task file's
:class:`~wbcomp.runner.task.TaskConfig` and the ``controller.config`` of each built-in
controller — so it cannot drift from the code: the type from the annotation (with its
range), the default from the field, the unit and the source from the class docstring's
``Attributes:`` entry (``bandwidth: [Hz] ...``; the source where the entry labels one:
the paper, the public BHR code base, identified, wbcomp's estimate, or not in the paper).
``wbcomp config --markdown`` prints it; ``docs/configuration.md`` holds it.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re
import types
import typing
from collections.abc import Iterator
from typing import Any

from ..config import _describe

__all__ = ["ROOTS", "FieldRow", "field_rows", "markdown", "root"]

#: Section name -> "module:class" of its root configuration dataclass.
ROOTS: dict[str, str] = {
    "task file": "wbcomp.runner.task:TaskConfig",
    "controller.config of walking": "wbcomp.walking.controller_config:WalkingControllerConfig",
    "controller.config of arm_compliance": (
        "wbcomp.falling.controller_config:ArmComplianceControllerConfig"
    ),
    "controller.config of fall_protection": "wbcomp.falling.controller_config:FallProtectionConfig",
    "controller.config of hold": "wbcomp.runner.hold:HoldConfig",
}

#: Source label -> pattern of a docstring entry that names it.
_SOURCES: tuple[tuple[str, re.Pattern[str]], ...] = (
    ("BHR code base", re.compile(r"\bcode base\b", re.I)),
    ("identified", re.compile(r"\bidentified (on|from)\b", re.I)),
    ("not in the paper", re.compile(r"\bnot in the paper\b", re.I)),
    ("wbcomp's estimate", re.compile(r"\bwbcomp's (own )?estimates?\b", re.I)),
    ("wbcomp's choice", re.compile(r"\bwbcomp's (choice|reading)\b", re.I)),
    ("robot model", re.compile(r"\bthe robot model\b", re.I)),
    (
        "paper",
        re.compile(
            r"\(the paper\)|\bTable I\b|\bthe paper[:,]|\bfrom the paper\b"
            r"|\bthe paper's (value|values|clamps?)\b",
            re.I,
        ),
    ),
)

_UNIT = re.compile(r"^\[([^\]]+)\]|\[([^\]]+)\]\.?$")


@dataclasses.dataclass(frozen=True)
class FieldRow:
    """One row of the reference: a leaf field of a configuration dataclass."""

    path: str
    type: str
    default: str
    unit: str
    source: str


def _attribute_docs(cls: type) -> dict[str, str]:
    """``Attributes:`` entries of a Google-style class docstring: name -> text."""
    doc = inspect.getdoc(cls) or ""
    lines = doc.splitlines()
    out: dict[str, str] = {}
    inside, name = False, ""
    for line in lines:
        if line.strip() == "Attributes:":
            inside = True
            continue
        if not inside:
            continue
        if line and not line.startswith(" "):
            break
        match = re.match(r"^ {4}(\w+):\s*(.*)$", line)
        if match:
            name = match.group(1)
            out[name] = match.group(2)
        elif name and line.strip():
            out[name] += " " + line.strip()
    return out


def _type_text(tp: Any) -> str:
    text = _describe(tp)
    for article in ("a ", "an "):
        if text.startswith(article):
            text = text[len(article) :]
    text = text.replace("finite number", "float")
    return re.sub(r"\bnumber(s?) (\S+ \S+ or inf)\b", r"float\1 \2", text)


def _default_value(f: dataclasses.Field[Any]) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return dataclasses.MISSING


def _nested(tp: Any) -> type | None:
    """The dataclass a field's annotation holds directly (``X`` or ``X | None``), if any."""
    if typing.get_origin(tp) is typing.Annotated:
        tp = typing.get_args(tp)[0]
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return tp
    args = [a for a in typing.get_args(tp) if a is not type(None)]
    if len(args) == 1 and dataclasses.is_dataclass(args[0]) and isinstance(args[0], type):
        return args[0]
    return None


def _items(tp: Any) -> tuple[str, list[type]]:
    """Dataclasses a list (``"[]"``) or mapping (``".<name>"``) field holds, if any."""
    if typing.get_origin(tp) is typing.Annotated:
        tp = typing.get_args(tp)[0]
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
        suffix, item = "[]", args[0]
    elif origin is dict:
        suffix, item = ".<name>", args[1]
    else:
        return "", []
    members = (
        typing.get_args(item)
        if typing.get_origin(item) in (typing.Union, types.UnionType)
        else (item,)
    )
    classes = [m for m in members if dataclasses.is_dataclass(m) and isinstance(m, type)]
    return (suffix, classes) if classes and len(classes) == len(members) else ("", [])


def _leaf(path: str, tp: Any, value: Any, doc: str) -> FieldRow:
    unit = _UNIT.search(doc)
    found = [(m.start(), label) for label, pat in _SOURCES if (m := pat.search(doc))]
    source = min(found)[1] if found else ""
    default = "(required)" if value is dataclasses.MISSING else repr(value)
    if len(default) > 60:
        default = default[:57] + "..."
    shown = (unit.group(1) or unit.group(2)) if unit else ""
    return FieldRow(path, _type_text(tp), default, shown, source)


def field_rows(cls: type, prefix: str = "") -> Iterator[FieldRow]:
    """Leaf fields of ``cls``, depth first, with dotted paths under ``prefix``."""
    hints = typing.get_type_hints(cls, include_extras=True)
    docs = _attribute_docs(cls)
    for f in dataclasses.fields(cls):
        path = f"{prefix}{f.name}"
        tp = hints[f.name]
        value = _default_value(f)
        nested = _nested(tp)
        if nested is not None and (value is None or dataclasses.is_dataclass(value)):
            if value is None:
                yield _leaf(path, tp, value, docs.get(f.name, ""))
            yield from field_rows(nested, f"{path}.")
            continue
        yield _leaf(path, tp, value, docs.get(f.name, ""))
        suffix, classes = _items(tp)
        for item in classes:
            kind = _kind(item)
            yield from field_rows(item, f"{path}{suffix}{f' ({kind})' if kind else ''}.")


def _kind(cls: type) -> str:
    """The ``type`` tag of a tagged dataclass (``"push"``), or ``""``."""
    for f in dataclasses.fields(cls):
        if f.name == "type" and isinstance(f.default, str):
            return f"type: {f.default}"
    return ""


def root(target: str) -> type:
    """The dataclass ``"module:class"`` names."""
    module, attr = target.split(":")
    cls = getattr(importlib.import_module(module), attr)
    if not (dataclasses.is_dataclass(cls) and isinstance(cls, type)):
        raise TypeError(f"{target} is not a dataclass")
    return cls


def _cell(text: str) -> str:
    return text.replace("|", "\\|") if text else ""


def markdown() -> str:
    """The whole reference as Markdown: one table per section of :data:`ROOTS`."""
    out = [
        "# Configuration reference",
        "",
        "Every field of a task file and of each built-in controller's `controller.config`,",
        "with its type, default and unit, and the source of the default where the field's",
        'docstring labels one: *paper* ("(the paper)", "Table I"), *BHR code base*,',
        "*identified*, *robot model*, *wbcomp's estimate* or *wbcomp's choice*, or *not in the",
        "paper* (an addition of wbcomp's);",
        "blank where the docstring gives no label. Generated by `wbcomp config --markdown` from",
        "the configuration dataclasses; a test keeps this file equal to that output.",
    ]
    for section, target in ROOTS.items():
        out += [
            "",
            f"## {section}",
            "",
            "| field | type | default | unit | source |",
            "|---|---|---|---|---|",
        ]
        for row in field_rows(root(target)):
            cells = (f"`{row.path}`", row.type, f"`{row.default}`", row.unit, row.source)
            out.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(out) + "\n"
