"""What the team sees of the world: the poses it is sent, noisy, late and lost.

Beyond the paper, whose robots know every pose exactly and at once. The ``sensing``
section of a scenario (:class:`~wolfhunt_ros.core.scenario.SensingParams`) makes them
imperfect, as a real team's localization and network are. At each control step the world
takes a **sample** of its true state, every robot's position and (diff_drive) heading and
every prey's position, each with Gaussian noise of its own:

    x̃ = clip(x + σ_p·n_x),  ỹ = clip(y + σ_p·n_y)                    (S1)
    θ̃ = wrap(θ + σ_θ·n_θ)                                             (S2)

``clip`` keeps the point inside the workspace (a pose outside it is refused by the
hunters' checks), ``wrap`` the heading in ``(-π, π]``. The world then publishes the sample
of ``d`` control steps before,

    d = ⌈pose_delay / dt⌉                                              (S3)

(it publishes once per control step, so a delay is rounded up to whole steps; before the
hunt the robots stood at their starts, so the first ``d`` steps publish the start's
sample). Each pose it publishes is lost with probability ``pose_drop``, each robot's and
each prey's independently at every step (S4); a receiver keeps the last pose it got. The
first step's poses are never lost: there is nothing yet to keep.

:class:`Sensing` does this for both runs: the headless loop gives its hunters and
coordinator what it returns, and the world node publishes it (in real time a lost pose is
not sent; in lockstep, where every step waits for every pose, the world sends the pose
the receivers keep, which they then compute with exactly as the headless loop does). The
trace, the capture and the contacts are judged on the true state.

**The clearance guard on late poses.** The guard (:func:`~wolfhunt_ros.core.apf.speed_limit`)
lets a step cover at most the fraction ``f`` (``apf.clearance_step``) of a clearance
measured at that step. A pose up to ``s`` steps old,

    s = d + ⌈p / (1 - p)⌉   (p = pose_drop; the second term 0 when p = 0)   (S5)

(the delay's steps, and the mean run of losses ``p/(1-p)`` rounded up, the steps a
receiver keeps a pose on average once one is lost) caps a step with a clearance that the
``s`` steps since its sample may already have used up. Each hunter therefore divides the
fraction among them:

    f' = f / (1 + s)                                                   (S6)

so that the ``1 + s`` steps a sample's clearance governs take at most ``f`` of it between
them, as one step takes of an exact pose's. A real-time hunter adds one step to ``s`` (the
world applies its command at the tick after the poses it answers), and on MuJoCo every
hunter adds the steps a body slides on past its command (eq. E2 of
:mod:`~wolfhunt_ros.core.physics`). It is a rule, measured rather than proved: a run of
losses longer than the mean is not covered, nor is noise (a noisy clearance may be
over-estimated; the robustness page measures both). The hunters read ``pose_delay`` and
``pose_drop`` from the config, as a team configures its localization's latency, never the
poses' truth.

**Determinism.** The draws come from the run's seed, from a stream of their own
(:func:`~wolfhunt_ros.core.rng.agent_generator` of ``"sensing"``), in a fixed order at
every step: the position normals of every robot then every prey, ``(n_x, n_y)`` each; the
heading normals of every robot (diff_drive); the loss uniforms of every robot then every
prey. Ideal sensing (every parameter 0) draws nothing and returns the truth itself.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .drive import wrap_headings, yaw_quaternions
from .fidelity import SensingParams
from .rng import agent_generator
from .scenario import ApfParams, Scenario
from .types import Array, Point

STREAM = "sensing"
"""The name of the sensing draws' random stream."""


def delay_steps(pose_delay: float, control_period: float) -> int:
    """Eq. S3: the delay in whole control steps, rounded up (within rounding of a step)."""
    return max(0, math.ceil(pose_delay / control_period - 1e-9))


def exact_poses(scenario: Scenario) -> bool:
    """Whether the team is given the true poses, at once and every one (the paper's)."""
    params = scenario.sensing
    return (params.pose_noise == 0.0 and params.yaw_noise == 0.0 and params.pose_drop == 0.0
            and delay_steps(params.pose_delay, scenario.control_period) == 0)


def stale_steps(params: SensingParams, control_period: float) -> int:
    """Eq. S5: the control steps a pose the hunters use may be old."""
    losses = math.ceil(params.pose_drop / (1.0 - params.pose_drop)) if params.pose_drop else 0
    return delay_steps(params.pose_delay, control_period) + losses


@functools.lru_cache(maxsize=64)
def guarded_apf(apf: ApfParams, params: SensingParams, control_period: float,
                lag: int = 0) -> ApfParams:
    """The APF parameters the hunters use: ``clearance_step`` divided as eq. S6 says.

    ``lag``: control steps a command waits before it is applied, on top of the poses' age
    (a real-time hunter's command answers the poses of the tick before: 1). ``apf`` itself
    under exact, timely poses.
    """
    stale = stale_steps(params, control_period) + lag
    if stale == 0:
        return apf
    return dataclasses.replace(apf, clearance_step=apf.clearance_step / (1 + stale))


@dataclass(frozen=True)
class Observation:
    """The poses the team is given at one control step.

    ``positions`` are the robots' rows, ``headings`` their headings (``None`` for
    holonomic robots), ``targets`` every prey's position; ``delivered`` says, for every
    robot then every prey, whether its pose of this step got through (if not, the values
    are the last that did).
    """

    positions: Array
    headings: Array | None
    targets: list[Point]
    delivered: tuple[bool, ...]

    @property
    def orientations(self) -> Array | None:
        """Each robot's yaw quaternion ``(z, w)`` as its pose carries it (diff_drive)."""
        return yaw_quaternions(self.headings) if self.headings is not None else None


@dataclass(frozen=True)
class _Sample:
    positions: Array
    headings: Array | None
    targets: Array


class Sensing:
    """Eqs. S1-S4 over a run: one :meth:`observe` per control step."""

    def __init__(self, scenario: Scenario, seed: int) -> None:
        params = scenario.sensing
        self.ideal = exact_poses(scenario)
        self._params = params
        self._workspace = scenario.workspace
        self._generator = agent_generator(seed, STREAM)
        # A delay longer than the run shows the start's sample throughout, as the run's
        # length does: the buffer is no longer than that (eq. S3's steps may be billions).
        run_steps = scenario.max_iterations * scenario.steps_per_iteration
        self._samples: deque[_Sample] = deque(
            maxlen=min(delay_steps(params.pose_delay, scenario.control_period), run_steps) + 1)
        self._kept: Observation | None = None

    def observe(self, positions: Array, headings: Array | None,
                targets: Sequence[Point]) -> Observation:
        """This step's observation of the true state (robots' rows, headings, prey)."""
        n, m = positions.shape[0], len(targets)
        if self.ideal:
            return Observation(positions, headings, list(targets), (True,) * (n + m))
        sample = self._sample(positions, headings, np.array(targets, dtype=np.float64))
        if not self._samples:  # before the hunt: the start's sample, as long as the delay
            self._samples.extend([sample] * self._samples.maxlen)  # type: ignore[operator]
        self._samples.append(sample)
        late = self._samples[0]
        lost = self._generator.random(n + m) < self._params.pose_drop  # S4
        kept = self._kept
        if kept is None or not lost.any():
            delivered = (True,) * (n + m)
            seen = Observation(late.positions, late.headings,
                               [(float(x), float(y)) for x, y in late.targets.tolist()],
                               delivered)
        else:
            through = ~lost
            rows = np.where(through[:n, None], late.positions, kept.positions)
            seen_headings = (None if late.headings is None or kept.headings is None
                             else np.where(through[:n], late.headings, kept.headings))
            seen_targets = [(float(x), float(y)) if through[n + k] else kept.targets[k]
                            for k, (x, y) in enumerate(late.targets.tolist())]
            seen = Observation(rows, seen_headings, seen_targets,
                               tuple(bool(t) for t in through))
        self._kept = seen
        return seen

    def _sample(self, positions: Array, headings: Array | None, targets: Array) -> _Sample:
        """Eqs. S1-S2: the true state with this step's noise."""
        params, ws = self._params, self._workspace
        n = positions.shape[0]
        noise = self._generator.standard_normal((n + targets.shape[0], 2))
        points = np.concatenate([positions, targets.reshape(-1, 2)]) + params.pose_noise * noise
        points[:, 0] = np.clip(points[:, 0], ws.x_min, ws.x_max)
        points[:, 1] = np.clip(points[:, 1], ws.y_min, ws.y_max)
        noisy_headings = None
        if headings is not None:
            noisy_headings = wrap_headings(
                headings + params.yaw_noise * self._generator.standard_normal(n))
        return _Sample(points[:n], noisy_headings, points[n:])
