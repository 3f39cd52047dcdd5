"""Forward kinematics of many configurations at once, from the pinocchio model's placements.

The verifier needs joint frames and their velocities at every sample and, for the
continuous-time check, at many instants between samples. A Python loop over
``pin.forwardKinematics`` costs tens of microseconds per configuration, so this module walks
the kinematic tree once, vectorised over configurations, with numpy: for joint ``j`` with
parent ``p``, placement ``M_j = (R_M, t_M)`` (from ``model.jointPlacements``) and revolute axis
``a_j`` (joint frame)::

    R_j = R_p R_M Rot(a_j, q_j),      o_j = o_p + R_p t_M,
    omega_j = omega_p + u_j R_p R_M a_j,   v_j = v_p + omega_p x (o_j - o_p),

(``v_j`` the velocity of the joint origin, which lies on its own axis; all in the cell frame,
i.e. pinocchio's ``LOCAL_WORLD_ALIGNED`` convention). Only one-degree-of-freedom revolute
joints are handled (``RX``, ``RY``, ``RZ``, ``RevoluteUnaligned`` and their unbounded forms);
:func:`supports` says whether a model qualifies. The result is spot-checked against pinocchio
itself in :func:`ssmcheck.verify.kinematics.run_kinematics`, so this is a faster path to the
same numbers, not a second model. (Hand-written because pinocchio has no batched API.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BatchFk", "supports"]

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _axis(joint) -> np.ndarray | None:
    """Unit axis of a 1-DoF revolute joint in its own frame, None for other joints."""
    name = joint.shortname()
    for prefix in ("JointModelRUB", "JointModelR"):
        rest = name[len(prefix) :]
        if name.startswith(prefix) and rest in _AXES:
            return np.array(_AXES[rest])
    if name in ("JointModelRevoluteUnaligned", "JointModelRevoluteUnboundedUnaligned"):
        axis = np.asarray(joint.extract().axis, dtype=float)
        return axis / np.linalg.norm(axis)
    return None


def supports(model) -> bool:
    """True when every joint of ``model`` is a 1-DoF revolute joint (see the module doc)."""
    return all(_axis(model.joints[j]) is not None for j in range(1, model.njoints))


def _rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues rotation matrices about a fixed unit ``axis`` [-], (N, 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    x, y, z = axis
    C = 1.0 - c
    out = np.empty(angle.shape + (3, 3))
    out[..., 0, 0] = c + x * x * C
    out[..., 0, 1] = x * y * C - z * s
    out[..., 0, 2] = x * z * C + y * s
    out[..., 1, 0] = y * x * C + z * s
    out[..., 1, 1] = c + y * y * C
    out[..., 1, 2] = y * z * C - x * s
    out[..., 2, 0] = z * x * C - y * s
    out[..., 2, 1] = z * y * C + x * s
    out[..., 2, 2] = c + z * z * C
    return out


@dataclass(frozen=True, eq=False)
class BatchFk:
    """The tree of a revolute-joint pinocchio model, ready for batched evaluation.

    Attributes:
        parents: parent joint index of each joint (0 = universe), (nj,).
        placements: ``(R_M [-], t_M [m])`` of each joint in its parent's frame.
        axes: revolute axis of each joint in its own frame [-], (nj, 3).
        q_index: index of each joint's coordinate in ``q`` and ``u``, (nj,).
        lever: for each joint, ``|t_M|`` [m]: the fixed distance between its origin and its
            parent's origin (used for configuration-independent speed bounds).
    """

    parents: tuple[int, ...]
    placements: tuple[tuple[np.ndarray, np.ndarray], ...]
    axes: np.ndarray
    q_index: tuple[int, ...]
    lever: np.ndarray

    @classmethod
    def from_model(cls, model) -> BatchFk:
        """Read the tree of ``model`` (raises ValueError for unsupported joints)."""
        if not supports(model):
            raise ValueError("batched kinematics handles 1-DoF revolute joints only")
        parents, placements, axes, index, lever = [0], [(np.eye(3), np.zeros(3))], [], [-1], [0]
        axes.append(np.zeros(3))
        for j in range(1, model.njoints):
            M = model.jointPlacements[j]
            parents.append(int(model.parents[j]))
            placements.append((np.array(M.rotation), np.array(M.translation)))
            axes.append(_axis(model.joints[j]))
            index.append(int(model.joints[j].idx_q))
            lever.append(float(np.linalg.norm(M.translation)))
        return cls(tuple(parents), tuple(placements), np.array(axes), tuple(index), np.array(lever))

    def evaluate(
        self, q: np.ndarray, u: np.ndarray, joints: tuple[int, ...]
    ) -> tuple[np.ndarray, ...]:
        """Joint frames and velocities at ``N`` configurations.

        Args:
            q: joint positions [rad], (N, nq).
            u: joint velocities [rad/s], (N, nv).
            joints: joint indices wanted (any order).

        Returns:
            ``(origin [m] (N, J, 3), rotation [-] (N, J, 3, 3), linear [m/s] (N, J, 3),
            angular [rad/s] (N, J, 3))`` for the ``J`` joints asked, in the cell frame.
        """
        N = q.shape[0]
        need = set(joints)
        for j in sorted(joints, reverse=True):
            p = self.parents[j]
            while p > 0 and p not in need:
                need.add(p)
                p = self.parents[p]
        R = {0: np.broadcast_to(np.eye(3), (N, 3, 3))}
        o = {0: np.zeros((N, 3))}
        w = {0: np.zeros((N, 3))}
        v = {0: np.zeros((N, 3))}
        for j in sorted(need):
            p = self.parents[j]
            R_M, t_M = self.placements[j]
            Rp = R[p]
            base = Rp @ R_M  # (N, 3, 3): the joint frame before its own rotation
            o[j] = o[p] + Rp @ t_M
            axis_world = base @ self.axes[j]
            R[j] = base @ _rotation(self.axes[j], q[:, self.q_index[j]])
            v[j] = v[p] + np.cross(w[p], o[j] - o[p])
            w[j] = w[p] + u[:, self.q_index[j], None] * axis_world
        pick = list(joints)
        return (
            np.stack([o[j] for j in pick], axis=1),
            np.stack([R[j] for j in pick], axis=1),
            np.stack([v[j] for j in pick], axis=1),
            np.stack([w[j] for j in pick], axis=1),
        )

    def reach(self, joint: int) -> np.ndarray:
        """Per coordinate, an upper bound on the distance from that joint's axis origin to the
        origin of ``joint`` over every configuration [m], (nq,); 0 for joints not upstream.

        ``|o_joint - o_k| <= sum of the levers between them`` (rigid links).
        """
        out = np.zeros(len(self.q_index) - 1)
        chain, j = [], joint
        while j > 0:
            chain.append(j)
            j = self.parents[j]
        total = 0.0
        for j in chain:  # from ``joint`` up to the root
            out[self.q_index[j]] = total
            total += self.lever[j]
        return out
