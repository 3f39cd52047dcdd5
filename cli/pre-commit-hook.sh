#!/usr/bin/env sh
# Git pre-commit hook: runs `ssmcheck gate` when a staged change touches trajectories/,
# human_traces/ or ssmcheck.yaml. Install from the repository root with
#   ln -s ../../cli/pre-commit-hook.sh .git/hooks/pre-commit
# (or copy it there and `chmod +x`). Skip once with `git commit --no-verify`.
set -eu

if ! git diff --cached --name-only --diff-filter=ACMRD \
    | grep -Eq '^(trajectories/|human_traces/|ssmcheck\.yaml$)'; then
  exit 0
fi

if ! command -v ssmcheck >/dev/null 2>&1; then
  echo "pre-commit: ssmcheck not found on PATH (activate the project's virtualenv)" >&2
  exit 1
fi

echo "pre-commit: scenario inputs changed, running ssmcheck gate ..." >&2
if ! ssmcheck gate ssmcheck.yaml --out reports; then
  echo "pre-commit: ssmcheck gate failed; see reports/report.md and reports/gate.md" >&2
  exit 1
fi
