"""The reference table of every configuration field: path, type, default, unit, source.

The table is read from the configuration dataclasses themselves — the task file's
:class:`~wbcomp.runner.task.TaskConfig` and the ``controller.config`` of each built-in
controller — so it cannot drift from the code: the type from the annotation (with its
range), the default from the field (or from the default instance a nested field holds),
the unit from the class docstring's ``Attributes:`` entry (``bandwidth: [Hz] ...``).

The source of each default comes from ``config_sources.yaml`` next to this module: one
line per field, keyed by its dotted path in the table (see the file's header for the
labels: the paper with its equation, table or section, the public BHR code base,
identified, the robot description, a physical constant, wbcomp's estimate or wbcomp's
choice). :func:`source_problems` lists every field without a valid label and every line
that labels no field; a test keeps that list empty. ``wbcomp config --markdown`` prints
the table; ``docs/configuration.md`` holds it.
"""

from __future__ import annotations

import dataclasses
import functools
import importlib
import inspect
import re
import types
import typing
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import yaml

from ..config import _describe

__all__ = [
    "ROOTS",
    "SOURCES_FILE",
    "SOURCE_KINDS",
    "FieldRow",
    "field_rows",
    "label_problem",
    "labelled_rows",
    "markdown",
    "root",
    "source_problems",
]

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

#: The file giving the source of every field's default (section -> dotted path -> label).
SOURCES_FILE = Path(__file__).with_name("config_sources.yaml")

#: The kinds a source label starts with (a ``paper`` label must name where: Eq./Table/...).
SOURCE_KINDS: tuple[str, ...] = (
    "paper",
    "BHR code base",
    "identified",
    "robot description",
    "physical constant",
    "wbcomp's estimate",
    "wbcomp's choice",
)

_PAPER_REFERENCE = re.compile(r"\b(Eqs?\.|Table|Sec\.|Figs?\.)")

_UNIT = re.compile(r"^\[([^\]]+)\]|\[([^\]]+)\]\.?$")
#: A unit that depends on the axis: ``[N/m] or [N·m/rad]``.
_UNITS = re.compile(r"\[([^\]]+)\] or \[([^\]]+)\]")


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
    either = _UNITS.search(doc)
    unit = _UNIT.search(doc)
    if either:
        shown = f"{either.group(1)} or {either.group(2)}"
    else:
        shown = (unit.group(1) or unit.group(2)) if unit else ""
    default = "(required)" if value is dataclasses.MISSING else repr(value)
    if len(default) > 60:
        default = default[:57] + "..."
    return FieldRow(path, _type_text(tp), default, shown, "")


def field_rows(cls: type, prefix: str = "", instance: Any = None) -> Iterator[FieldRow]:
    """Leaf fields of ``cls``, depth first, with dotted paths under ``prefix``.

    The defaults are those of ``instance`` when given (the default instance a nested
    field holds: ``ankle_compliance.z`` is the ``ankle_z`` axis, not the bare class).
    """
    hints = typing.get_type_hints(cls, include_extras=True)
    docs = _attribute_docs(cls)
    for f in dataclasses.fields(cls):
        path = f"{prefix}{f.name}"
        tp = hints[f.name]
        value = _default_value(f) if instance is None else getattr(instance, f.name)
        nested = _nested(tp)
        if nested is not None and (value is None or dataclasses.is_dataclass(value)):
            if value is None:
                yield _leaf(path, tp, value, docs.get(f.name, ""))
                yield from field_rows(nested, f"{path}.")
            else:
                yield from field_rows(type(value), f"{path}.", value)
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


class _UniqueKeys(yaml.SafeLoader):
    """A YAML loader refusing a key given twice (two labels of one field after a merge)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        keys = [self.construct_object(k, deep=deep) for k, _ in node.value]
        twice = sorted({str(k) for k in keys if keys.count(k) > 1})
        if twice:
            raise ValueError(f"{SOURCES_FILE.name}: labelled twice: {', '.join(twice)}")
        return super().construct_mapping(node, deep=deep)


@functools.lru_cache(maxsize=1)
def _sources_file() -> dict[str, dict[str, str]]:
    data = yaml.load(SOURCES_FILE.read_text(encoding="utf-8"), Loader=_UniqueKeys)
    return {str(k): {str(p): str(v) for p, v in (d or {}).items()} for k, d in data.items()}


def _pattern(key: str) -> re.Pattern[str]:
    """A source key as a regular expression (``*``: one segment that is not the last)."""
    parts = key.split(".")
    body = [r"[^.]+" if p == "*" else re.escape(p) for p in parts[:-1]]
    return re.compile(r"\.".join([*body, re.escape(parts[-1])]))


def _lookup(path: str, labels: Mapping[str, str]) -> tuple[str, list[str]]:
    """The label of ``path`` and the keys that gave it (exact key, else the patterns)."""
    if path in labels:
        return labels[path], [path]
    keys = [k for k in labels if "*" in k and _pattern(k).fullmatch(path)]
    return (labels[keys[0]] if len(keys) == 1 else ""), keys


def label_problem(label: str) -> str:
    """Why ``label`` is not a valid source label (``""``: it is)."""
    kind = next((k for k in SOURCE_KINDS if re.match(re.escape(k) + "($|:| )", label)), None)
    if kind is None:
        return f"label {label!r} starts with none of {', '.join(SOURCE_KINDS)}"
    if kind == "paper" and not _PAPER_REFERENCE.search(label):
        return f"paper label {label!r} names no Eq., Table, Sec. or Fig."
    return ""


def labelled_rows(
    section: str, sources: Mapping[str, Mapping[str, str]] | None = None
) -> list[FieldRow]:
    """The rows of ``section`` of :data:`ROOTS`, each with its source label (or ``""``)."""
    labels = (_sources_file() if sources is None else sources).get(section, {})
    rows = field_rows(root(ROOTS[section]))
    return [dataclasses.replace(r, source=_lookup(r.path, labels)[0]) for r in rows]


def source_problems(
    roots: Mapping[str, str | type] | None = None,
    sources: Mapping[str, Mapping[str, str]] | None = None,
) -> list[str]:
    """Every field without a valid source label and every label line no field uses.

    Args:
        roots: Section -> ``"module:class"`` or the class (default :data:`ROOTS`).
        sources: Section -> dotted path -> label (default: :data:`SOURCES_FILE`).
    """
    roots = dict(ROOTS) if roots is None else roots
    sources = _sources_file() if sources is None else sources
    problems = [f"{s}: section of no root" for s in sources if s not in roots]
    for section, target in roots.items():
        labels = sources.get(section, {})
        used: set[str] = set()
        cls = target if isinstance(target, type) else root(target)
        for row in field_rows(cls):
            label, keys = _lookup(row.path, labels)
            used.update(keys)
            if len(keys) > 1:
                problems.append(f"{section}: {row.path}: matched by {', '.join(keys)}")
            elif not label:
                problems.append(f"{section}: {row.path}: no source label")
            elif why := label_problem(label):
                problems.append(f"{section}: {row.path}: {why}")
        problems += [f"{section}: {k}: labels no field" for k in labels if k not in used]
    return problems


def _cell(text: str) -> str:
    return text.replace("|", "\\|") if text else ""


def markdown() -> str:
    """The whole reference as Markdown: one table per section of :data:`ROOTS`."""
    out = [
        "# Configuration reference",
        "",
        "Every field of a task file and of each built-in controller's `controller.config`,",
        "with its type, default and unit, and the source of its default: *paper* (with the",
        "equation, table or section), *BHR code base* (the public code base of the BHR robot",
        "line, not the paper), *identified* (`wbcomp identify`), *robot description* (a figure",
        "of the robot, cited in its README), *physical constant*, *wbcomp's estimate* (a number",
        "wbcomp set, its reasoning in the field's docstring where it needs one) or *wbcomp's",
        "choice* (a switch, mode, name, solver setting or test default). Generated by",
        "`wbcomp config --markdown` from the configuration dataclasses and",
        "`wbcomp/runner/config_sources.yaml`; a test keeps this file equal to that output and",
        "every field labelled.",
    ]
    for section in ROOTS:
        out += [
            "",
            f"## {section}",
            "",
            "| field | type | default | unit | source |",
            "|---|---|---|---|---|",
        ]
        for row in labelled_rows(section):
            cells = (f"`{row.path}`", row.type, f"`{row.default}`", row.unit, row.source)
            out.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    return "\n".join(out) + "\n"
