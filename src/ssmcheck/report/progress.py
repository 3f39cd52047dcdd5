"""What ``check``, ``gate`` and ``demo`` print while they run and when they are done.

Modes: ``normal`` (a progress line per scenario on stderr, then the summary with the sections
of the scenarios that did not PASS), ``verbose`` (every scenario's section), ``quiet`` (one
line per scenario and the verdict, nothing on stderr) and ``json`` (the JSON report alone on
stdout, progress on stderr). Progress lines are plain text, one per finished scenario, on a
terminal and in a CI log alike. Inside GitHub Actions the scenarios that did not PASS become
``::error`` annotations and the Markdown report is appended to the job summary.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from rich.text import Text

from ssmcheck.io.excerpt import sanitize
from ssmcheck.project import Project
from ssmcheck.report import github
from ssmcheck.report.json_ import render_json
from ssmcheck.report.terminal import make_console, print_quiet, print_summary, scenario_line
from ssmcheck.verify.result import VerificationResult

__all__ = ["MODES", "CheckOutput"]

MODES = ("normal", "verbose", "quiet", "json")


class CheckOutput:
    """Console output of one ``check`` invocation (see the module docstring for the modes)."""

    def __init__(self, mode: str, project: Project) -> None:
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        self.mode = mode
        self.project = project
        self.timings: dict[str, float] = {}  # scenario -> wall time [s]
        self.out = make_console()
        self.err = make_console(stderr=True)

    def start(self, out_dir: Path) -> None:
        """The header line: project, number of scenarios, where the reports go."""
        if self.mode == "quiet":
            return
        n = len(self.project.scenarios)
        header = f"ssmcheck {self.project.path}: {n} scenario(s) -> {out_dir}"
        self.err.print(Text(sanitize(header)))

    def progress(self, result: VerificationResult, done: int, total: int, seconds: float) -> None:
        """``[2/4] FAIL name: ssm 12 (8.1 s)`` when a scenario finishes (``run_check`` hook)."""
        self.timings[result.scenario] = seconds
        if self.mode != "quiet":
            line = Text(f"[{done}/{total}] ")
            line.append_text(scenario_line(result, self.timings))
            self.err.print(line)

    def finish(self, results: Sequence[VerificationResult], out_dir: Path) -> None:
        """The summary (or the JSON report), then the GitHub annotations and job summary.

        ``out_dir`` holds the reports ``run_check`` wrote: ``--json`` prints its
        ``report.json`` (the same document), the job summary gets its ``report.md``.
        """
        json_report, markdown_report = Path(out_dir) / "report.json", Path(out_dir) / "report.md"
        if self.mode == "json":
            text = json_report.read_text("utf-8") if json_report.is_file() else render_json(results)
            self.out.file.write(text)
            self.out.file.flush()
        elif self.mode == "quiet":
            print_quiet(results, self.out, self.timings)
        else:
            detail = "all" if self.mode == "verbose" else "failing"
            print_summary(results, self.out, detail=detail, timings=self.timings)
        if github.on_github():
            files = {s.name: s.trajectory for s in self.project.scenarios}
            stream = self.err if self.mode == "json" else self.out
            for line in github.annotations(results, files, self.project.path):
                stream.print(Text(line), soft_wrap=True)
            if markdown_report.is_file():
                github.append_step_summary(markdown_report.read_text(encoding="utf-8"))
