"""pytest plugin for mutation runs: a deterministic Hypothesis profile (``-p`` this module).

``derandomize`` makes every run draw the same examples, ``database=None`` stops a failure
found on one mutant from being replayed on the next (the outcome of a mutant must not depend
on the mutants run before it), and ``deadline=None`` keeps a slow, niced machine from
counting a timing as a kill.
"""

from hypothesis import settings

settings.register_profile("mutation", database=None, derandomize=True, deadline=None)
