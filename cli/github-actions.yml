# GitHub Actions: copy to .github/workflows/ssmcheck.yml of the cell repository (`ssmcheck init`
# writes it there). Runs `ssmcheck gate` on every push and pull request: the scenarios that do
# not PASS become annotations, the Markdown report goes to the job summary, and the HTML
# report, the JUnit XML and the gate table are uploaded whether the gate passed or not.
#
# Where ssmcheck comes from: set the repository variable SSMCHECK_SPEC (Settings > Secrets and
# variables > Actions > Variables) to a pip requirement, e.g. a version on your package index
# "ssmcheck==0.1.0" or a git URL pinned to a tag or commit
# "git+https://github.com/YOUR-ORG/ssmcheck@v0.1.0". Without it the default below is used.
name: ssmcheck
on:
  push:
  pull_request:

env:
  SSMCHECK_SPEC: ${{ vars.SSMCHECK_SPEC || 'ssmcheck==0.1.0' }}
  PIP_CACHE_DIR: ${{ github.workspace }}/.cache/pip

jobs:
  gate:
    runs-on: ubuntu-latest
    timeout-minutes: 30
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: Cache pip downloads (keyed on the ssmcheck pin)
        uses: actions/cache@v4
        with:
          path: .cache/pip
          key: ssmcheck-pip-${{ runner.os }}-py3.11-${{ env.SSMCHECK_SPEC }}
      - name: Install ssmcheck
        run: python -m pip install "$SSMCHECK_SPEC"
      - name: Gate (simulate + verify every scenario, compare with reports/baseline.json)
        run: ssmcheck gate ssmcheck.yaml --out reports
      - name: Upload reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: ssmcheck-reports
          path: |
            reports/report.html
            reports/report.md
            reports/junit.xml
            reports/report.json
            reports/gate.md
          if-no-files-found: warn
