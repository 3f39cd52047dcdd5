"""``ssmcheck init``: scaffold a cell repository that ``ssmcheck check`` and CI can run.

The folder gets a commented ``ssmcheck.yaml`` (``ssmcheck/templates/ssmcheck.yaml``), one task
trajectory and two recorded humans from the bundled example (nobody in the cell; a person
hindering the elbow), and the CI workflow (GitHub Actions or GitLab CI, from ``cli/``) pinned
to the running ssmcheck version. Nothing that exists is overwritten unless ``overwrite`` is
set; every target is checked before the first file is written.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

from ssmcheck.errors import UsageError
from ssmcheck.resources import PROJECT_FILE, example_file

__all__ = ["CI_TARGETS", "ScaffoldFile", "plan_scaffold", "scaffold_cell"]

CI_TARGETS: dict[str, tuple[str, str]] = {
    "github": ("cli/github-actions.yml", ".github/workflows/ssmcheck.yml"),
    "gitlab": ("cli/gitlab-ci.yml", ".gitlab-ci.yml"),
}
"""CI system → (recipe in the bundled example, where it goes in the cell repository)."""

EXAMPLE_COPIES = (
    "trajectories/reel_insertion_panda.yaml",
    "human_traces/nobody.csv",
    "human_traces/elbow_hinder.csv",
)
"""Files of the bundled example copied into a new cell repository (same relative path)."""

GITIGNORE = "# written by ssmcheck check/gate; only the baseline is committed\n"
GITIGNORE += "/reports/*\n!/reports/baseline.json\n/.cache/\n"
PINNED = "ssmcheck==0.1.0"  # the pin written in cli/*.yml; replaced by the running version


@dataclass(frozen=True)
class ScaffoldFile:
    """One file ``init`` writes: its path in the new repository and its content."""

    relative: str
    content: bytes


def _recipe(source: str) -> bytes:
    from ssmcheck import __version__

    text = example_file(source).read_text(encoding="utf-8")
    if PINNED not in text:
        raise UsageError(  # the bundled recipe and this module disagree: a packaging bug
            f"the bundled recipe does not pin '{PINNED}'",
            file=source,
            fix="reinstall ssmcheck",
        )
    if "+" not in __version__:  # a released version: pin exactly what is running
        text = text.replace(PINNED, f"ssmcheck=={__version__}")
    return text.encode("utf-8")


def plan_scaffold(ci: str = "github") -> list[ScaffoldFile]:
    """The files of a new cell repository (nothing written).

    Args:
        ci: ``github``, ``gitlab``, ``both`` or ``none``: which CI workflow to add.
    """
    if ci not in (*CI_TARGETS, "both", "none"):
        raise UsageError(
            f"unknown CI system '{ci}'", field="--ci", fix="use github, gitlab, both or none"
        )
    template = files("ssmcheck") / "templates" / PROJECT_FILE
    out = [ScaffoldFile(PROJECT_FILE, template.read_bytes())]
    out += [ScaffoldFile(name, example_file(name).read_bytes()) for name in EXAMPLE_COPIES]
    for system, (source, target) in CI_TARGETS.items():
        if ci in (system, "both"):
            out.append(ScaffoldFile(target, _recipe(source)))
    out.append(ScaffoldFile(".gitignore", GITIGNORE.encode("utf-8")))
    return out


def scaffold_cell(folder: Path, ci: str = "github", overwrite: bool = False) -> list[Path]:
    """Write a new cell repository into ``folder`` (created if missing).

    A ``.gitignore`` that exists is left alone (it is the user's); any other existing target is
    an error unless ``overwrite``.

    Returns:
        The paths written, in order.

    Raises:
        UsageError: ``folder`` is a file, a target exists (and not ``overwrite``) or ``ci``
            is unknown.
        OutputError: a file cannot be written.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise UsageError("not a folder", file=folder, fix="give a folder to create the cell in")
    plan = [f for f in plan_scaffold(ci) if f.relative != ".gitignore"]
    if not (folder / ".gitignore").exists():
        plan += [f for f in plan_scaffold("none") if f.relative == ".gitignore"]
    if not overwrite:
        for item in plan:
            if (folder / item.relative).exists():
                raise UsageError(
                    "exists already",
                    file=folder / item.relative,
                    fix="init another folder, or pass --force to overwrite the scaffold's files",
                )
    from ssmcheck.io.atomic import write_atomic

    return [write_atomic(folder / f.relative, f.content, field="DIR", mkdir=True) for f in plan]
