"""Documentation cites only what is in the repository (issue 12: "SPEC §N" pointed nowhere)."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).parents[1]
TEXT = ("*.py", "*.md", "*.yml", "*.yaml", "*.sh", "*.toml")


def _files() -> list[Path]:
    skip = {".git", ".venv", ".ci", "__pycache__", ".pytest_cache", ".hypothesis"}
    return [
        p
        for pattern in TEXT
        for p in REPO.rglob(pattern)
        if not skip & set(p.relative_to(REPO).parts)
        and p.name not in ("HELPERS.md", "test_docs.py")
    ]


def _anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces -> -."""
    return re.sub(r"[^a-z0-9 _-]", "", heading.strip().lower()).replace(" ", "-")


def test_no_reference_to_a_spec_outside_the_repository():
    """No file cites "SPEC §N" (the specification is not part of the repository)."""
    offenders = [str(p.relative_to(REPO)) for p in _files() if "SPEC §" in p.read_text("utf-8")]
    assert offenders == []


def test_every_design_anchor_exists():
    """Each `docs/design.md#anchor` cited anywhere names a heading of docs/design.md."""
    design = (REPO / "docs" / "design.md").read_text("utf-8")
    anchors = {_anchor(line[3:]) for line in design.splitlines() if line.startswith("## ")}
    cited = {
        (str(p.relative_to(REPO)), a)
        for p in _files()
        for a in re.findall(r"docs/design\.md#([a-z0-9-]+)", p.read_text("utf-8"))
    }
    assert cited, "nothing cites docs/design.md"
    assert [c for c in cited if c[1] not in anchors] == []
    assert _anchor("Reports") == "reports" and _anchor("SSM bound (6)") == "ssm-bound-6"
