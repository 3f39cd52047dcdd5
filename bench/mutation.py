"""Mutation testing of the safety-critical code with cosmic-ray (docs/mutation.md).

Every mutant is one realistic one-line bug in eq. (6), the verifier and its checks, the
verifier's segment distances and kinematics, the gap policy or the trace's ``sample`` query.
Each is written into a private copy of the repository (the work tree is never touched), the
module's own tests run against it (``pytest -x``, not the whole suite), and the mutant is
*killed* when they fail (or time out). The earlier tests of a module run first and its
``tests/test_mutation_<module>.py`` last, so a mutant whose first failure is in the latter
survived the earlier suite and is killed by the new tests only.

A survivor is either listed, with a one-line argument, as equivalent in
``bench/mutation_equivalent.toml`` (it cannot change any result) or a gap in the tests. The
kill rate is ``killed / (mutants - equivalent)``; the run fails (exit 1) below ``--min-rate``.

Usage (run it niced, one campaign at a time)::

    nice -n 19 python bench/mutation.py                       # full run, rewrites docs/mutation.*
    nice -n 19 python bench/mutation.py --fast --jobs 2 --no-write   # CI subset: ssm, checks
    python bench/mutation.py --list --module checks           # the mutants, not run

Mutation is in-process through cosmic-ray's own ``mutate_and_test``; operators: a realistic
subset of cosmic-ray's core set plus those of :mod:`mutation_operators`.
"""

from __future__ import annotations

import argparse
import ast
import concurrent.futures
import dataclasses
import datetime
import difflib
import hashlib
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import cosmic_ray.plugins
from cosmic_ray.ast import ast_nodes, get_ast_from_path
from cosmic_ray.mutating import mutate_and_test, mutate_code
from cosmic_ray.work_item import MutationSpec, TestOutcome, WorkerOutcome

sys.path.insert(0, str(Path(__file__).parent))
import mutation_operators  # noqa: E402

mutation_operators.register()

ROOT = Path(__file__).resolve().parents[1]
EQUIVALENT = ROOT / "bench" / "mutation_equivalent.toml"
JSON_OUT = ROOT / "docs" / "mutation.json"
MD_OUT = ROOT / "docs" / "mutation.md"


@dataclasses.dataclass(frozen=True)
class Target:
    """One module under mutation: which functions, and the earlier tests that guard it."""

    module: str  # path from the repository root
    functions: tuple[str, ...] | None  # qualified names to mutate; None: the whole module
    tests: tuple[str, ...]  # earlier tests, run first
    select: str = ""  # pytest -k expression narrowing the earlier tests to the ones that apply


TARGETS = {
    "ssm": Target("src/ssmcheck/iso15066/ssm.py", None, ("tests/test_ssm.py",)),
    "checks": Target("src/ssmcheck/verify/checks.py", None, ("tests/test_verify_checks.py",)),
    "ssm_check": Target(
        "src/ssmcheck/verify/ssm_check.py", None, ("tests/test_verify_ssm_check.py",)
    ),
    "segments": Target("src/ssmcheck/verify/segments.py", None, ("tests/test_verify_segments.py",)),
    "kinematics": Target(
        "src/ssmcheck/verify/kinematics.py", None, ("tests/test_verify_kinematics.py",)
    ),
    "verifier": Target(
        "src/ssmcheck/verify/verifier.py",
        # what decides the verdict; not the report series, summary or message texts
        (
            "_column",
            "_nonfinite_cells",
            "_robot_capsules",
            "reach_parameters",
            "evaluate_pairs",
            "_ssm_finding",
            "_outcome",
            "_path_findings",
            "_motion_findings",
            "verify_loaded",
        ),
        ("tests/test_verify_verifier.py",),
    ),
    "between": Target(
        "src/ssmcheck/verify/between.py", None, ("tests/test_verify_between.py",)
    ),  # ssm_between_samples, the continuous-time check
    "fk": Target("src/ssmcheck/verify/fk.py", None, ("tests/test_verify_kinematics.py",)),
    "gaps": Target("src/ssmcheck/human/gaps.py", None, ("tests/test_human_gaps.py",)),
    "trace": Target(
        "src/ssmcheck/human/trace.py",
        ("HumanTrace.sample",),
        ("tests/test_human_trace.py",),
        "sample or grace or empty or read_only or predict_needs or mutation",  # calling sample
    ),
}
FAST = ("ssm", "checks")
_SKIP_ANCESTORS = {"raise_stmt", "fstring", "decorator", "import_from", "import_name"}


@dataclasses.dataclass
class Mutant:
    """One mutation and, once run, its outcome."""

    target: str
    operator: str
    occurrence: int
    line: int
    function: str
    before: str
    after: str
    key: str = ""
    outcome: str = ""  # killed / survived / timeout / incompetent
    killed_by: str = ""  # first failing test ("" for a survivor)
    new_tests_only: bool = False  # first failure in tests/test_mutation_<target>.py


def _functions(source: str) -> list[tuple[int, int, str]]:
    """``(first line, last line, qualified name)`` of every function, innermost last."""
    out = []

    def walk(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                name = prefix + child.name
                if not isinstance(child, ast.ClassDef):
                    out.append((child.lineno, child.end_lineno, name))
                walk(child, name + ".")

    walk(ast.parse(source), "")
    return out


def _in_annotation(node) -> bool:
    """True for a node inside a type annotation or an error/log text, or a signature's bare
    ``*`` (no behaviour there)."""
    if node.type == "operator" and node.parent.type in ("parameters", "lambdef"):
        return True  # the bare * or / of a signature: not an operation
    child, parent = node, node.parent
    while parent is not None:
        if parent.type in _SKIP_ANCESTORS:
            return True
        if parent.type == "param" and getattr(parent, "annotation", None) is child:
            return True
        if parent.type == "funcdef" and getattr(parent, "annotation", None) is child:
            return True
        if parent.type == "annassign" and parent.children[1] is child:
            return True
        if parent.type == "tfpdef":
            return True
        child, parent = parent, parent.parent
    return False


def enumerate_mutants(name: str, root: Path = ROOT) -> list[Mutant]:
    """Every mutant of one target, in cosmic-ray's occurrence order."""
    target = TARGETS[name]
    path = root / target.module
    source = path.read_text()
    lines = source.splitlines()
    functions = _functions(source)
    operators = [f"core/{op}" for op in mutation_operators.CORE]
    operators += [f"ssmcheck/{op}" for op in mutation_operators.OPERATORS]
    mutants: list[Mutant] = []
    seen: dict[str, int] = {}
    for op_name in operators:
        operator = cosmic_ray.plugins.get_operator(op_name)()
        module_ast = get_ast_from_path(path)
        occurrence = 0
        for node in ast_nodes(module_ast):
            for start, _end in operator.mutation_positions(node):
                index, occurrence = occurrence, occurrence + 1
                line = start[0]
                enclosing = [f for f in functions if f[0] <= line <= f[1]]
                function = enclosing[-1][2] if enclosing else "<module>"
                if target.functions is not None and not any(
                    f[2] in target.functions for f in enclosing
                ):
                    continue
                if _in_annotation(node):
                    continue
                mutated = mutate_code(source, operator, index)
                if mutated is None or mutated == source:
                    continue
                diff = [
                    d
                    for d in difflib.unified_diff(lines, mutated.splitlines(), n=0, lineterm="")
                    if d[:1] in "+-" and not d.startswith(("+++", "---"))
                ]
                before = " ".join(d[1:].strip() for d in diff if d[0] == "-")
                after = " ".join(d[1:].strip() for d in diff if d[0] == "+")
                stem = f"{name}|{function}|{op_name.split('/')[1]}|{after}"
                seen[stem] = seen.get(stem, -1) + 1
                mutants.append(
                    Mutant(
                        name, op_name, index, line, function, before, after, f"{stem}|{seen[stem]}"
                    )
                )
    return mutants


def _copy_repo(dest: Path) -> None:
    """Copy the files git knows of (tracked and new, not ignored) into ``dest``."""
    listed = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    ).stdout.split(b"\0")
    for rel in filter(None, (x.decode() for x in listed)):
        src = ROOT / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)


def _test_command(copy: Path, target: Target, name: str) -> str:
    new = f"tests/test_mutation_{name}.py"
    files = [*target.tests, *([new] if (copy / new).exists() else [])]
    env = f"PYTHONPATH={copy / 'src'}{os.pathsep}{ROOT / 'bench'}"
    pytest = "-m pytest -x -q -p no:cacheprovider -m 'not slow' -p mutation_pytest_plugin"
    if target.select:
        pytest += f" -k {shlex.quote(target.select)}"
    return (
        f"env -C {copy} {env} PYTHONHASHSEED=0 PYTHONDONTWRITEBYTECODE=1 "
        f"{shlex.quote(sys.executable)} {pytest} --hypothesis-profile=mutation " + " ".join(files)
    )


_FAILED = re.compile(r"^(?:FAILED|ERROR) (\S+?)(?: - |$)", re.M)


def _first_failure(output: str) -> str:
    found = _FAILED.search(output or "")
    return found.group(1) if found else ""


def _baseline(command: str) -> float:
    """Run the unmutated tests; they must pass. Returns their wall time [s]."""
    start = time.perf_counter()
    proc = subprocess.run(shlex.split(command), capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"unmutated tests fail, fix them first:\n{command}\n{proc.stdout[-3000:]}")
    return time.perf_counter() - start


def _source_hash(name: str, root: Path = ROOT) -> str:
    """Hash of the module's code: its syntax tree without docstrings (comments, docstrings
    and line numbers do not change what a mutant does)."""
    tree = ast.parse((root / TARGETS[name].module).read_text())
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr):
            if isinstance(body[0].value, ast.Constant) and isinstance(body[0].value.value, str):
                node.body = body[1:]
    return hashlib.sha256(ast.dump(tree).encode()).hexdigest()[:16]


def _previous(name: str, mutants: list[Mutant]) -> dict[str, Mutant] | None:
    """The stored outcome of each mutant of ``name`` when docs/mutation.json holds a run of
    the same source and the same mutants (adding tests cannot revive a killed mutant; the
    run is deterministic), else None."""
    kept = json.loads(JSON_OUT.read_text()) if JSON_OUT.exists() else {}
    record = kept.get(name)
    if record is None or record["info"].get("source", {}).get(name) != _source_hash(name):
        return None
    stored = {m["key"]: Mutant(**m) for m in record["mutants"]}
    if record["killed_by_earlier_suite"] + len(stored) != len(mutants) or not set(stored) <= {
        m.key for m in mutants
    }:
        return None
    return stored


def run(names: list[str], jobs: int, survivors_only: bool = False) -> tuple[list[Mutant], dict]:
    """Run every mutant of the targets ``names`` with ``jobs`` private copies.

    With ``survivors_only``, a module whose source and mutants are those of its stored run
    re-runs only the mutants that survived it; the others keep their stored outcome.
    """
    all_mutants: list[Mutant] = []
    info: dict = {
        "baseline_s": {},
        "timeout_s": {},
        "wall_s": {},
        "cpu_s": {},  # CPU time of the test processes: wall on free cores ~ cpu_s / jobs
        "source": {},
        "rerun": {},
    }
    with tempfile.TemporaryDirectory(prefix="ssmcheck-mutation-") as tmp:
        copies = [Path(tmp) / f"copy{i}" for i in range(jobs)]
        for copy in copies:
            _copy_repo(copy)
        where = subprocess.run(
            shlex.split(_test_command(copies[0], TARGETS["ssm"], "ssm").split(" -m pytest")[0])
            + ["-c", "import ssmcheck; print(ssmcheck.__file__)"],
            capture_output=True,
            text=True,
        ).stdout.strip()
        if not where.startswith(str(copies[0])):
            sys.exit(f"the tests would import ssmcheck from {where!r}, not from the copy")
        for name in names:
            target = TARGETS[name]
            mutants = enumerate_mutants(name, copies[0])
            info["source"][name] = _source_hash(name)
            stored = _previous(name, mutants) if survivors_only else None
            todo = mutants
            if stored is not None:
                for m in mutants:
                    old = stored.get(m.key)
                    if old is None:  # killed by the earlier suite in the stored run
                        m.outcome = "killed"
                    elif old.outcome != "survived":
                        m.outcome, m.killed_by = old.outcome, old.killed_by
                        m.new_tests_only = old.new_tests_only
                todo = [m for m in mutants if not m.outcome]
                info["rerun"][name] = len(todo)
            base = _baseline(_test_command(copies[0], target, name))
            timeout = 3.0 * base + 15.0
            info["baseline_s"][name] = round(base, 2)
            info["timeout_s"][name] = round(timeout, 1)
            print(
                f"{name}: {len(mutants)} mutants, running {len(todo)}, tests {base:.1f} s",
                file=sys.stderr,
            )
            free = list(copies)

            def one(m: Mutant, target=target, name=name, timeout=timeout, free=free) -> Mutant:
                copy = free.pop()
                try:
                    spec = MutationSpec(
                        module_path=copy / target.module,
                        operator_name=m.operator,
                        occurrence=m.occurrence,
                        start_pos=(m.line, 0),
                        end_pos=(m.line + 1, 0),
                    )
                    result = mutate_and_test([spec], _test_command(copy, target, name), timeout)
                finally:
                    free.append(copy)
                if result.worker_outcome != WorkerOutcome.NORMAL:
                    m.outcome = "incompetent"
                elif result.output == "timeout":
                    m.outcome = "timeout"
                elif result.test_outcome == TestOutcome.SURVIVED:
                    m.outcome = "survived"
                else:
                    m.outcome = "killed"
                    m.killed_by = _first_failure(result.output)
                    m.new_tests_only = m.killed_by.startswith(f"tests/test_mutation_{name}.py")
                return m

            start = time.perf_counter()
            cpu = os.times()
            with concurrent.futures.ThreadPoolExecutor(jobs) as pool:
                for i, m in enumerate(pool.map(one, todo), 1):
                    note = f"  SURVIVED line {m.line}: {m.after}" if m.outcome == "survived" else ""
                    if note or i % 50 == 0 or i == len(todo):
                        elapsed = time.perf_counter() - start
                        print(f"  {name} {i}/{len(todo)} {elapsed:.0f} s{note}", file=sys.stderr)
            info["wall_s"][name] = round(time.perf_counter() - start, 1)
            after = os.times()
            used = after.children_user + after.children_system - cpu.children_user
            info["cpu_s"][name] = round(used - cpu.children_system, 1)
            all_mutants += mutants
    return all_mutants, info


def _dumps(kept: dict) -> str:
    """JSON with one line per mutant (diffs of a re-run stay readable)."""
    parts = []
    for name, rec in kept.items():
        rows = ",\n".join("  " + json.dumps(m) for m in rec["mutants"])
        head = f'"info": {json.dumps(rec["info"])}, '
        head += f'"killed_by_earlier_suite": {rec["killed_by_earlier_suite"]}'
        parts.append(f'"{name}": {{{head}, "mutants": [\n{rows}\n]}}')
    return "{\n" + ",\n".join(parts) + "\n}\n"


def _record(mutants: list[Mutant], info: dict) -> dict:
    """A module's run for docs/mutation.json: every mutant the earlier suite did not kill in
    full, the others (killed by the earlier suite) only counted; ``--list`` re-creates them."""
    plain = [m for m in mutants if m.outcome != "survived" and not m.new_tests_only]
    rest = [dataclasses.asdict(m) for m in mutants if m.outcome == "survived" or m.new_tests_only]
    return {"info": info, "killed_by_earlier_suite": len(plain), "mutants": rest}


def _load(name: str, record: dict) -> list[Mutant]:
    """The mutants of a stored run (those only counted come back as bare placeholders)."""
    bare = Mutant(name, "", -1, 0, "", "", "", outcome="killed")
    count = record["killed_by_earlier_suite"]
    return [dataclasses.replace(bare) for _ in range(count)] + [
        Mutant(**m) for m in record["mutants"]
    ]


def load_equivalent(table: str = "equivalent") -> dict[str, str]:
    """Key -> one-line argument of every mutant listed in ``table`` of the TOML file:
    ``equivalent`` (cannot change any result) or ``accepted`` (changes a result, but only
    towards the truth, so no correct test can kill it; still counted as survived)."""
    data = tomllib.loads(EQUIVALENT.read_text()) if EQUIVALENT.exists() else {}
    return {e["key"]: e["why"] for e in data.get(table, [])}


def tally(mutants: list[Mutant], equivalent: dict[str, str]) -> dict[str, dict[str, int]]:
    """Per target: mutants, killed (earlier suite / new tests only), equivalent, survived."""
    rows: dict[str, dict[str, int]] = {}
    for m in mutants:
        row = rows.setdefault(
            m.target,
            {"mutants": 0, "killed": 0, "by_new_tests": 0, "equivalent": 0, "survived": 0},
        )
        row["mutants"] += 1
        if m.outcome != "survived":
            row["killed"] += 1
            row["by_new_tests"] += m.new_tests_only
        elif m.key in equivalent:
            row["equivalent"] += 1
        else:
            row["survived"] += 1
    return rows


def kill_rate(row: dict[str, int]) -> float:
    """Killed over non-equivalent mutants (1.0 when there are none)."""
    relevant = row["mutants"] - row["equivalent"]
    return row["killed"] / relevant if relevant else 1.0


def _code(text: str) -> str:
    return "`" + text.replace("|", "\\|").replace("`", "'") + "`"


def markdown(mutants: list[Mutant], runs: dict[str, dict], equivalent: dict[str, str]) -> str:
    """The committed summary docs/mutation.md (``runs``: the run info of each module)."""
    rows = tally(mutants, equivalent)
    total = {k: sum(r[k] for r in rows.values()) for k in next(iter(rows.values()))}
    out = [
        "# Mutation testing of the safety-critical code",
        "",
        "Generated by `nice -n 19 python bench/mutation.py` (issue 17); the method, the "
        "operators and how to re-run it are in the docstring of `bench/mutation.py`; the "
        "mutants and their outcomes are in `docs/mutation.json`.",
        "",
        "*Killed* = the module's tests fail on the mutant (a timeout counts). *Earlier suite* "
        "= the module's tests before this campaign; *new tests* = `tests/test_mutation_<module>.py`"
        ", run last, so a mutant first failing there survived the earlier suite. *Equivalent* "
        "= cannot change any result (argument below). Kill rate = killed / (mutants - "
        "equivalent).",
        "",
        "| module | mutants | killed | of which only by the new tests | equivalent "
        "| survived | kill rate |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in [*rows.items(), ("**all**", total)]:
        label = f"`{TARGETS[name].module}`" if name in TARGETS else name
        out.append(
            f"| {label} | {r['mutants']} | {r['killed']} | {r['by_new_tests']} | "
            f"{r['equivalent']} | {r['survived']} | {100 * kill_rate(r):.1f} % |"
        )
    out += [
        "",
        "| module | last run | commit | cosmic-ray | jobs | mutants run | tests alone [s] "
        "| wall [s] | CPU [s] |",
        "|---|---|---|---|---:|---:|---:|---:|---:|",
    ]
    for name, info in runs.items():
        ran = info.get("rerun", {}).get(name)
        ran = f"{ran} (survivors of the run before)" if ran is not None else "all"
        if info.get("source", {}).get(name) != _source_hash(name):
            ran += " **(module changed since: re-run it)**"
        cpu = info.get("cpu_s", {}).get(name, "")
        out.append(
            f"| {name} | {info['date']} | `{info['commit']}` | {info['cosmic_ray']} | "
            f"{info['jobs']} | {ran} | {info['baseline_s'][name]} | "
            f"{info['wall_s'][name]:.0f} | {cpu} |"
        )
    out += [
        "",
        "Measured on the shared 2-core machine under a load average of 9-15 (niced): wall "
        "times there are several times those on free cores.",
    ]
    missing = [f"`{t.module}`" for name, t in TARGETS.items() if name not in runs]
    if missing:
        out += ["", f"Not run yet (no results above): {', '.join(missing)}."]
    newly = [m for m in mutants if m.new_tests_only]
    out += [
        "",
        "## Mutants the earlier suite missed, and the test that now kills each",
        "",
        "| module:line | mutant (`before` -> `after`) | killed by |",
        "|---|---|---|",
    ]
    out += [
        f"| {m.target}:{m.line} | {_code(m.before)} -> {_code(m.after)} | `{m.killed_by}` |"
        for m in newly
    ]
    survivors = [m for m in mutants if m.outcome == "survived"]
    out += [
        "",
        "## Survivors",
        "",
        "Each with the argument why no test can kill it: *equivalent* (cannot change any "
        "result) or *not equivalent* but only ever moving a result towards the truth (counted "
        "as survived); any other would be a gap in the tests.",
        "",
        "| module:line | mutant (`before` -> `after`) | equivalent because |",
        "|---|---|---|",
    ]
    accepted = load_equivalent("accepted")

    def why(m: Mutant) -> str:
        if m.key in equivalent:
            return equivalent[m.key]
        if m.key in accepted:
            return f"not equivalent, no correct test can kill it: {accepted[m.key]}"
        return "**NOT EQUIVALENT: a gap in the tests**"

    out += [
        f"| {m.target}:{m.line} | {_code(m.before)} -> {_code(m.after)} | {why(m)} |"
        for m in survivors
    ]
    return "\n".join(out) + "\n"


def _write_summary(info: dict, mutants: list[Mutant], names: dict, equivalent: dict) -> int:
    """Store this run's modules in docs/mutation.json (which keeps the last run of every
    module) and rewrite docs/mutation.md from all of it."""
    kept = json.loads(JSON_OUT.read_text()) if JSON_OUT.exists() else {}
    for name in names:
        kept[name] = _record([m for m in mutants if m.target == name], info)
    JSON_OUT.write_text(_dumps(dict(sorted(kept.items()))))
    runs = {name: kept[name]["info"] for name in TARGETS if name in kept}
    everything = [m for name in runs for m in _load(name, kept[name])]
    if everything:
        MD_OUT.write_text(markdown(everything, runs, equivalent))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--module", action="append", choices=sorted(TARGETS), default=[])
    parser.add_argument("--fast", action="store_true", help=f"only {', '.join(FAST)}")
    parser.add_argument("--jobs", type=int, default=1, help="parallel private copies")
    parser.add_argument("--min-rate", type=float, default=0.95)
    parser.add_argument("--list", action="store_true", help="list the mutants, run nothing")
    parser.add_argument(
        "--survivors",
        action="store_true",
        help="re-run only the survivors of a module's stored run (same source, same mutants)",
    )
    parser.add_argument("--no-write", action="store_true", help="leave docs/mutation.* alone")
    parser.add_argument("--json", type=Path, help="also write the results there")
    parser.add_argument(
        "--summary", action="store_true", help="rewrite docs/mutation.md from docs/mutation.json"
    )
    args = parser.parse_args(argv)
    # on SIGTERM unwind normally: restore mutated files, remove the private copies
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    names = args.module or (list(FAST) if args.fast else list(TARGETS))
    if args.summary:
        return _write_summary({}, [], {}, load_equivalent())
    if args.list:
        for name in names:
            for m in enumerate_mutants(name):
                print(f"{m.target}:{m.line} {m.operator}: {m.after}\n    key = {m.key!r}")
        return 0
    start = time.perf_counter()
    mutants, info = run(names, args.jobs, args.survivors)
    equivalent = load_equivalent()
    info.update(
        date=datetime.date.today().isoformat(),
        commit=subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
        ).stdout.strip(),
        cosmic_ray=__import__("importlib.metadata").metadata.version("cosmic-ray"),
        jobs=args.jobs,
        total_wall_s=round(time.perf_counter() - start, 1),
        modules=names,
    )
    rows = tally(mutants, equivalent)
    for name, r in rows.items():
        print(f"{name}: {r} kill rate {100 * kill_rate(r):.1f} %")
    unexplained = [m for m in mutants if m.outcome == "survived" and m.key not in equivalent]
    for m in unexplained:
        print(f"NOT KILLED {m.target}:{m.line} {m.before!r} -> {m.after!r}\n  key = {m.key!r}")
    if args.json is not None:
        args.json.write_text(json.dumps(_record(mutants, info), indent=1) + "\n")
    if not args.no_write:
        _write_summary(info, mutants, {name: True for name in names}, equivalent)
    total = {k: sum(r[k] for r in rows.values()) for k in ("mutants", "killed", "equivalent")}
    rate = kill_rate(total)
    print(f"all: {total['mutants']} mutants, kill rate {100 * rate:.1f} % of non-equivalent")
    return 0 if rate >= args.min_rate else 1


if __name__ == "__main__":
    raise SystemExit(main())
