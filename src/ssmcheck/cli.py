"""The ``ssmcheck`` command line: the declared commands, loaded on use, and the exit codes.

Every command is declared in :data:`COMMANDS` (name → module of ``ssmcheck.commands`` and
the one-line help shown by ``ssmcheck --help``). A command's module is imported only when that
command runs or shows its own help, so ``ssmcheck --help``, ``--version``, ``init`` and a
``check`` without a project file never import numpy, scipy, casadi or pinocchio; the
modules themselves import the library inside their command functions. A module exposes
``register(app)``, which adds its commands to a Typer app.

Here, and only here, ssmcheck's exceptions become a one-line message on stderr and an exit
code (see ``docs/design.md#reports``); anything unexpected is an internal error (exit 3).
"""

from __future__ import annotations

import sys
from difflib import get_close_matches
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

from ssmcheck.errors import EXIT_INTERNAL, SsmcheckError

COMMANDS: dict[str, tuple[str, str]] = {
    "init": ("init", "Scaffold a cell repository (project file, trajectory, CI)."),
    "check": ("check", "Simulate and verify every scenario of a project."),
    "gate": ("check", "check, then compare execution times with the baseline."),
    "demo": ("check", "Run the bundled example project (Panda reel insertion)."),
    "sweep": ("sweep", "A settings grid over a project's scenarios, on Dask."),
    "simulate": ("simulate", "One closed-loop run against a recorded human."),
    "verify": ("verify", "Independently verify a run file."),
    "trajectory": ("trajectory", "Task trajectories (path + nominal timing)."),
    "human": ("human", "Recorded human motion: inspect, convert."),
    "robot": ("robot", "Inspect robot models: named robots or URDF files."),
}
"""Command name → (module in ``ssmcheck.commands``, one-line help for ``ssmcheck --help``)."""


class _DeclaredCommands(TyperGroup):
    """A command group that lists :data:`COMMANDS` without importing them.

    ``ssmcheck --help`` shows the declared one-line helps; a command's module is imported
    when the command is resolved to run (or to show its own ``--help``).
    """

    _listing = False

    def list_commands(self, ctx: Any) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        if cmd_name in self.commands:
            return self.commands[cmd_name]
        if cmd_name not in COMMANDS:
            return None
        if self._listing:  # the root help only needs the name and the line of help
            return typer.core.TyperCommand(cmd_name, short_help=COMMANDS[cmd_name][1])
        self.commands.update(load_commands(COMMANDS[cmd_name][0]))
        return self.commands.get(cmd_name)

    def format_help(self, ctx: Any, formatter: Any) -> None:
        self._listing = True
        try:
            super().format_help(ctx, formatter)
        finally:
            self._listing = False

    def resolve_command(self, ctx: Any, args: list[str]) -> Any:
        try:
            return super().resolve_command(ctx, args)
        except typer.core._click.exceptions.UsageError as error:
            matches = get_close_matches(args[0], list(COMMANDS)) if args else []
            if matches and "Did you mean" not in error.message:
                error.message = f"{error.message.rstrip('.')}. Did you mean '{matches[0]}'?"
            raise


def load_commands(module_name: str) -> dict[str, Any]:
    """Import ``ssmcheck.commands.<module_name>`` and return its click commands by name."""
    import importlib

    module = importlib.import_module(f"ssmcheck.commands.{module_name}")
    holder = typer.Typer(rich_markup_mode=None)
    module.register(holder)
    group = typer.main.get_group(holder)
    return dict(group.commands)


app = typer.Typer(
    name="ssmcheck",
    cls=_DeclaredCommands,
    help="Plan with the ISO/TS 15066 NMPC of Pupa & Secchi and verify every sample.",
    epilog="Start with `ssmcheck init mycell` or `ssmcheck demo`.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # plain help: brackets such as [m] or [s] are printed as written
    add_completion=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version_callback(value: bool) -> None:
    if value:
        from ssmcheck import __version__

        typer.echo(f"ssmcheck {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version_callback, is_eager=True, help="Print version."),
    ] = False,
) -> None:
    """Offline NMPC planner and ISO/TS 15066 speed-and-separation verifier."""


def _usage_line(error: Exception) -> str:
    """A command-line parser error on one line: the problem and where to find help."""
    from ssmcheck.io.excerpt import sanitize

    format_message = getattr(error, "format_message", None)
    message = format_message() if callable(format_message) else str(error)
    ctx = getattr(error, "ctx", None)
    command = getattr(ctx, "command_path", None) or "ssmcheck"
    return sanitize(f"{message} (see '{command} --help')")


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    """Warnings as ``warning: <message>``, without the Python source line."""
    from ssmcheck.io.excerpt import sanitize

    return f"warning: {sanitize(message)}\n"


def main() -> None:
    """Console-script entry point: run the app, turn errors into exit codes."""
    import warnings

    warnings.formatwarning = _one_line_warning
    try:
        # Without standalone mode, click returns (not raises) the code of typer.Exit.
        code = app(prog_name="ssmcheck", standalone_mode=False)
    except SsmcheckError as error:
        typer.echo(f"error: {error}", err=True)
        sys.exit(error.exit_code)
    except typer.Exit as done:
        sys.exit(done.exit_code)
    except typer.Abort:
        typer.echo("aborted", err=True)
        sys.exit(130)
    except Exception as error:  # noqa: BLE001 - the last line of defence: no traceback
        # Usage errors of the command-line parser (click, vendored by recent typer) know how
        # to show themselves and carry their exit code (2).
        show = getattr(error, "show", None)
        if callable(show) and isinstance(getattr(error, "exit_code", None), int):
            typer.echo(f"error: {_usage_line(error)}", err=True)
            sys.exit(error.exit_code)
        typer.echo(f"internal error: {type(error).__name__}: {error}", err=True)
        sys.exit(EXIT_INTERNAL)
    sys.exit(code if isinstance(code, int) else 0)
