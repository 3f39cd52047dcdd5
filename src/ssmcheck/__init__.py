"""ssmcheck: NMPC planning and independent ISO/TS 15066 SSM verification for cobots."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("ssmcheck")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0.0.0+unknown"

__all__ = ["__version__"]
