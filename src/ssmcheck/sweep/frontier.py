"""What a sweep says, per trajectory and controller: the compliance frontier and the costs.

Within one (trajectory, controller) group, a *parameter set* is one combination of the swept
values (the controller excluded); it was run against every human trace of the project.

- A set is **compliant** when every one of its traces is PASS (an ERROR, FAIL or INCOMPLETE
  trace, or a missing one, makes it non-compliant). The *compliance frontier* is the list of
  compliant sets; the fastest of them (smallest worst-case execution time; all of them if
  tied) are marked.
- Its **cost** is the worst-case execution time over its traces [s] (and the slowdown against
  the nominal duration [-]).
- Its **worst trace** is the trace whose point is worst: most severe verdict
  (ERROR > FAIL > INCOMPLETE > PASS), then smallest SSM margin [m/s], then longest execution.
- **Cycle time vs a parameter**: for each value of a swept parameter, the worst-case execution
  times of the sets that have that value (min, median, max) and how many are compliant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["GroupSummary", "ParameterEffect", "SetSummary", "summarise"]

_SEVERITY = {"PASS": 0, "INCOMPLETE": 1, "FAIL": 2, "ERROR": 3}


@dataclass(frozen=True)
class SetSummary:
    """One parameter set within a group."""

    label: str
    values: dict[str, Any]  # swept key -> value (controller excluded)
    traces: int  # traces run
    expected: int  # traces of the group (a set with fewer is incomplete)
    passed: int
    compliant: bool  # every expected trace PASS
    worst_time: float  # [s] max execution time over the traces
    worst_slowdown: float  # [-]
    worst_trace: str
    worst_verdict: str
    worst_margin: float  # [m/s] SSM margin (at the samples) of the worst trace
    worst_check: str = ""  # first failed check of the worst trace ("" when none failed)
    fastest: bool = False  # a fastest compliant set of its group


@dataclass(frozen=True)
class ParameterEffect:
    """Worst-case execution times of the sets sharing one value of a swept parameter."""

    value: Any
    sets: int
    compliant: int
    time_min: float  # [s]
    time_median: float  # [s]
    time_max: float  # [s]


@dataclass(frozen=True)
class GroupSummary:
    """The sweep's findings for one trajectory and controller."""

    trajectory: str
    controller: str
    traces: tuple[str, ...]
    sets: tuple[SetSummary, ...]  # compliant first (fastest first), then the others
    effects: dict[str, tuple[ParameterEffect, ...]]  # swept key -> per value

    @property
    def frontier(self) -> tuple[SetSummary, ...]:
        """The compliant parameter sets."""
        return tuple(s for s in self.sets if s.compliant)


def summarise(table: pd.DataFrame, keys: tuple[str, ...]) -> list[GroupSummary]:
    """One :class:`GroupSummary` per (trajectory, controller) of ``table`` (:mod:`.table`)."""
    swept = [k for k in keys if k != "controller"]
    groups = []
    if table.empty:
        return groups
    for (trajectory, controller), group in table.groupby(["trajectory", "controller"], sort=True):
        traces = tuple(sorted(group["human"].unique()))
        sets = [
            _set(label, rows, swept, len(traces))
            for label, rows in group.groupby("parameters", sort=False)
        ]
        compliant = sorted((s for s in sets if s.compliant), key=lambda s: (s.worst_time, s.label))
        others = sorted(
            (s for s in sets if not s.compliant),
            key=lambda s: (-_SEVERITY[s.worst_verdict], s.worst_margin, s.label),
        )
        best = compliant[0].worst_time if compliant else math.nan
        compliant = [replace(s, fastest=True) if s.worst_time == best else s for s in compliant]
        ordered = tuple(compliant + others)
        effects = {k: _effects(ordered, k) for k in swept}
        groups.append(GroupSummary(str(trajectory), str(controller), traces, ordered, effects))
    return groups


def _set(label: str, rows: pd.DataFrame, swept: list[str], expected: int) -> SetSummary:
    first = rows.iloc[0]
    values = {k: first[k] for k in swept if k in rows and not _missing(first[k])}
    order = rows.assign(
        _severity=rows["verdict"].map(_SEVERITY),
        _margin=rows["worst_ssm_margin"].fillna(math.inf),
        _time=-rows["execution_time"].fillna(math.inf),
    ).sort_values(["_severity", "_margin", "_time"], ascending=[False, True, True])
    worst = order.iloc[0]
    passed = int((rows["verdict"] == "PASS").sum())
    times = rows["execution_time"].to_numpy(dtype=float)
    slowdowns = rows["slowdown"].to_numpy(dtype=float)
    return SetSummary(
        label=str(label),
        values=values,
        traces=len(rows),
        expected=expected,
        passed=passed,
        compliant=passed == len(rows) == expected,
        worst_time=float(np.max(times)) if np.all(np.isfinite(times)) else math.nan,
        worst_slowdown=float(np.max(slowdowns)) if np.all(np.isfinite(slowdowns)) else math.nan,
        worst_trace=str(worst["human"]),
        worst_verdict=str(worst["verdict"]),
        worst_margin=float(worst["worst_ssm_margin"]),
        worst_check=str(worst.get("failed_check", "") or ""),
    )


def _effects(sets: tuple[SetSummary, ...], key: str) -> tuple[ParameterEffect, ...]:
    by_value: dict[Any, list[SetSummary]] = {}
    for s in sets:
        if key in s.values:
            by_value.setdefault(s.values[key], []).append(s)
    out = []
    for value in sorted(by_value, key=_sort_key):
        members = by_value[value]
        times = np.array([s.worst_time for s in members], dtype=float)
        finite = times[np.isfinite(times)]
        stat = (
            (float(finite.min()), float(np.median(finite)), float(finite.max()))
            if finite.size
            else (math.nan,) * 3
        )
        out.append(ParameterEffect(value, len(members), sum(s.compliant for s in members), *stat))
    return tuple(out)


def _sort_key(value: Any) -> tuple:
    return (0, float(value), "") if isinstance(value, int | float) else (1, 0.0, str(value))


def _missing(value: Any) -> bool:
    return value is None or value == "" or (isinstance(value, float) and math.isnan(value))
