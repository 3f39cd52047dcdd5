"""Hostile-input toolkit: confined paths, bounded reads, short excerpts, atomic writes.

Every reader and writer of ssmcheck goes through these (SECURITY.md has the threat model):

- :mod:`ssmcheck.io.paths` — ``confine``, ``confined_glob``, ``refuse_special``,
  ``project_roots``: a file named in a user's file stays in the project.
- :mod:`ssmcheck.io.limits` — ``limit``, ``read_bytes``, ``read_text``: every read bounded,
  limits documented and configurable (``SSMCHECK_LIMIT_<NAME>``).
- :mod:`ssmcheck.io.excerpt` — ``excerpt``, ``sanitize``: at most 40 printable characters of
  a user's file in any message.
- :mod:`ssmcheck.io.atomic` — ``write_atomic``: the one writer (unique temporary file in the
  target folder, ``O_EXCL``, ``fsync``, ``os.replace``).
"""

from ssmcheck.io.atomic import write_atomic
from ssmcheck.io.excerpt import EXCERPT_CHARS, excerpt, sanitize
from ssmcheck.io.limits import LIMITS, limit, read_bytes, read_text
from ssmcheck.io.paths import confine, confined_glob, project_roots, refuse_special

__all__ = [
    "EXCERPT_CHARS",
    "LIMITS",
    "confine",
    "confined_glob",
    "excerpt",
    "limit",
    "project_roots",
    "read_bytes",
    "read_text",
    "refuse_special",
    "sanitize",
    "write_atomic",
]
