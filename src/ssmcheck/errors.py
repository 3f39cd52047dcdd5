"""Exception hierarchy of ssmcheck and the exit codes the CLI maps them to.

Exit codes (as linters use them): 0 compliant/ok, 1 violation or incomplete,
2 usage or input error, 3 internal or solver error.
"""

from __future__ import annotations

from pathlib import Path

EXIT_OK = 0
EXIT_VIOLATION = 1
EXIT_INPUT = 2
EXIT_INTERNAL = 3
MAX_FIELD_CHARS = 40  # a field name may come from the user's file (a column, a joint name)


class SsmcheckError(Exception):
    """Root of every error ssmcheck raises on purpose."""

    exit_code: int = EXIT_INTERNAL


class InputError(SsmcheckError):
    """A file or argument the user gave is wrong; the message names file, field and fix.

    Rendered on one line as ``<file>: <field>: <problem> (<fix>)``. Every part is sanitised
    (control characters escaped, so a message is always one line); a ``field`` longer than
    :data:`MAX_FIELD_CHARS` is cut, since it may come from the user's file. Quote file content
    in ``problem`` only through :func:`ssmcheck.io.excerpt.excerpt`.
    """

    exit_code = EXIT_INPUT

    def __init__(
        self,
        problem: str,
        *,
        file: str | Path | None = None,
        field: str | None = None,
        fix: str | None = None,
    ) -> None:
        from ssmcheck.io.excerpt import sanitize

        if field is not None and len(field) > MAX_FIELD_CHARS:
            field = field[:MAX_FIELD_CHARS] + "…"
        self.file = None if file is None else sanitize(file)
        self.field = None if field is None else sanitize(field)
        self.problem = sanitize(problem)
        self.fix = None if fix is None else sanitize(fix)
        problem, fix, field = self.problem, self.fix, self.field
        parts = [p for p in (self.file, field) if p]
        text = ": ".join([*parts, problem])
        if fix:
            text += f" ({fix})"
        super().__init__(text)


class UsageError(InputError):
    """A command-line argument combination that cannot work."""


class RobotModelError(InputError):
    """The URDF, a robot name, a frame name or a limit override is unusable."""


class TrajectoryError(InputError):
    """A task trajectory file is malformed or inconsistent with the robot."""


class HumanTraceError(InputError):
    """A human motion file is malformed."""


class ProjectError(InputError):
    """The project file ``ssmcheck.yaml`` or a cell parameter file is invalid."""


class RunFileError(InputError):
    """A run file (Parquet) is unreadable, truncated or inconsistent with its inputs."""


class SolverError(SsmcheckError):
    """A numerical solver failed in a way that is not a recorded safe stop."""

    exit_code = EXIT_INTERNAL
