"""Tests of ssmcheck.report.junit: one test case per scenario × check."""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET

from report_cases import (
    ERROR_MESSAGE,
    error_result,
    fail_result,
    incomplete_result,
    pass_result,
    zero_sample_result,
)

from ssmcheck.report.junit import render_junit
from ssmcheck.verify.result import CHECKS


def _parse(results) -> ET.Element:
    text = render_junit(results, title="nightly")
    assert text.startswith('<?xml version="1.0" encoding="UTF-8"?>')
    return ET.fromstring(text.encode("utf-8"))


def _cases(root: ET.Element, scenario: str) -> dict[str, ET.Element]:
    return {c.get("name"): c for c in root.iter("testcase") if c.get("classname") == scenario}


def test_pass_and_fail_count_scenarios_times_checks():
    """2 scenarios × every check of CHECKS test cases; the 2 violated checks are the only
    failures."""
    root = _parse([pass_result(), fail_result()])
    assert root.tag == "testsuites" and root.get("name") == "nightly"
    cases = list(root.iter("testcase"))
    assert len(cases) == 2 * len(CHECKS)
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == (
        str(2 * len(CHECKS)),
        "2",
        "0",
    )
    assert [s.get("name") for s in root.iter("testsuite")] == ["reel_pass", "reel_fast_human"]
    failed = {(c.get("classname"), c.get("name")) for c in cases if c.find("failure") is not None}
    assert failed == {("reel_fast_human", "ssm"), ("reel_fast_human", "joint_velocity_limits")}
    assert not any(c.find("error") is not None for c in cases)


def test_failure_message_carries_the_worst_violation():
    """The ssm failure's message names t 1.25 s, panda_link4, forearm_right and margin -0.12."""
    root = _parse([fail_result()])
    failure = _cases(root, "reel_fast_human")["ssm"].find("failure")
    message = failure.get("message")
    for part in ("t = 1.25 s", "panda_link4", "forearm_right", "value 0.42 m/s", "-0.12 m/s"):
        assert part in message
    assert failure.get("type") == "ssm"
    assert failure.text.startswith("3 violation(s); worst: ")
    assert len(failure.text.splitlines()) == 4  # headline + every violation of the check


def test_error_verdict_gives_an_error_per_check():
    """An ERROR run without checks gets one <error> per known check, with the reason."""
    root = _parse([error_result()])
    cases = _cases(root, "reel_broken")
    assert list(cases) == list(CHECKS)
    for case in cases.values():
        error = case.find("error")
        assert error is not None and case.find("failure") is None
        assert error.get("message") == ERROR_MESSAGE
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == (
        str(len(CHECKS)),
        "0",
        str(len(CHECKS)),
    )
    assert root.find("testsuite/system-out").text == ERROR_MESSAGE


def test_zero_sample_check_is_an_error_not_a_pass():
    """A check that examined zero samples is an <error>; the reported ERROR marks all checks."""
    root = _parse([zero_sample_result()])
    cases = _cases(root, "reel_no_orientation")
    error = cases["path_orientation"].find("error")
    assert error is not None
    assert "path_orientation examined zero samples" in error.get("message")
    assert all(c.find("error") is not None for c in cases.values())


def test_zero_sample_check_in_failed_run_is_no_samples_error():
    """In a FAIL run, a zero-sample check is an error of type no-samples, not a pass."""
    r = fail_result()
    checks = tuple(
        dataclasses.replace(c, samples_checked=0) if c.name == "path_orientation" else c
        for c in r.checks
    )
    root = _parse([dataclasses.replace(r, checks=checks)])
    cases = _cases(root, "reel_fast_human")
    error = cases["path_orientation"].find("error")
    assert error.get("type") == "no-samples"
    assert (
        error.get("message") == "path_orientation: examined zero samples, so nothing was verified"
    )
    assert (root.get("failures"), root.get("errors")) == ("2", "1")


def test_incomplete_adds_a_failed_task_complete_case():
    """INCOMPLETE passes every check but fails an extra task_complete test case."""
    root = _parse([incomplete_result()])
    cases = _cases(root, "reel_blocked")
    assert len(cases) == len(CHECKS) + 1
    assert cases["task_complete"].find("failure").get("type") == "incomplete"
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == (
        str(len(CHECKS) + 1),
        "1",
        "0",
    )


def test_suite_counts_match_elements_and_time_is_execution_time():
    """Every <testsuite>'s counters equal its children; time is the run's execution time."""
    results = [pass_result(), fail_result(), incomplete_result(), error_result()]
    for suite in _parse(results).iter("testsuite"):
        cases = suite.findall("testcase")
        assert int(suite.get("tests")) == len(cases)
        assert int(suite.get("failures")) == sum(c.find("failure") is not None for c in cases)
        assert int(suite.get("errors")) == sum(c.find("error") is not None for c in cases)
    suite = _parse([pass_result()]).find("testsuite")
    assert suite.get("time") == "11.500"


def test_control_characters_and_markup_stay_well_formed():
    """Messages with control bytes, quotes and angle brackets still give well-formed XML."""
    r = dataclasses.replace(
        error_result(), scenario='a<b>&"c"', messages=("bad byte \x00\x1b here <x>",)
    )
    root = _parse([r])
    assert root.find("testsuite").get("name") == 'a<b>&"c"'
    message = root.find("testsuite/testcase/error").get("message")
    assert message == "bad byte \ufffd\ufffd here <x>"


def test_dashboards_parse_every_case_with_file_message_and_text(tmp_path):
    """junitparser (the parser behind GitHub's JUnit report actions) reads one case per
    scenario x check with its classname, file and time, and every failure and error has a
    message and a text body (what GitLab's merge-request widget displays)."""
    from junitparser import Error, Failure, JUnitXml

    failing = dataclasses.replace(fail_result(), inputs={"trajectory": "trajectories/reel.yaml"})
    results = [pass_result(), failing, incomplete_result(), error_result()]
    path = tmp_path / "junit.xml"
    path.write_text(render_junit(results), encoding="utf-8")
    xml = JUnitXml.fromfile(str(path))
    suites = list(xml)
    assert [s.name for s in suites] == [r.scenario for r in results]
    cases = {(c.classname, c.name): c for s in suites for c in s}
    assert len(cases) == 4 * len(CHECKS) + 1  # + task_complete of the INCOMPLETE run
    problems = [(key, res) for key, c in cases.items() for res in c.result]
    assert {type(res) for _, res in problems} == {Failure, Error}
    for key, res in problems:
        assert res.message and res.text and res.text.strip(), key
    ssm = cases[("reel_fast_human", "ssm")]
    assert ssm._elem.get("file") == "trajectories/reel.yaml" and ssm.time == 0
    assert "panda_link4" in ssm.result[0].text
    assert cases[("reel_pass", "ssm")].is_passed
    failures = sum(isinstance(res, Failure) for _, res in problems)
    errors = sum(isinstance(res, Error) for _, res in problems)
    assert (failures, errors) == (int(xml.failures), int(xml.errors))
