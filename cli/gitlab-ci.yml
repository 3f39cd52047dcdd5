# GitLab CI: copy to .gitlab-ci.yml of the cell repository (`ssmcheck init --ci gitlab` writes
# it there) or include it (`include: {local: cli/gitlab-ci.yml}`). Runs `ssmcheck gate`; the
# JUnit report shows one test case per scenario x check in the merge request, and the reports
# are kept as artifacts whether the gate passed or not.
#
# Where ssmcheck comes from: override SSMCHECK_SPEC in Settings > CI/CD > Variables with a pip
# requirement, e.g. a version on your package index "ssmcheck==0.1.0" or a git URL pinned to a
# tag or commit "git+https://gitlab.example.com/your-group/ssmcheck.git@v0.1.0".
ssmcheck-gate:
  image: python:3.11
  stage: test
  timeout: 30m
  variables:
    SSMCHECK_SPEC: "ssmcheck==0.1.0"
    PIP_CACHE_DIR: "$CI_PROJECT_DIR/.cache/pip"
  cache:  # one key (a git URL in SSMCHECK_SPEC could not be part of it); pip's cache is per file
    key: ssmcheck-pip-py3.11
    paths:
      - .cache/pip
  script:
    - python -m pip install "$SSMCHECK_SPEC"
    - ssmcheck gate ssmcheck.yaml --out reports
  artifacts:
    when: always
    expire_in: 30 days
    paths:
      - reports/report.html
      - reports/report.md
      - reports/report.json
      - reports/junit.xml
      - reports/gate.md
    reports:
      junit: reports/junit.xml
