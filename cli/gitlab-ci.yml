# GitLab CI: include from .gitlab-ci.yml (`include: local: cli/gitlab-ci.yml`) or copy the job.
# Runs `ssmcheck gate`; the JUnit report shows one test case per scenario x check in the merge
# request, and the reports are kept as artifacts whether the gate passed or not.
ssmcheck-gate:
  image: python:3.11
  stage: test
  timeout: 30m
  script:
    - python -m pip install -e .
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
