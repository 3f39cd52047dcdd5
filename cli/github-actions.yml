# GitHub Actions: copy to .github/workflows/ssmcheck.yml. Runs `ssmcheck gate` on every push
# and pull request; the Markdown report goes to the job summary, the HTML report, the JUnit
# XML and the gate table are uploaded as artifacts whether the gate passed or not.
name: ssmcheck
on:
  push:
  pull_request:

jobs:
  gate:
    runs-on: ubuntu-latest
    timeout-minutes: 30
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Install ssmcheck
        run: python -m pip install -e .
      - name: Gate (simulate + verify every scenario, compare with reports/baseline.json)
        run: ssmcheck gate ssmcheck.yaml --out reports
      - name: Job summary
        if: always()
        run: |
          test -f reports/report.md && cat reports/report.md >> "$GITHUB_STEP_SUMMARY"
          test -f reports/gate.md && cat reports/gate.md >> "$GITHUB_STEP_SUMMARY"
          true
      - name: Upload reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: ssmcheck-reports
          path: |
            reports/report.html
            reports/junit.xml
            reports/report.json
            reports/gate.md
          if-no-files-found: warn
