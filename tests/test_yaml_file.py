"""ssmcheck.yaml_file.read_yaml: one-line errors naming file, line and fix."""

from __future__ import annotations

import pytest

from ssmcheck.errors import HumanTraceError, ProjectError
from ssmcheck.yaml_file import read_yaml


def test_reads_a_mapping(tmp_path):
    """A valid file gives its content."""
    path = tmp_path / "a.yaml"
    path.write_text("a: 1\nb: [2, 3]\n")
    assert read_yaml(path) == {"a": 1, "b": [2, 3]}


def test_syntax_error_names_the_line(tmp_path):
    """An unclosed bracket on line 2: '<file>: line 2: invalid YAML (fix the syntax)'."""
    path = tmp_path / "bad.yaml"
    path.write_text("a: 1\nb: [2, 3\n")
    with pytest.raises(HumanTraceError) as info:
        read_yaml(path, error=HumanTraceError, what="skeleton file")
    assert str(info.value).startswith(f"{path}: line ")
    assert str(info.value).endswith("invalid YAML (fix the syntax)")


def test_missing_file_names_what_it_is(tmp_path):
    """A missing file: 'cannot read <what> (No such file or directory) (check the path)'."""
    path = tmp_path / "nope.yaml"
    with pytest.raises(ProjectError, match=r"nope\.yaml: cannot read transform file \(No such"):
        read_yaml(path, what="transform file")


def test_duplicate_key_is_refused_naming_both_lines(tmp_path):
    """Issue 11: ``robot:`` twice is refused (PyYAML would keep the last one silently)."""
    path = tmp_path / "ssmcheck.yaml"
    path.write_text("robot: panda\nscenarios: []\nrobot: ur10\n")
    with pytest.raises(ProjectError) as info:
        read_yaml(path)
    assert str(info.value) == (
        f"{path}: line 3: duplicated key 'robot' (first at line 1); YAML would keep only the "
        "last (keep one of them)"
    )


def test_exponent_without_a_dot_is_a_float(tmp_path):
    """Issue 11: ``5e-2`` and ``1E3`` are floats as in YAML 1.2; quoted they stay strings."""
    path = tmp_path / "a.yaml"
    path.write_text("a: 5e-2\nb: -1E3\nc: '5e-2'\nd: 12\n")
    assert read_yaml(path) == {"a": 0.05, "b": -1000.0, "c": "5e-2", "d": 12}
