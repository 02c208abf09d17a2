"""Every function docs/method.md names for an equation exists."""

import importlib
import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "method.md"


def _resolve(dotted: str) -> object:
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(dotted)


def test_every_named_function_exists():
    names = sorted(set(re.findall(r"`(wbcomp(?:\.\w+)+)`", DOC.read_text(encoding="utf-8"))))
    assert len(names) > 20
    missing = []
    for name in names:
        try:
            _resolve(name)
        except (ImportError, AttributeError) as exc:
            missing.append(f"{name}: {exc}")
    assert not missing, "docs/method.md names what does not exist:\n" + "\n".join(missing)


def test_every_equation_of_the_paper_has_a_row():
    text = DOC.read_text(encoding="utf-8")
    covered = set()
    for a, b in re.findall(r"^\| \((\d+)\)(?:–\((\d+)\))?", text, re.M):
        covered.update(range(int(a), int(b or a) + 1))
    assert covered >= set(range(1, 33))
