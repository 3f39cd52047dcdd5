"""The bundled example project: where it is in a wheel and in a source checkout.

The example (``ssmcheck.yaml``, ``trajectories/``, ``human_traces/``, ``reports/baseline.json``
and the CI recipes ``cli/``) keeps the repository's layout. A wheel carries it as package data
under ``ssmcheck/examples/`` (``force-include`` in ``pyproject.toml``), found through
:mod:`importlib.resources`; a source checkout or an editable install uses the repository root
itself, so the repository's own ``ssmcheck.yaml`` stays the one that is bundled.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from ssmcheck.errors import InputError

__all__ = ["EXAMPLE_FILES", "example_file", "example_root"]

PROJECT_FILE = "ssmcheck.yaml"
EXAMPLE_FILES = (PROJECT_FILE, "trajectories", "human_traces", "cli")
"""What the example folder holds (checked before it is used)."""


def _is_example(folder: Path) -> bool:
    return all((folder / name).exists() for name in EXAMPLE_FILES)


def example_root() -> Path:
    """The folder of the bundled example project (a real directory on disk).

    Raises:
        InputError: the installation carries no example (a broken or zipped install).
    """
    packaged = files("ssmcheck") / "examples"
    if isinstance(packaged, Path) and _is_example(packaged):
        return packaged
    checkout = Path(__file__).resolve().parents[2]  # src/ssmcheck/resources.py -> repository
    if _is_example(checkout) and (checkout / "pyproject.toml").is_file():
        return checkout
    raise InputError(
        "this installation of ssmcheck carries no bundled example project",
        file=str(packaged),
        fix="reinstall ssmcheck from its wheel or source (pip install --force-reinstall ssmcheck)",
    )


def example_file(relative: str) -> Path:
    """A file of the bundled example, e.g. ``example_file("cli/github-actions.yml")``."""
    path = example_root() / relative
    if not path.exists():
        raise InputError(
            "not part of the bundled example",
            file=str(path),
            fix=f"the example holds {', '.join(EXAMPLE_FILES)}",
        )
    return path
