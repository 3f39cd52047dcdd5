"""ssmcheck: NMPC planning and independent ISO/TS 15066 SSM verification for cobots."""

from __future__ import annotations

__all__ = ["__version__"]


def __getattr__(name: str) -> str:
    """``__version__`` on first use: importlib.metadata costs ~50 ms at every start-up."""
    if name != "__version__":
        raise AttributeError(f"module 'ssmcheck' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:
        value = version("ssmcheck")
    except PackageNotFoundError:  # running from a source tree that was not installed
        value = "0.0.0+unknown"
    globals()["__version__"] = value
    return value
