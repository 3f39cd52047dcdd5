"""Make ``python -m ssmcheck`` work like the ``ssmcheck`` console script."""

from ssmcheck.cli import main

main()
