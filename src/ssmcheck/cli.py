"""The ``ssmcheck`` command line: assembles the sub-commands and maps errors to exit codes.

Each command group lives in ``ssmcheck.commands.<group>`` and only parses options and calls
one library function. Here, and only here, ssmcheck's exceptions become a one-line message on
stderr and an exit code (SPEC §8); anything unexpected is an internal error (exit 3).
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from ssmcheck import __version__
from ssmcheck.errors import EXIT_INTERNAL, SsmcheckError

app = typer.Typer(
    name="ssmcheck",
    help="Plan with the ISO/TS 15066 NMPC of Pupa & Secchi and verify every sample.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version_callback(value: bool) -> None:
    if value:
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


def _register() -> None:
    """Attach every command group found in ``ssmcheck.commands``."""
    import importlib
    import pkgutil

    import ssmcheck.commands as commands

    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        module = importlib.import_module(f"ssmcheck.commands.{info.name}")
        register = getattr(module, "register", None)
        if register is not None:
            register(app)


_register()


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
        code = app(standalone_mode=False)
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
