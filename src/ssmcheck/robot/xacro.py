"""Robot descriptions written in xacro, expanded to URDF with ``xacrodoc`` (no ROS needed).

``load_robot("arm.urdf.xacro")`` expands the file here and builds the model from the result
exactly as from a URDF. Includes (``<xacro:include filename="parts.xacro"/>``) resolve
relative to the including file; ``$(find pkg)`` resolves against the ROS packages found by
walking up from the file (a folder with a ``package.xml``) or on ``ROS_PACKAGE_PATH``;
``package://`` mesh URIs are left to the URDF loader, which resolves them as for any URDF
(example-robot-data and the file's parent folders). ``<xacro:arg>`` values take their
defaults unless ``args`` gives them. The run file records the SHA-256 of the top xacro
file; the verifier expands it again and compares the joint names, limits and capsules it
recorded.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ssmcheck.errors import RobotModelError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.io.limits import read_text


def is_xacro(path: str | Path) -> bool:
    """True for ``*.xacro`` files (``arm.xacro``, ``arm.urdf.xacro``)."""
    return str(path).lower().endswith(".xacro")


def expand_xacro(path: str | Path, args: Mapping[str, str] | None = None) -> str:
    """The URDF text of a xacro file.

    Args:
        path: the xacro file.
        args: values of ``<xacro:arg>`` (strings, as on the xacro command line).

    Raises:
        RobotModelError: unreadable file, xacro error (undefined macro or property, missing
            include or package), or XML syntax error; one line naming the file.
    """
    import xacro
    from xacrodoc import XacroDoc
    from xacrodoc.packages import PackageNotFoundError

    path = Path(path).resolve()
    read_text(path, "urdf", error=RobotModelError, what="xacro file")  # exists, bounded
    xacro.init_stacks(str(path))  # includes resolve relative to this file, not the cwd
    try:
        doc = XacroDoc.from_file(path, subargs=dict(args or {}), resolve_packages=False)
        return doc.to_urdf_string()
    except PackageNotFoundError as error:
        raise RobotModelError(
            f"xacro: {excerpt(error, quote=False)}",
            file=path,
            field="package",
            fix="put the package (a folder with package.xml) above the file, or set "
            "ROS_PACKAGE_PATH",
        ) from error
    except Exception as error:  # xacro raises XacroException, ExpatError, OSError, ...
        raise RobotModelError(
            f"xacro cannot expand it: {excerpt(error, 80, quote=False)}",
            file=path,
            field="xacro",
            fix="run `xacro FILE` to see the error in full, and fix the file",
        ) from error
    finally:
        xacro.init_stacks(None)
