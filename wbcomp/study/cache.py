"""The on-disk store of cell results, keyed by a hash of the resolved task.

A cell's key is the SHA-256 of its resolved :class:`~wbcomp.runner.task.TaskConfig` as a
canonical dict (sorted keys, compact JSON) together with the wbcomp version: two cells
that run the same task (whatever study, axis or spelling produced it) share one result,
and a changed field, or a new wbcomp version, gives a new key. Each result is one small
JSON file, ``<folder>/<key[:2]>/<key>.json``, written atomically, so an interrupted study
keeps every cell it finished and a rerun or a grown study runs only the new cells.

A record holds the run's metrics (or the error that stopped it: type and message), the
wall time of the whole cell [s] and whether it was the first cell its worker ran (that
one also paid the imports and the compiled kernels' loading).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from .._version import __version__
from ..runner.faults import _atomic_write
from ..runner.task import TaskConfig

__all__ = ["ResultCache", "cell_key"]


def cell_key(task: TaskConfig) -> str:
    """Hex SHA-256 of the resolved task (canonical JSON) and the wbcomp version."""
    payload = {"task": task.to_dict(), "wbcomp": __version__}
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


class ResultCache:
    """Cell results on disk.

    Args:
        folder: Where the records live (created on the first write).
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)

    def path(self, key: str) -> Path:
        """File of the record ``key``."""
        return self.folder / key[:2] / f"{key}.json"

    def get(self, key: str) -> dict[str, Any] | None:
        """The record of ``key``, or ``None`` if it was never stored (or is unreadable)."""
        try:
            record = json.loads(self.path(key).read_text())
        except (OSError, ValueError):
            return None
        return record if isinstance(record, dict) else None

    def __contains__(self, key: str) -> bool:
        return self.get(key) is not None

    def put(self, key: str, record: Mapping[str, Any]) -> None:
        """Store ``record`` under ``key`` (atomically: a temporary file, then a rename)."""
        path = self.path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        _atomic_write(path, json.dumps(dict(record), sort_keys=True, allow_nan=False) + "\n")

    def keys(self) -> Iterator[str]:
        """Keys of every stored record."""
        if self.folder.is_dir():
            for path in sorted(self.folder.glob("??/*.json")):
                yield path.stem
