"""The ``wbcomp`` command line.

Sub-commands live in their own modules and are imported only when invoked, so
``wbcomp --version`` stays instant and one broken command never breaks the others.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from typing import Any

import click

from .._version import __version__
from ..exceptions import WbcompError

#: Sub-command name -> "module:attribute" of its click command.
COMMANDS: dict[str, str] = {
    "bench": "wbcomp.cli.bench:bench",
    "compare": "wbcomp.cli.compare:compare",
    "config": "wbcomp.cli.config:config",
    "faults": "wbcomp.cli.faults:faults",
    "gains": "wbcomp.cli.gains:gains",
    "identify": "wbcomp.cli.identify:identify",
    "list": "wbcomp.cli.run:list_tasks",
    "plot": "wbcomp.cli.plot:plot",
    "report": "wbcomp.cli.report:report",
    "robot": "wbcomp.cli.robot:robot",
    "run": "wbcomp.cli.run:run",
    "study": "wbcomp.cli.study:study",
}


class LazyGroup(click.Group):
    """A click group that imports each sub-command on first use."""

    def __init__(self, *args: Any, lazy: dict[str, str], **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._lazy = lazy

    def list_commands(self, ctx: click.Context) -> list[str]:
        """Names of the sub-commands whose modules are installed."""
        return sorted(set(super().list_commands(ctx)) | self._available())

    def _available(self) -> set[str]:
        names = set()
        for name, target in self._lazy.items():
            module = target.split(":")[0]
            if importlib.util.find_spec(module) is not None:
                names.add(name)
        return names

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        """Import and return the sub-command ``cmd_name``."""
        if cmd_name in self._lazy and cmd_name in self._available():
            module_name, attr = self._lazy[cmd_name].split(":")
            command = getattr(importlib.import_module(module_name), attr)
            if not isinstance(command, click.Command):
                raise TypeError(f"{self._lazy[cmd_name]} is not a click command")
            return command
        return super().get_command(ctx, cmd_name)


@click.group(cls=LazyGroup, lazy=COMMANDS, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", "-V", prog_name="wbcomp")
def cli() -> None:
    """Whole-body compliance control for position-controlled humanoids."""


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``wbcomp`` console script.

    Library errors (bad task files, unknown names, invalid parameters) are printed as a
    single line on standard error and exit with status 2, without a traceback.
    """
    try:
        status = cli.main(args=argv, prog_name="wbcomp", standalone_mode=False)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        click.echo("Aborted.", err=True)
        sys.exit(1)
    except WbcompError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(2)
    # Without standalone mode, click returns a sub-command's ``ctx.exit(n)`` status.
    if isinstance(status, int) and status != 0:
        sys.exit(status)
