"""wolfhunt-plot: the paper's figures and an animation of a hunt, from a bag or a trace.

Draws, without a display (matplotlib's Agg backend):

* ``trajectories.png``: the paths with obstacles, starts and the capture point (Figs. 12, 14);
  diff-drive robots (a trace with headings) start and end as arrows along their headings;
* ``best_cost.png``: the distance of the robot closest to the prey per iteration (Fig. 13);
* ``distance_to_prey.png``: each robot's distance to the prey (Fig. 19);
* ``distance_to_obstacles.png``: each robot's distance to the nearest obstacle's surface
  (Fig. 20), with the robot radius (contact) marked;
* ``roles.png``: each robot's role per iteration;
* ``hunt.png``: a summary of four of them on one page;
* ``hunt.gif``: the hunt, one frame per iteration (diff-drive robots as arrows).

With several prey each prey has its path, capture point and best cost, and each robot's
distance is to its own prey (the one its pack hunts at that iteration).

The input is a bag folder (rosbag2, as ``wolfhunt-record`` or ``run_demo.sh`` write it;
its ``/wolfhunt/scenario`` topic gives the obstacles), a trace (``trace.jsonl`` of
``wolfhunt-sim --trace`` or of a run), or a run folder of ``run_demo.sh``. A trace needs
its scenario: ``--config``, else the ``scenario.yaml`` beside it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402 - the backend must be chosen first
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402
from matplotlib.artist import Artist  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.collections import PathCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402
from matplotlib.quiver import Quiver  # noqa: E402

from ..cli import counted  # noqa: E402
from ..core.config import ConfigError  # noqa: E402
from ..core.io import unwritable_reason  # noqa: E402
from ..core.prey import prey_name  # noqa: E402
from ..core.scenario import Scenario  # noqa: E402
from .bagfile import BagError, NotABagError  # noqa: E402
from .plot_input import Hunt, load_input  # noqa: E402

#: Every figure is drawn at this size and resolution: 960 x 720 pixels.
FIGSIZE = (9.6, 7.2)
DPI = 100
#: The animation is drawn smaller (576 x 432 pixels): a frame takes a third of the time.
GIF_DPI = 60
#: The margin around a hunt that :func:`view` zooms to, as a fraction of its span.
VIEW_MARGIN = 0.15
#: As in the scene markers.
ROLE_COLOURS = {"leader": "tab:red", "follower": "tab:blue", "antagonist": "tab:orange"}
ROLE_ORDER = ("leader", "follower", "antagonist")
PREY_COLOUR = "black"
#: A heading arrow's length, in robot radii.
ARROW_RADII = 4.0
#: Each prey's path (the first prey's, the only one with one prey, dashed).
PREY_STYLES = ("--", ":", "-.")
#: Each prey's best cost (the first prey's, the only one with one prey, purple).
BEST_COST_COLOURS = ("tab:purple", "tab:brown", "tab:olive", "tab:cyan", "tab:pink")


def _colours(names: Sequence[str]) -> dict[str, str]:
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {n: cycle[i % len(cycle)] for i, n in enumerate(names)}


def view(hunt: Hunt, scenario: Scenario) -> tuple[float, float, float, float]:
    """The part of the plane the scene panels show: ``(x_min, x_max, y_min, y_max)``.

    The workspace, but where what the hunt covers (every path, every virtual target, and
    the obstacles that reach into their box, with a margin of :data:`VIEW_MARGIN` of its
    span and at least a capture radius) spans less than half the workspace's side: then a
    square around it, within the workspace (an open field's hunt is a speck in its field).
    """
    ws = scenario.workspace
    points = np.concatenate([hunt.positions.reshape(-1, 2), hunt.targets.reshape(-1, 2),
                             hunt.virtual_targets.reshape(-1, 2)])
    box = points.min(axis=0), points.max(axis=0)
    low, high = box
    for o in scenario.obstacles:
        centre = np.asarray(o.center)
        if np.linalg.norm(centre - np.clip(centre, *box)) < o.radius:  # reaches into it
            low, high = np.minimum(low, centre - o.radius), np.maximum(high, centre + o.radius)
    span = float(max(high - low))
    side = min(ws.x_max - ws.x_min, ws.y_max - ws.y_min)
    half = 0.5 * span + max(VIEW_MARGIN * span, scenario.capture.radius)
    if span >= 0.5 * side or 2.0 * half >= side:
        return (ws.x_min, ws.x_max, ws.y_min, ws.y_max)
    centre = 0.5 * (low + high)
    x = min(max(float(centre[0]), ws.x_min + half), ws.x_max - half)
    y = min(max(float(centre[1]), ws.y_min + half), ws.y_max - half)
    return (x - half, x + half, y - half, y + half)


def draw_scene(ax: Axes, scenario: Scenario, hunt: Hunt) -> None:
    """The workspace and its obstacles, to scale, in the hunt's :func:`view`."""
    ws = scenario.workspace
    ax.add_patch(Rectangle((ws.x_min, ws.y_min), ws.x_max - ws.x_min, ws.y_max - ws.y_min,
                           fill=False, edgecolor="0.3"))
    for o in scenario.obstacles:
        ax.add_patch(Circle(o.center, o.radius, facecolor="0.6", edgecolor="0.3"))
    x_min, x_max, y_min, y_max = view(hunt, scenario)
    ax.set_xlim(x_min, x_max)
    ax.set_ylim(y_min, y_max)
    ax.set_aspect("equal")
    ax.set_xlabel("x (units)")
    ax.set_ylabel("y (units)")


def pose_arrows(ax: Axes, positions: np.ndarray, headings: np.ndarray, colours: list[str],
                scenario: Scenario) -> Quiver:
    """An arrow per robot from its position along its heading, :data:`ARROW_RADII` long."""
    length = ARROW_RADII * scenario.robot.radius
    return ax.quiver(positions[:, 0], positions[:, 1], np.cos(headings), np.sin(headings),
                     color=colours, angles="xy", scale_units="xy", scale=1.0 / length,
                     width=0.004, zorder=3)


def draw_trajectories(ax: Axes, hunt: Hunt, scenario: Scenario) -> None:
    """Paths, starts (circles), ends (squares), the prey's path and the capture point.

    Diff-drive robots start and end as arrows along their headings instead.
    """
    draw_scene(ax, scenario, hunt)
    colours = _colours(hunt.names)
    for i, name in enumerate(hunt.names):
        path = hunt.positions[:, i]
        ax.plot(path[:, 0], path[:, 1], color=colours[name], label=name)
        if hunt.headings is None:
            ax.plot(*path[0], "o", color=colours[name])
            ax.plot(*path[-1], "s", color=colours[name])
    if hunt.headings is not None:
        for k in (0, -1):
            pose_arrows(ax, hunt.positions[k], hunt.headings[k], list(colours.values()),
                        scenario)
    several = len(hunt.caught) > 1
    for k in range(len(hunt.caught)):
        path = hunt.targets[:, k]
        ax.plot(path[:, 0], path[:, 1], PREY_STYLES[k % len(PREY_STYLES)], color=PREY_COLOUR,
                label=_prey_label(hunt, k))
        ax.plot(*path[0], "o", color=PREY_COLOUR)
        capture = hunt.capture_position(k)
        if capture is not None:
            ax.plot(*capture, "*", color="gold", markeredgecolor="black", markersize=16,
                    label=f"capture{f' of {prey_name(k)}' if several else ''} "
                    f"(iteration {hunt.caught[k]})")
    ax.set_title("Trajectories")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")


def _per_robot(ax: Axes, hunt: Hunt, values: np.ndarray, title: str, ylabel: str,
               reference: tuple[float, str, str]) -> None:
    """One line a robot over the iterations, and a horizontal ``(value, label, colour)``."""
    colours = _colours(hunt.names)
    for i, name in enumerate(hunt.names):
        ax.plot(hunt.iterations, values[:, i], color=colours[name], label=name)
    value, label, colour = reference
    ax.axhline(value, color=colour, linestyle=":", label=label)
    ax.set_title(title)
    ax.set_xlabel("iteration")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")


def _prey_label(hunt: Hunt, prey: int) -> str:
    return "prey" if len(hunt.caught) == 1 else f"prey {prey_name(prey)}"


def draw_best_cost(ax: Axes, hunt: Hunt) -> None:
    """Fig. 13: the distance of the robot closest to the prey (each prey's)."""
    cost = hunt.best_cost()
    for k in range(len(hunt.caught)):
        ax.plot(hunt.iterations, cost[:, k], color=BEST_COST_COLOURS[k % len(BEST_COST_COLOURS)],
                label=_prey_label(hunt, k))
    ax.set_title("Best cost (distance of the closest robot to the prey)")
    ax.set_xlabel("iteration")
    ax.set_ylabel("best cost (units)")
    ax.grid(alpha=0.3)
    if len(hunt.caught) > 1:
        ax.legend(fontsize="small")


def draw_distance_to_prey(ax: Axes, hunt: Hunt, scenario: Scenario) -> None:
    """Fig. 19: each robot's distance to the prey (its own), with the capture radius."""
    _per_robot(ax, hunt, hunt.distance_to_prey(), "Distance to the prey"
               + (" (each robot's own)" if len(hunt.caught) > 1 else ""), "distance (units)",
               (scenario.capture.radius, "capture radius", "0.4"))


def draw_distance_to_obstacles(ax: Axes, hunt: Hunt, scenario: Scenario) -> None:
    """Fig. 20: each robot's distance to the nearest obstacle surface, contact marked.

    A scene without obstacles says so in the panel.
    """
    if not scenario.obstacles:
        ax.set_title("Distance to the nearest obstacle")
        ax.text(0.5, 0.5, "no obstacles in the scene", ha="center", va="center",
                transform=ax.transAxes, color="0.4")
        ax.set_axis_off()
        return
    _per_robot(ax, hunt, hunt.obstacle_distance(scenario), "Distance to the nearest obstacle",
               "distance to its surface (units)",
               (scenario.robot.radius, "robot radius (contact)", "tab:red"))


def draw_roles(ax: Axes, hunt: Hunt) -> None:
    """Each robot's role per iteration, one row a robot."""
    for row, name in enumerate(hunt.names):
        for role in ROLE_ORDER:
            its = [it for it, roles in zip(hunt.iterations, hunt.roles, strict=True)
                   if roles[name] == role]
            ax.scatter(its, [row] * len(its), color=ROLE_COLOURS[role], marker="s", s=30,
                       label=role if row == 0 else None)
    ax.set_yticks(range(len(hunt.names)), hunt.names)
    ax.set_ylim(-0.5, len(hunt.names) + 0.3)  # a free band on top for the legend
    ax.set_xlabel("iteration")
    ax.set_title("Roles")
    ax.legend(loc="upper center", fontsize="small", ncols=3)


def _figure() -> tuple[Figure, Axes]:
    fig, ax = plt.subplots(figsize=FIGSIZE, dpi=DPI, layout="constrained")
    return fig, ax


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def summary_title(hunt: Hunt, seed: int | None, limit: int | None = None) -> str:
    """``hunt.png``'s title: the team, the prey, the run's ``seed`` if known, the outcome.

    A hunt not captured that ends before its iteration ``limit`` (if known) was stopped.
    """
    last = hunt.iterations[-1]
    outcome = (f"captured at iteration {last}" if hunt.captured
               else f"stopped after {counted(last, 'iteration')}, not captured (limit {limit})"
               if limit is not None and last < limit
               else f"not captured after {counted(last, 'iteration')}")
    prey = ""
    if len(hunt.caught) > 1:
        prey = f", {len(hunt.caught)} prey"
        outcome += " (prey caught at iterations " + ", ".join(
            "-" if c is None else str(c) for c in hunt.caught) + ")"
    run = "" if seed is None else f", seed {seed}"
    return f"{counted(len(hunt.names), 'robot')}{prey}{run}: {outcome}"


def summary_figure(hunt: Hunt, scenario: Scenario, path: Path, seed: int | None,
                   limit: int | None = None) -> Path:
    """``hunt.png``: trajectories, distance to the prey, to the obstacles, and roles.

    ``seed`` and ``limit`` (its iteration limit) are the run's (``None``: not known, and not
    in the title).
    """
    fig, axes = plt.subplots(2, 2, figsize=(FIGSIZE[0] * 1.5, FIGSIZE[1] * 1.5), dpi=DPI,
                             layout="constrained")
    draw_trajectories(axes[0, 0], hunt, scenario)
    draw_distance_to_prey(axes[0, 1], hunt, scenario)
    draw_distance_to_obstacles(axes[1, 0], hunt, scenario)
    draw_roles(axes[1, 1], hunt)
    fig.suptitle(summary_title(hunt, seed, limit))
    return _save(fig, path)


def animate(hunt: Hunt, scenario: Scenario, path: Path, fps: int = 4) -> Path:
    """``hunt.gif``: robots coloured by role, their virtual targets (x), trails, the prey."""
    fig, ax = _figure()
    draw_scene(ax, scenario, hunt)
    trails = [ax.plot([], [], color="0.7", linewidth=1)[0] for _ in hunt.names]
    headings = hunt.headings
    robots: PathCollection | Quiver = (
        ax.scatter(hunt.positions[0, :, 0], hunt.positions[0, :, 1], s=80, zorder=3)
        if headings is None else
        pose_arrows(ax, hunt.positions[0], headings[0], ["0.3"] * len(hunt.names), scenario))
    targets = ax.scatter(hunt.virtual_targets[0, :, 0], hunt.virtual_targets[0, :, 1],
                         marker="x", s=40, zorder=3)
    prey = ax.scatter(hunt.targets[0, :, 0], hunt.targets[0, :, 1], color=PREY_COLOUR,
                      marker="*", s=160, zorder=4)
    rings = [Circle(tuple(t), scenario.capture.radius, fill=False, linestyle=":",
                    edgecolor=PREY_COLOUR) for t in hunt.targets[0]]
    for ring in rings:
        ax.add_patch(ring)
    title = ax.set_title("")
    ax.legend(handles=[*(Line2D([], [], color=c, marker="o", linestyle="", label=role)
                         for role, c in ROLE_COLOURS.items()),
                       Line2D([], [], color=PREY_COLOUR, marker="*", linestyle="",
                              label="prey"),
                       Line2D([], [], color="0.3", marker="x", linestyle="",
                              label="virtual target")],
              loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")

    def frame(k: int) -> list[Artist]:
        colours = [ROLE_COLOURS[hunt.roles[k][n]] for n in hunt.names]
        for i, trail in enumerate(trails):
            trail.set_data(hunt.positions[:k + 1, i, 0], hunt.positions[:k + 1, i, 1])
        robots.set_offsets(hunt.positions[k])
        robots.set_color(colours)
        if headings is not None:
            assert isinstance(robots, Quiver)
            robots.set_UVC(np.cos(headings[k]), np.sin(headings[k]))
        targets.set_offsets(hunt.virtual_targets[k])
        targets.set_color(colours)
        prey.set_offsets(hunt.targets[k])
        for ring, target in zip(rings, hunt.targets[k], strict=True):
            ring.center = tuple(target)
        last = k == len(hunt.iterations) - 1
        title.set_text(f"iteration {hunt.iterations[k]}"
                       + (" - captured" if last and hunt.captured else ""))
        return [*trails, robots, targets, prey, *rings, title]

    animation = FuncAnimation(fig, frame, frames=len(hunt.iterations), blit=False)
    animation.save(path, writer=PillowWriter(fps=fps), dpi=GIF_DPI)
    plt.close(fig)
    return path


def render_all(hunt: Hunt, scenario: Scenario, out: Path, seed: int | None,
               gif: bool = True, limit: int | None = None) -> list[Path]:
    """Every figure of the module docstring, into ``out``; return the files written.

    ``seed`` and ``limit`` are the run's, for ``hunt.png``'s title (``None``: not known).
    """
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, draw in (
            ("trajectories", lambda ax: draw_trajectories(ax, hunt, scenario)),
            ("best_cost", lambda ax: draw_best_cost(ax, hunt)),
            ("distance_to_prey", lambda ax: draw_distance_to_prey(ax, hunt, scenario)),
            ("distance_to_obstacles",
             lambda ax: draw_distance_to_obstacles(ax, hunt, scenario)),
            ("roles", lambda ax: draw_roles(ax, hunt))):
        fig, ax = _figure()
        draw(ax)
        written.append(_save(fig, out / f"{name}.png"))
    written.append(summary_figure(hunt, scenario, out / "hunt.png", seed, limit))
    if gif:
        written.append(animate(hunt, scenario, out / "hunt.gif"))
    return written


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code (1: unreadable or incomplete bag, 2: bad input)."""
    parser = argparse.ArgumentParser(allow_abbrev=False, prog="wolfhunt-plot",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("input", help="a bag folder, a trace (.jsonl) or a run folder")
    parser.add_argument("-o", "--out", help="folder for the figures (default: plots/ beside "
                        "the bag or the trace)")
    parser.add_argument("--config", help="the scenario YAML (default: from the bag, or "
                        "scenario.yaml beside the trace)")
    parser.add_argument("--no-gif", action="store_true", help="skip the animation")
    args = parser.parse_args(argv)
    try:
        hunt, scenario, beside, seed = load_input(Path(args.input), args.config)
        out = Path(args.out) if args.out else beside
        try:
            # The iteration limit is the run's unless --config tells the scenario
            # (wolfhunt-sim --max-iterations may have overridden the config's).
            limit = None if args.config else scenario.max_iterations
            written = render_all(hunt, scenario, out, seed, gif=not args.no_gif, limit=limit)
        except OSError as exc:
            raise ConfigError("--out", f"{out} cannot be written "
                              f"({unwritable_reason(out, exc, folder=True)})",
                              "a writable folder") from None
    except (ConfigError, NotABagError) as exc:
        print(f"wolfhunt-plot: error: {exc}", file=sys.stderr)
        return 2
    except BagError as exc:
        print(f"wolfhunt-plot: error: {exc}", file=sys.stderr)
        return 1
    for p in written:
        print(p)
    return 0

if __name__ == "__main__":
    sys.exit(main())
