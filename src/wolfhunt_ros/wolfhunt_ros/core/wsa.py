"""The wolf swarm algorithm: fitness, roles and virtual targets (paper section 3.1).

Everything here works on plain 2-D points (``tuple[float, float]``) with scalar ``math``
so that the headless simulator and a hunter process compute bit-identical virtual targets.
It holds the fitness, the leader election and antagonist balance (sections 3.1.1-3.1.2)
and each role's virtual target (eqs. 1-8, 17.a-c), each function citing its equations.
Equation numbers refer to the paper; ``shared/paper/EQUATIONS.md`` records how each
garbled equation was read.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from .scenario import Workspace, WsaParams
from .types import Point, Ring


class Role(enum.IntEnum):
    """A robot's role; the values are those of ``wolfhunt_msgs/RoleAssignment``."""

    LEADER = 0
    FOLLOWER = 1
    ANTAGONIST = 2

    @property
    def label(self) -> str:
        """Lower-case name, as written in traces."""
        return self.name.lower()


class Behaviour(enum.IntEnum):
    """What a role does this iteration; values as in ``wolfhunt_msgs/RoleAssignment``."""

    CHASING = 0
    SUMMONING = 1
    PREYING = 2
    SEARCHING = 3
    ENCIRCLING = 4


def fitness(position: Point, target: Point) -> float:
    """Odor concentration Φ(R, T) = -‖R - T‖ (section 3.1; higher is better)."""
    return -math.hypot(position[0] - target[0], position[1] - target[1])


def antagonist_bounds(n_robots: int, antagonism: float) -> tuple[int, int]:
    """Allowed antagonist counts ``[A_min, A_max]`` (section 3.1.2).

    The paper bounds the count by ``[(N-1)/(λ+1), (N-1)/λ]``. Counts are integers: the
    bounds are ``ceil`` of the lower and ``floor`` of the upper end; where that leaves no
    integer (e.g. N = 4, λ = 1.8), the count is ``ceil((N-1)/(λ+1))``. The count never
    exceeds the ``N - 1`` non-leaders.
    """
    if n_robots < 2:
        return (0, 0)
    low = math.ceil((n_robots - 1) / (antagonism + 1) - 1e-12)
    high = math.floor((n_robots - 1) / antagonism + 1e-12)
    low = min(low, n_robots - 1)
    return (low, max(low, min(high, n_robots - 1)))


@dataclass(frozen=True)
class RoleState:
    """The roles of one iteration (and, under ``encircle``, every robot's ring slot)."""

    leader: str
    roles: Mapping[str, Role]
    ring: Ring | None = None

    def antagonists(self) -> list[str]:
        """Names of the antagonists, in robot order."""
        return [name for name, role in self.roles.items() if role is Role.ANTAGONIST]


def assign_roles(
    names: Sequence[str],
    positions: Sequence[Point],
    target: Point,
    previous: RoleState | None,
    antagonism: float,
    antagonists: bool = True,
) -> RoleState:
    """Elect the leader by fitness and keep the antagonist count in bounds.

    Rules (section 3.1.1 and EQUATIONS.md): the robot of highest fitness leads; when a
    robot's fitness strictly exceeds the current leader's, it becomes leader and the
    ex-leader becomes an antagonist. A robot without a previous role (the first iteration,
    or a robot that joins) is a follower. Then, while there are more antagonists than
    allowed, the antagonist farthest from the target becomes a follower; while there are
    fewer, the follower nearest the target becomes an antagonist. Ties go to the robot
    listed first. Without ``antagonists`` (an ablation) the count is held at 0, so the
    ex-leader becomes a follower.
    """
    if not names:
        raise ValueError("assign_roles needs at least one robot")
    fit = {name: fitness(pos, target) for name, pos in zip(names, positions, strict=True)}
    best = max(names, key=lambda name: fit[name])  # max keeps the first of equals
    roles: dict[str, Role] = {}
    if previous is not None:
        roles = {name: previous.roles.get(name, Role.FOLLOWER) for name in names}
    else:
        roles = dict.fromkeys(names, Role.FOLLOWER)
    leader = previous.leader if previous is not None and previous.leader in fit else None
    if leader is None:
        leader = best
    elif fit[best] > fit[leader]:
        roles[leader] = Role.ANTAGONIST
        leader = best
    roles[leader] = Role.LEADER
    low, high = antagonist_bounds(len(names), antagonism) if antagonists else (0, 0)
    order = list(names)
    while sum(r is Role.ANTAGONIST for r in roles.values()) > high:
        farthest = min((n for n in order if roles[n] is Role.ANTAGONIST), key=fit.__getitem__)
        roles[farthest] = Role.FOLLOWER
    while sum(r is Role.ANTAGONIST for r in roles.values()) < low:
        nearest = max((n for n in order if roles[n] is Role.FOLLOWER), key=fit.__getitem__)
        roles[nearest] = Role.ANTAGONIST
    return RoleState(leader=leader, roles={name: roles[name] for name in names})


def convergence_distance(workspace: Workspace, convergence: float) -> float:
    """Eq. 5: ``D_conv = σ · (1/(max xs - min xs) + 1/(max ys - min ys))^-1``."""
    return convergence / (1.0 / workspace.width + 1.0 / workspace.height)


def step_vectors(workspace: Workspace, step_factor: float) -> tuple[Point, Point, Point]:
    """Eq. 8: ``β = (4/3)·γ = (1/2)·α = (range_x, range_y)·S``; returns ``(α, β, γ)``."""
    beta = (workspace.width * step_factor, workspace.height * step_factor)
    return ((2.0 * beta[0], 2.0 * beta[1]), beta, (0.75 * beta[0], 0.75 * beta[1]))


def behaviour_of(role: Role, distance_to_leader: float, d_conv: float) -> Behaviour:
    """The behaviour a role takes (section 3.1.3: summoning beyond ``D_conv``)."""
    if role is Role.LEADER:
        return Behaviour.CHASING
    if role is Role.ANTAGONIST:
        return Behaviour.SEARCHING
    return Behaviour.SUMMONING if distance_to_leader > d_conv else Behaviour.PREYING


def leader_bearing(antagonist: Point, leader: Point) -> float:
    """Eqs. 1-2: the bearing from the antagonist to the leader, mapped into ``[0, 2π)``.

    Eq. 1, ``Θ = 2·arctan(Δy / (sqrt(Δx² + Δy²) + Δx))`` with ``Δ = R^l - R^a``, is the
    half-angle form of ``atan2(Δy, Δx)``; eq. 2 adds ``2π`` to negative angles.
    """
    theta = math.atan2(leader[1] - antagonist[1], leader[0] - antagonist[0])
    return theta if theta >= 0.0 else theta + 2.0 * math.pi


def search_directions(bearing: float, directions: int, sector_low: int,
                      sector_high: int) -> range:
    """Eq. 4: the direction indices ``φ`` searched around the bearing.

    ``φ ∈ [ψ·Θ'/(2π) - l1, ψ·Θ'/(2π) + l2]``, with the centre rounded to the nearest
    integer (half away from zero).
    """
    centre = math.floor(directions * bearing / (2.0 * math.pi) + 0.5)
    return range(centre - sector_low, centre + sector_high + 1)


def search_candidate(position: Point, beta: Point, phi: int, directions: int) -> Point:
    """Eq. 3: ``R̃_φ = R^a + β ⊙ (cos(2πφ/ψ), sin(2πφ/ψ))``."""
    angle = 2.0 * math.pi * phi / directions
    return (position[0] + beta[0] * math.cos(angle), position[1] + beta[1] * math.sin(angle))


def antagonist_target(position: Point, leader: Point, target: Point, beta: Point,
                      params: WsaParams) -> Point:
    """The antagonist's virtual target (eqs. 1-4, 17.c).

    The candidate of highest fitness in the sector toward the leader, if it beats the
    antagonist's current fitness; otherwise its current position.
    """
    bearing = leader_bearing(position, leader)
    best, best_fit = position, fitness(position, target)
    for phi in search_directions(bearing, params.directions, params.sector_low,
                                 params.sector_high):
        candidate = search_candidate(position, beta, phi, params.directions)
        candidate_fit = fitness(candidate, target)
        if candidate_fit > best_fit:
            best, best_fit = candidate, candidate_fit
    return best


def summoning_target(position: Point, leader: Point, alpha: Point,
                     deviation: Point) -> Point:
    """Eq. 6: ``R^f + α ⊙ ε ⊙ (R^l - R^f) ⊙ |R^l - R^f|^-1``, per axis ``α_d·ε_d·sign(Δ_d)``."""
    return (
        position[0] + alpha[0] * deviation[0] * _sign(leader[0] - position[0]),
        position[1] + alpha[1] * deviation[1] * _sign(leader[1] - position[1]),
    )


def preying_target(position: Point, leader: Point, gamma: Point, encirclement: Point) -> Point:
    """Eq. 7: ``R^f + γ ⊙ (R^l - R^f) ⊙ τ``."""
    return (
        position[0] + gamma[0] * (leader[0] - position[0]) * encirclement[0],
        position[1] + gamma[1] * (leader[1] - position[1]) * encirclement[1],
    )


def encirclement_bound(iteration: int, max_iterations: int) -> float:
    """Upper bound of the encirclement vector τ (eq. 7): ``2 - i/max_iteration``."""
    return 2.0 - min(iteration, max_iterations) / max_iterations


def _sign(value: float) -> float:
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)


@dataclass(frozen=True)
class Decision:
    """A robot's decision for one iteration."""

    role: Role
    behaviour: Behaviour
    virtual_target: Point

    @staticmethod
    def hold(previous: Decision | None, position: Point) -> Decision:
        """Holding at ``position`` in the ``previous`` decision's role (none: a follower)."""
        if previous is None:
            return Decision(Role.FOLLOWER, Behaviour.PREYING, position)
        return Decision(previous.role, previous.behaviour, position)


def decide(
    role: Role,
    position: Point,
    leader: Point,
    target: Point,
    iteration: int,
    draws: tuple[float, float],
    params: WsaParams,
    workspace: Workspace,
    max_iterations: int,
) -> Decision:
    """The virtual target of one robot under its role (eqs. 3-8, 17.a-c).

    ``draws`` are the robot's two uniforms in ``[0, 1)`` of this iteration: the deviation
    vector of eq. 6 is ``ε = 1 - u`` (in ``(0, 1]``), the encirclement vector of eq. 7 is
    ``τ = u·(2 - i/max_iteration)``. The leader's own motion (a choice: the paper gives
    none) is the preying step aimed at the prey, ``R^l + γ ⊙ (T - R^l) ⊙ τ``. The virtual
    target is kept inside the workspace.
    """
    alpha, beta, gamma = step_vectors(workspace, params.step_factor)
    d_conv = convergence_distance(workspace, params.convergence)
    distance = math.hypot(leader[0] - position[0], leader[1] - position[1])
    behaviour = behaviour_of(role, distance, d_conv)
    bound = encirclement_bound(iteration, max_iterations)
    tau = (draws[0] * bound, draws[1] * bound)
    if behaviour is Behaviour.CHASING:
        vt = preying_target(position, target, gamma, tau)
    elif behaviour is Behaviour.SEARCHING:
        vt = antagonist_target(position, leader, target, beta, params)
    elif behaviour is Behaviour.SUMMONING:
        vt = summoning_target(position, leader, alpha, (1.0 - draws[0], 1.0 - draws[1]))
    else:
        vt = preying_target(position, leader, gamma, tau)
    clipped = (min(max(vt[0], workspace.x_min), workspace.x_max),
               min(max(vt[1], workspace.y_min), workspace.y_max))
    return Decision(role, behaviour, clipped)
