"""Eq. (6) over a whole held control period, for every human motion within the cell's
assumptions (the derivation is ``docs/robust-planner.md``; symbols follow it).

At ``t_k`` the controller holds ``u`` over ``[t_k, t_k + dt]`` and knows the human only up to
the frame stamped ``t_m <= t_k - latency``. Assumptions (all from the cell): every human point
moves at most ``v_h_max`` [m/s]; optionally the human velocity signal changes at most
``a_h_max`` [m/s^2]; revolute joints. For each robot capsule ``i`` x human capsule ``j``:

- human set: the measured capsule grown by ``rho_h = v_h_max (t_k + dt - t_m)``;
- robot set: the capsule at ``q_k`` grown by ``delta_i = dt w_i + A_i dt^2 / 2`` with
  ``w_i = max_e |J_e u|`` (axis endpoints ``e``) and the point-acceleration bound
  ``A_i = 2 U_i^2 rho_i exp(U_i dt)``, ``U_i = sum |u_l|`` over the joints moving ``i``,
  ``rho_i`` the largest distance of an endpoint from those joints' origins;
- separation: ``d >= d_lo = D - r_i - r_j - eps``, ``eps = rho_h + delta_i``, ``D`` the axis
  distance at ``t_k``;
- direction: ``n`` stays in the cone around ``n*`` (the normal at ``t_k``) of half-angle
  ``theta``, ``cos theta = 1 - eps / D`` (everything when ``D <= eps``);
- robot approach: ``v_rh <= max_e max_{n in cone} n . J_e u + A_i dt``;
- human approach: ``v_h <= v_h_max``, or with ``a_h_max`` and a velocity known at ``t_v``:
  ``min(v_h_max, max_e max_{n in cone} (-n . v_e) + a_h_max (t_k + dt - t_v))``.

The period is certified when ``v_rh`` bound ``<= v_max(d_lo, v_h bound)`` for every pair. Every
term grows with ``|u|``, so the certified part of a command is an interval of scalings
``lambda u``, found by bisection (:func:`PeriodBound.largest_scale`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ssmcheck.control import period_kernel
from ssmcheck.control.base import PairLog
from ssmcheck.control.capsule_pairs import pairwise_distances
from ssmcheck.errors import ProjectError
from ssmcheck.human import HumanCapsules
from ssmcheck.iso15066.ssm import SsmParameters, max_approach_speed
from ssmcheck.robot.model import RobotModel

_BISECTIONS = 30  # [-] scale resolution 1e-9


@dataclass(frozen=True)
class HumanAssumptions:
    """What the cell assumes about the person (the verifier assumes the same)."""

    v_h_max: float  # [m/s] bound on the speed of every human point (ISO 13855: 2.0)
    a_h_max: float | None = None  # [m/s^2] bound on the rate of change of the human velocity


class ChainGeometry:
    """Which joints move each robot capsule, and where their origins are (revolute only)."""

    def __init__(self, robot: RobotModel) -> None:
        model = robot.model
        for j in range(1, model.njoints):
            if model.joints[j].nv != 1 or "R" not in model.joints[j].shortname():
                raise ProjectError(
                    f"joint {model.names[j]!r} is not revolute: the period bound of "
                    "docs/robust-planner.md covers revolute joints only",
                    field="robot",
                )
        self.model = model
        self.data = model.createData()
        R, n = len(robot.capsules), robot.nq
        self.moves = np.zeros((R, n), dtype=bool)  # joint l moves capsule i
        self.joints: list[list[int]] = []
        for i, capsule in enumerate(robot.capsules):
            chain = [j for j in model.supports[capsule.joint_id] if j > 0]
            self.joints.append(chain)
            for j in chain:
                self.moves[i, model.joints[j].idx_v] = True

    def arm_lengths(self, q: np.ndarray, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        """(R,) ``rho_i`` [m]: largest distance of a capsule endpoint from a moving joint's
        origin (a point on its axis) at ``q``."""
        pin.forwardKinematics(self.model, self.data, q)
        origins = [self.data.oMi[j].translation for j in range(self.model.njoints)]
        rho = np.zeros(len(self.joints))
        for i, chain in enumerate(self.joints):
            if chain:
                o = np.array([origins[j] for j in chain])
                rho[i] = max(
                    np.max(np.linalg.norm(p0[i] - o, axis=1)),
                    np.max(np.linalg.norm(p1[i] - o, axis=1)),
                )
        return rho


def cone_max(v: np.ndarray, axis: np.ndarray, cos_t: np.ndarray, sin_t: np.ndarray):
    """``max n . v`` over unit ``n`` within angle ``theta`` of ``axis`` [unit of v].

    ``v`` (..., 3), ``axis`` (..., 3) unit, ``cos_t``/``sin_t`` (...) of ``theta``.
    """
    along = np.einsum("...a,...a->...", v, axis)
    norm = np.linalg.norm(v, axis=-1)
    across = np.sqrt(np.maximum(norm * norm - along * along, 0.0))
    inside = along >= cos_t * norm
    return np.where(inside, norm, cos_t * along + sin_t * across)


@dataclass(frozen=True)
class PeriodBound:
    """The geometry of one period at ``q_k`` and the measurement; evaluate commands on it.

    Shapes: R robot capsules, S human capsules, n joints.
    """

    D: np.ndarray  # (R, S) axis-to-axis distance at t_k [m]
    normal: np.ndarray  # (R, S, 3) n* robot -> human at t_k
    sigma: np.ndarray  # (R, S) closest point on the robot axis at t_k
    radii: np.ndarray  # (R, S) r_i + r_j [m]
    rho_h: float  # [m] human growth over the period
    J0: np.ndarray  # (R, 3, n) endpoint Jacobians at q_k
    J1: np.ndarray  # (R, 3, n)
    moves: np.ndarray  # (R, n) joints moving each capsule
    arm: np.ndarray  # (R,) rho_i [m]
    v_human: np.ndarray  # (2, S, 3) endpoint velocities of the measurement [m/s]
    v_age: np.ndarray  # (S,) t_k + dt - t_v [s]; inf where no velocity may be credited
    assumptions: HumanAssumptions
    params: SsmParameters
    dt: float  # [s]

    @staticmethod
    def build(
        t: float,
        dt: float,
        robot_p0: np.ndarray,
        robot_p1: np.ndarray,
        robot_radius: np.ndarray,
        J0: np.ndarray,
        J1: np.ndarray,
        chain: ChainGeometry,
        q: np.ndarray,
        human: HumanCapsules,
        assumptions: HumanAssumptions,
        params: SsmParameters,
        human_margin: float = 0.0,
    ) -> PeriodBound:
        """Geometry for the period ``[t, t + dt]`` from a measurement (T = 1)."""
        D, normal, sa, _ = pairwise_distances(
            robot_p0,
            robot_p1,
            np.zeros(len(robot_radius)),
            human.p0[0],
            human.p1[0],
            np.zeros(human.segment_count),
        )
        radii = robot_radius[:, None] + human.radius[0][None, :] + human_margin
        v_t = human.velocity_t[0]
        credit = np.isfinite(v_t) & ~human.reach[0] & (assumptions.a_h_max is not None)
        v_age = np.where(credit, t + dt - np.where(credit, v_t, 0.0), np.inf)
        return PeriodBound(
            D=np.array(D),
            normal=np.array(normal),
            sigma=np.array(sa),
            radii=radii,
            rho_h=assumptions.v_h_max * max(t + dt - float(human.t[0]), 0.0),
            J0=J0,
            J1=J1,
            moves=chain.moves,
            arm=chain.arm_lengths(q, robot_p0, robot_p1),
            v_human=np.stack([human.v0[0], human.v1[0]]),
            v_age=v_age,
            assumptions=assumptions,
            params=params,
            dt=dt,
        )

    # ------------------------------------------------------------------ evaluation
    def _robot_terms(self, u: np.ndarray):
        """Endpoint velocities (2, R, 3), acceleration bound A (R,), sweep delta (R,)."""
        v = np.stack([self.J0 @ u, self.J1 @ u])  # (2, R, 3) [m/s]
        U = self.moves.astype(float) @ np.abs(u)  # (R,) [rad/s]
        A = 2.0 * U * U * self.arm * np.exp(U * self.dt)  # [m/s^2]
        w = np.max(np.linalg.norm(v, axis=-1), axis=0)  # [m/s]
        delta = self.dt * w + 0.5 * A * self.dt**2  # [m]
        return v, A, delta

    def _cone(self, delta: np.ndarray):
        eps = self.rho_h + delta[:, None]  # (R, S) [m]
        D = self.D
        cos_t = np.where(D > eps, 1.0 - eps / np.maximum(D, 1e-300), -1.0)
        sin_t = np.sqrt(np.maximum(1.0 - cos_t * cos_t, 0.0))
        return eps, cos_t, sin_t

    def speed_limit(self, delta: np.ndarray, cos_t=None, sin_t=None):
        """``(v_max(d_lo, v_h bound), d_lo, v_h bound)``, each (R, S), for a robot sweep."""
        eps, c, s = self._cone(delta)
        if cos_t is not None:
            c, s = cos_t, sin_t
        d_lo = np.maximum(self.D - self.radii - eps, 0.0)
        a = self.assumptions
        p = self.params
        if p.v_h_mode == "constant":
            finite = np.isfinite(self.v_age)[None, :]
            v_h = np.where(finite, p.v_h_constant, max(p.v_h_constant, a.v_h_max))
            v_h = np.broadcast_to(v_h, d_lo.shape)
        elif a.a_h_max is None:
            v_h = np.full(d_lo.shape, a.v_h_max)
        else:
            towards = np.maximum(
                cone_max(-self.v_human[0][None], self.normal, c, s),
                cone_max(-self.v_human[1][None], self.normal, c, s),
            )
            with np.errstate(invalid="ignore"):
                grown = np.maximum(towards, 0.0) + a.a_h_max * self.v_age[None, :]
            v_h = np.where(np.isfinite(grown), np.minimum(grown, a.v_h_max), a.v_h_max)
        return max_approach_speed(d_lo, v_h, p), d_lo, v_h

    def margins(self, u: np.ndarray) -> np.ndarray:
        """(R, S) ``v_max`` bound minus ``v_rh`` bound [m/s] over the whole period (>= 0:
        certified)."""
        v, A, delta = self._robot_terms(np.asarray(u, float))
        eps, c, s = self._cone(delta)
        limit, _, _ = self.speed_limit(delta)
        approach = (
            np.maximum(
                cone_max(v[0][:, None], self.normal, c, s),
                cone_max(v[1][:, None], self.normal, c, s),
            )
            + (A * self.dt)[:, None]
        )
        return limit - approach

    def _kernel_args(self) -> tuple:
        """The bound's data as :mod:`.period_kernel` takes it."""
        a, p = self.assumptions, self.params
        kind = 2 if p.v_h_mode == "constant" else (0 if a.a_h_max is None else 1)
        return (
            self.J0, self.J1, self.moves, self.arm, float(self.dt), float(self.rho_h), self.D,
            self.radii, self.normal, self.v_human, self.v_age, kind, float(p.v_h_constant),
            float(a.v_h_max), np.nan if a.a_h_max is None else float(a.a_h_max),
            float(p.a_max), float(p.T_r), float(p.static_margin),
        )  # fmt: skip

    def certified(self, u: np.ndarray) -> bool:
        """True when eq. (6) holds over the whole period for every admissible human: all
        :meth:`margins` >= 0 (evaluated by the compiled :func:`.period_kernel.certified`)."""
        if not self.D.size:
            return True
        return bool(period_kernel.certified(np.asarray(u, float), *self._kernel_args()))

    def largest_scale(self, u: np.ndarray) -> float:
        """Largest ``lambda`` in [0, 1] (to 1e-9) with ``lambda u`` certified: bisection on
        :meth:`certified`, compiled (:func:`.period_kernel.largest_scale`)."""
        if self.D.size == 0:
            return 1.0
        u = np.asarray(u, float)
        return float(period_kernel.largest_scale(u, *self._kernel_args(), _BISECTIONS))

    def rows(self, u_guess: np.ndarray):
        """Linear rows ``G u <= h`` approximating the certificate around ``u_guess``.

        ``G`` (R, S, n): ``cos theta n*^T J_c + sin theta g^T J_c`` with ``g`` the direction of
        the guess' motion across ``n*`` (0 when the guess does not move across); ``h`` (R, S):
        the ``v_max`` bound with the guess' sweep, minus ``A dt``. The certificate, not these
        rows, decides what is executed.
        """
        v, A, delta = self._robot_terms(np.asarray(u_guess, float))
        eps, c, s = self._cone(delta)
        limit, _, _ = self.speed_limit(delta)
        sig = self.sigma[..., None, None]
        Jc = (1.0 - sig) * self.J0[:, None] + sig * self.J1[:, None]  # (R, S, 3, n)
        vc = np.einsum("rsan,n->rsa", Jc, u_guess)
        across = vc - np.einsum("rsa,rsa->rs", vc, self.normal)[..., None] * self.normal
        size = np.linalg.norm(across, axis=-1, keepdims=True)
        g = np.where(size > 1e-9, across / np.maximum(size, 1e-300), 0.0)
        full = c <= -1.0  # every direction possible: constrain along n* (the certificate
        c, s = np.where(full, 1.0, c), np.where(full, 0.0, s)  # then stops the capsule)
        direction = c[..., None] * self.normal + s[..., None] * g
        G = np.einsum("rsa,rsan->rsn", direction, Jc)
        return G, limit - (A * self.dt)[:, None]

    def v_h_floor(self) -> np.ndarray:
        """(S,) approach speed [m/s] the prediction of later stages assumes at least: the
        velocity-independent part of the stage-0 bound (``v_h_max`` without ``a_h_max``)."""
        a = self.assumptions
        if a.a_h_max is None:
            return np.full(self.v_age.shape, a.v_h_max)
        return np.minimum(a.a_h_max * self.v_age, a.v_h_max)

    def pair_logs(self, u: np.ndarray, names: tuple[str, ...]) -> tuple[PairLog, ...]:
        """Per robot capsule, its least-margin human capsule with the certified quantities:
        ``d`` = the separation bound, ``v_h``/``v_max`` the bounds used, ``v_rh`` the bound
        on the approach speed over the period."""
        u = np.asarray(u, float)
        margin = self.margins(u)
        _, _, delta = self._robot_terms(u)
        limit, d_lo, v_h = self.speed_limit(delta)
        worst = np.argmin(margin, axis=1)
        return tuple(
            PairLog(
                names[j],
                float(d_lo[i, j]),
                float(v_h[i, j]),
                float(limit[i, j]),
                float(limit[i, j] - margin[i, j]),
            )
            for i, j in enumerate(worst)
        )
