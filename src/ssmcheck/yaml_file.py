"""Reading a user's YAML file with one-line errors (shared by every YAML input).

One loader for every YAML file ssmcheck reads (:class:`StrictLoader`): PyYAML's safe loader
(no object tags), but a key given twice is refused (PyYAML keeps the last one silently) and
exponent floats without a dot (``5e-2``) are floats as in YAML 1.2 (PyYAML's YAML 1.1 rules
make them strings). Reads are bounded (:mod:`ssmcheck.io.limits`).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from ssmcheck.errors import InputError, ProjectError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import read_text

__all__ = ["DuplicateKeyError", "StrictLoader", "load_yaml_text", "read_yaml"]


class StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicated mapping keys and reads ``5e-2`` as a float."""


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A mapping key given twice; ``key`` and ``first_line`` (1-based) of its first use."""

    def __init__(self, key: Any, first: yaml.Mark, again: yaml.Mark) -> None:
        super().__init__(None, None, f"duplicated key {excerpt(key)}", again)
        self.key = key
        self.first_line = first.line + 1


def _construct_mapping(loader: StrictLoader, node: yaml.MappingNode, deep: bool = False):
    seen: dict[Any, yaml.Mark] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            if key in seen:
                raise DuplicateKeyError(key, seen[key], key_node.start_mark)
            seen[key] = key_node.start_mark
        except TypeError:  # an unhashable key: the constructor reports it
            pass
    return loader.construct_mapping(node, deep=deep)


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
# YAML 1.2 core-schema floats that YAML 1.1 misses: an exponent without a dot (5e-2, 1E3).
StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$"),
    list("-+0123456789"),
)


def load_yaml_text(text: str) -> object:
    """Parse YAML text with :class:`StrictLoader` (raises ``yaml.YAMLError``)."""
    return yaml.load(text, Loader=StrictLoader)  # noqa: S506 - a SafeLoader subclass


def read_yaml(
    path: str | Path, *, error: type[InputError] = ProjectError, what: str = "file"
) -> object:
    """Load a YAML file; an unreadable file or a syntax error raises ``error`` naming the file
    (and the line of the syntax error), e.g. ``cannot read skeleton file (No such file ...)``.
    """
    path = Path(path)
    text = read_text(path, "yaml", error=error, what=what)
    try:
        return load_yaml_text(text)
    except DuplicateKeyError as failure:
        mark = failure.problem_mark
        raise error(
            f"duplicated key {excerpt(failure.key)} (first at line {failure.first_line}); "
            "YAML would keep only the last",
            file=path,
            field=f"line {mark.line + 1}",
            fix="keep one of them",
        ) from failure
    except yaml.YAMLError as failure:
        mark = getattr(failure, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else None
        raise error("invalid YAML", file=path, field=where, fix="fix the syntax") from failure
    except RecursionError as failure:  # deeply nested flow collections
        raise error("YAML nested too deeply", file=path, fix="flatten the document") from failure
