"""The verifier is independent of the simulator (docs/design.md#verification): by design.

``ssmcheck.verify`` may not import ``ssmcheck.control``, ``ssmcheck.sim`` (except the run-file
reader ``ssmcheck.sim.run_file``), ``ssmcheck.geometry`` or ``ssmcheck.robot.casadi_kinematics``
— neither in its own source nor transitively while it verifies a run.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

from verify_fixtures import build_run

import ssmcheck.verify

VERIFY_DIR = Path(ssmcheck.verify.__file__).parent
FORBIDDEN = (
    "ssmcheck.control",
    "ssmcheck.sim",
    "ssmcheck.geometry",
    "ssmcheck.robot.casadi_kinematics",
)
ALLOWED = ("ssmcheck.sim.run_file",)


def _forbidden(module: str, *, loaded: bool = False) -> bool:
    """Whether ``module`` is off limits; ``loaded``: as a loaded module, where the package
    ``ssmcheck.sim`` itself is necessarily present (it holds the run-file reader)."""
    if any(module == a or module.startswith(a + ".") for a in ALLOWED):
        return False
    if loaded and module == "ssmcheck.sim":
        return False
    return any(module == f or module.startswith(f + ".") for f in FORBIDDEN)


def _imports(path: Path) -> list[str]:
    """Every module an import statement in ``path`` names (function-level ones included)."""
    names: list[str] = []
    package = "ssmcheck.verify"
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against ssmcheck.verify
                base = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                module = f"{base}.{node.module}" if node.module else base
            else:
                module = node.module or ""
            names.append(module)
            names += [f"{module}.{a.name}" for a in node.names]  # `from ssmcheck import sim`
    return names


def test_source_imports_nothing_forbidden():
    """No import statement in src/ssmcheck/verify/*.py names a forbidden module."""
    files = sorted(VERIFY_DIR.glob("*.py"))
    assert len(files) >= 5
    bad = {f.name: [m for m in _imports(f) if _forbidden(m)] for f in files}
    assert not any(bad.values()), bad


def test_the_scanner_sees_forbidden_imports(tmp_path):
    """The scanner flags absolute, relative, aliased and function-level forbidden imports."""
    probe = tmp_path / "probe.py"
    probe.write_text(
        "import ssmcheck.geometry.capsule_distance as g\n"
        "from ssmcheck import sim\n"
        "def f():\n    from ssmcheck.control.nmpc import capsule_labels\n"
        "from ..robot import casadi_kinematics\n"
        "from ssmcheck.sim.run_file import read_run\n",
        encoding="utf-8",
    )
    flagged = [m for m in _imports(probe) if _forbidden(m)]
    assert "ssmcheck.geometry.capsule_distance" in flagged
    assert "ssmcheck.control.nmpc" in flagged
    assert "ssmcheck.robot.casadi_kinematics" in flagged
    assert "ssmcheck.sim" in flagged  # `from ssmcheck import sim`
    assert not any(m.startswith("ssmcheck.sim.run_file") for m in flagged)


def test_verifying_a_run_loads_nothing_forbidden(tmp_path):
    """In a fresh interpreter, verifying a run (and importing the verify CLI command) loads
    no forbidden module, and not CasADi at all."""
    run = build_run(tmp_path)
    code = (
        "import json, sys\n"
        "import ssmcheck.commands.verify\n"
        "from ssmcheck.verify import verify_run\n"
        f"r = verify_run({str(run.path)!r})\n"
        "print(json.dumps([r.verdict.value, sorted(m for m in sys.modules if m.startswith("
        "('ssmcheck', 'casadi')))]))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    verdict, modules = json.loads(done.stdout.strip().splitlines()[-1])
    assert verdict == "PASS"
    assert [m for m in modules if _forbidden(m, loaded=True)] == []
    assert "casadi" not in modules
    assert "ssmcheck.sim.run_file" in modules  # the check saw the verifier's imports
