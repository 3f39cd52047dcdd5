"""The controller interface: ``command(t, q, s, human) -> Command`` (docs/design.md#nmpc).

Every controller sees only what is available at time ``t``: the robot state ``(q, s)`` and
the latest human measurement (already delayed by the sensor latency). It returns the joint
velocity command ``u`` and the path-speed scaling ``alpha`` held over the next control period.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ssmcheck.human import HumanCapsules

STATUS_OK = "ok"
STATUS_HUMAN_UNKNOWN = "human_unknown"  # tracking lost: safe stop (docs/design.md#verification)


@dataclass(frozen=True)
class PairLog:
    """What the controller saw for one robot capsule: its closest human capsule."""

    human: str  # human segment name ("" when nobody is in the cell)
    d: float  # separation [m]
    v_h: float  # human speed towards the robot [m/s]
    v_max: float  # eq. (6) bound [m/s]
    v_rh: float  # commanded robot speed towards the human [m/s]


@dataclass(frozen=True)
class Command:
    """One control period's command and how it was obtained."""

    u: np.ndarray  # (n,) joint velocities [rad/s]
    alpha: float  # path-speed scaling [-], in [0, 1]
    status: str  # STATUS_OK, STATUS_HUMAN_UNKNOWN or a solver failure reason
    solve_time: float  # [s] wall time spent computing the command
    pairs: tuple[PairLog, ...] = field(default=())  # per robot capsule, in capsule order

    @staticmethod
    def safe_stop(n: int, status: str, solve_time: float = 0.0) -> Command:
        """The always-compliant command ``u = 0, alpha = 0`` (docs/design.md#nmpc, failure)."""
        return Command(u=np.zeros(n), alpha=0.0, status=status, solve_time=solve_time)


class Controller(Protocol):
    """What the closed loop calls once per control period."""

    name: str
    segment_names: tuple[str, ...]  # human segment names (set by the closed loop, for logs)

    def command(self, t: float, q: np.ndarray, s: float, human: HumanCapsules) -> Command:
        """Command for ``[t, t + dt)`` from the state and the latest human measurement."""
        ...
