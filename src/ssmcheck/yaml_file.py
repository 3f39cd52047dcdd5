"""Reading a user's YAML file with one-line errors (shared by every YAML input)."""

from __future__ import annotations

from pathlib import Path

import yaml

from ssmcheck.errors import InputError, ProjectError


def read_yaml(
    path: str | Path, *, error: type[InputError] = ProjectError, what: str = "file"
) -> object:
    """Load a YAML file; an unreadable file or a syntax error raises ``error`` naming the file
    (and the line of the syntax error), e.g. ``cannot read skeleton file (No such file ...)``.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as failure:
        raise error(
            f"cannot read {what} ({failure.strerror})", file=path, fix="check the path"
        ) from failure
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as failure:
        mark = getattr(failure, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else None
        raise error("invalid YAML", file=path, field=where, fix="fix the syntax") from failure
