"""``wolfhunt-plot``: figures of a hunt drawn without a display, at their set size."""

from __future__ import annotations

import dataclasses
import json
import shutil

import numpy as np
import pytest
import yaml
from matplotlib.figure import Figure
from PIL import Image

from wolfhunt_ros.core.config import default_scenario_path, load_scenario, with_drive
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.core.io import write_jsonl
from wolfhunt_ros.core.scenario import Obstacle
from wolfhunt_ros.tools import plot, plot_input
from wolfhunt_ros.tools.bagfile import BagWriter

FIGURE_SIZE = (960, 720)
SUMMARY_SIZE = (1440, 1080)
GIF_SIZE = (576, 432)
STRING = "std_msgs/msg/String"


@pytest.fixture(scope="module")
def paper():
    return load_scenario(default_scenario_path())


@pytest.fixture(scope="module")
def hunt_trace(paper):
    return run(paper, 1).trace


def line(iteration, robot, target):
    return {"iteration": iteration, "target": list(target), "leader": "a",
            "robots": {"a": {"position": list(robot), "role": "leader",
                             "behaviour": "preying", "virtual_target": list(robot)}}}


def test_distances_of_a_hand_made_trace(paper):
    # robot at (13, 4), prey at (10, 0): 3-4-5, so 5 m to the prey; the only obstacle is
    # at the prey's place with radius 1, so 5 - 1 = 4 m to its surface.
    scenario = dataclasses.replace(paper, obstacles=(Obstacle((10.0, 0.0), 1.0),))
    hunt = plot_input.Hunt.from_trace([line(0, (13.0, 4.0), (10.0, 0.0)),
                                 line(1, (10.0, 1.5), (10.0, 0.0))], scenario)
    np.testing.assert_allclose(hunt.distance_to_prey(), [[5.0], [1.5]])
    np.testing.assert_allclose(hunt.obstacle_distance(scenario), [[4.0], [0.5]])
    assert hunt.iterations.tolist() == [0, 1]
    assert not hunt.captured  # one robot cannot encircle


def test_every_figure_renders_at_its_size_without_a_display(tmp_path, paper, hunt_trace,
                                                             monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    # The first iterations: the animation's frames cost the most, and a few are enough.
    trace = hunt_trace[:4]
    written = plot.render_all(plot_input.Hunt.from_trace(trace, paper), paper, tmp_path, 1)
    names = {p.name for p in written}
    assert names == {"trajectories.png", "best_cost.png", "distance_to_prey.png",
                     "distance_to_obstacles.png", "roles.png", "hunt.png", "hunt.gif"}
    for path in written:
        with Image.open(path) as image:
            if path.name == "hunt.gif":
                assert image.size == GIF_SIZE
                assert image.n_frames == len(trace)
            elif path.name == "hunt.png":
                assert image.size == SUMMARY_SIZE
            else:
                assert image.size == FIGURE_SIZE, path.name


def test_the_cli_reads_a_run_folder(tmp_path, paper, hunt_trace):
    write_jsonl(tmp_path / "trace.jsonl", hunt_trace)
    shutil.copy(default_scenario_path(), tmp_path / "scenario.yaml")
    assert plot.main([str(tmp_path), "--no-gif"]) == 0
    assert (tmp_path / "plots" / "hunt.png").is_file()
    assert not (tmp_path / "plots" / "hunt.gif").exists()


def test_the_summary_title_names_the_run_s_seed_only_when_it_is_known(paper):
    hunt = plot_input.Hunt.from_trace([line(0, (13.0, 4.0), (10.0, 0.0)),
                                 line(1, (10.0, 1.5), (10.0, 0.0))], paper)
    assert plot.summary_title(hunt, 3) == "1 robot, seed 3: not captured after 1 iteration"
    assert plot.summary_title(hunt, None) == "1 robot: not captured after 1 iteration"
    # Its limit known, a hunt that ended before it was stopped (run_demo.sh --timeout).
    assert plot.summary_title(hunt, 3, 200) == ("1 robot, seed 3: stopped after 1 "
                                                "iteration, not captured (limit 200)")
    assert plot.summary_title(hunt, 3, 1) == "1 robot, seed 3: not captured after 1 iteration"


def test_the_seed_is_the_run_s_not_the_config_s(tmp_path, paper):
    # A wolfhunt-sim --seed 3 trace of the paper's config (whose own seed is 0).
    assert paper.seed == 0
    trace = tmp_path / "trace.jsonl"
    write_jsonl(trace, run(paper, 3).trace)
    config = str(default_scenario_path())
    assert plot_input.load_input(trace, config)[3] is None  # only the config: the seed is unknown
    (tmp_path / "summary.json").write_text('{"seed": 3}')
    assert plot_input.load_input(trace, config)[3] == 3  # the run's summary says it
    (tmp_path / "summary.json").write_text("not JSON")
    assert plot_input.load_input(trace, config)[3] is None
    # A run folder: the scenario.yaml beside the trace is the run's own, with its seed.
    (tmp_path / "summary.json").unlink()
    (tmp_path / "scenario.yaml").write_text(
        default_scenario_path().read_text(encoding="utf-8").replace("seed: 0", "seed: 3"))
    assert plot_input.load_input(tmp_path, None)[3] == 3


def test_a_trace_without_its_scenario_is_refused(tmp_path, hunt_trace, capsys):
    write_jsonl(tmp_path / "trace.jsonl", hunt_trace)
    assert plot.main([str(tmp_path / "trace.jsonl")]) == 2
    err = capsys.readouterr().err
    assert "--config" in err and "scenario.yaml" in err


def test_a_missing_input_is_refused(tmp_path, capsys):
    assert plot.main([str(tmp_path / "nothing.jsonl")]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.parametrize(("text", "words"), [
    ("", "has no line"),
    ('{"iteration": 0}\n', "is not a trace of this scenario (ValueError: a trace line has "
                            "no 'robots')"),
    ("[1, 2]\n", "is not a trace of this scenario"),
])
def test_what_is_not_a_trace_is_refused(tmp_path, capsys, text, words):
    (tmp_path / "trace.jsonl").write_text(text)
    shutil.copy(default_scenario_path(), tmp_path / "scenario.yaml")
    assert plot.main([str(tmp_path / "trace.jsonl")]) == 2
    err = capsys.readouterr().err
    assert words in err and str(tmp_path / "trace.jsonl") in err and "Traceback" not in err


def test_a_folder_without_a_bag_or_trace_is_bad_input(tmp_path, capsys):
    (tmp_path / "logs").mkdir()
    assert plot.main([str(tmp_path / "logs")]) == 2
    assert "is not a rosbag2 bag" in capsys.readouterr().err


def test_a_bag_of_no_hunt_is_bad_input(tmp_path, capsys):
    # A recording of some topics (a --no-world run's, say): no world published a scenario.
    bag = BagWriter(tmp_path / "bag")
    assert bag.add_topic("/rosout_text", STRING)
    text = bag.store.types[STRING](data="hello")
    bag.write("/rosout_text", 1, bytes(bag.store.serialize_cdr(text, STRING)))
    bag.close()
    assert plot.main([str(tmp_path / "bag")]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'bag'} holds no scenario on /wolfhunt/scenario" in err
    assert "Traceback" not in err


@pytest.mark.parametrize(("edit", "words"), [
    (lambda data: data["robots"][0].update(name="r1"),
     "its robots are robot_1, robot_2, robot_3, robot_4, the scenario's r1, robot_2"),
    (lambda data: data["robots"][2].update(start=[8.5, 1.5]),
     "robot_3 starts at [8.0362, 1.5193], in the scenario at [8.5, 1.5]"),
    (lambda data: data["target"].update(start=[9.5, 11.5]),
     "the prey starts at [9.0, 11.5], in the scenario at [9.5, 11.5]"),
])
def test_a_trace_drawn_against_another_scenario_is_refused(tmp_path, capsys, edit, words):
    scenario = load_scenario(default_scenario_path())
    write_jsonl(tmp_path / "trace.jsonl", run(scenario, 0).trace)
    other = yaml.safe_load(default_scenario_path().read_text())
    edit(other)
    (tmp_path / "other.yaml").write_text(yaml.safe_dump(other))
    assert plot.main([str(tmp_path / "trace.jsonl"), "--config",
                      str(tmp_path / "other.yaml"), "--no-gif"]) == 2
    err = capsys.readouterr().err
    assert "is not a run of this scenario: " + words in err and "Traceback" not in err
    assert not (tmp_path / "plots").exists()


@pytest.mark.parametrize("scenario_beside", [True, False])
def test_a_summary_given_as_the_trace_is_named_so(tmp_path, capsys, scenario_beside):
    (tmp_path / "summary.json").write_text(json.dumps({"captured": True, "iterations": 3},
                                                      indent=2))
    if scenario_beside:
        shutil.copy(default_scenario_path(), tmp_path / "scenario.yaml")
    assert plot.main([str(tmp_path / "summary.json")]) == 2
    err = capsys.readouterr().err
    assert "is a run's summary, not its trace" in err and "trace.jsonl" in err


def test_an_unwritable_output_folder_is_refused(tmp_path, capsys, hunt_trace):
    write_jsonl(tmp_path / "trace.jsonl", hunt_trace)
    shutil.copy(default_scenario_path(), tmp_path / "scenario.yaml")
    (tmp_path / "file").write_text("")
    assert plot.main([str(tmp_path), "-o", str(tmp_path / "file" / "plots")]) == 2
    assert capsys.readouterr().err == (
        f"wolfhunt-plot: error: --out: {tmp_path / 'file' / 'plots'} cannot be written "
        f"({tmp_path / 'file'} is a file, not a folder); allowed: a writable folder\n")
    assert plot.main([str(tmp_path), "-o", str(tmp_path / "file")]) == 2
    assert f"({tmp_path / 'file'} is a file, not a folder)" in capsys.readouterr().err


def test_diff_drive_robots_are_drawn_as_arrows_along_their_headings(tmp_path, paper):
    scenario = with_drive(paper, "diff_drive")
    trace = run(scenario, 1).trace
    hunt = plot_input.Hunt.from_trace(trace, scenario)
    assert hunt.headings is not None and hunt.headings.shape == (len(trace), 4)
    assert hunt.headings[0].tolist() == [trace[0]["robots"][n]["heading"] for n in hunt.names]
    assert plot_input.Hunt.from_trace(run(paper, 1).trace, paper).headings is None
    fig, ax = plot.plt.subplots()
    plot.draw_trajectories(ax, hunt, scenario)
    start, end = (c for c in ax.collections if isinstance(c, plot.Quiver))
    np.testing.assert_array_equal(start.get_offsets(), hunt.positions[0])
    np.testing.assert_array_equal(end.get_offsets(), hunt.positions[-1])
    np.testing.assert_allclose(start.U, np.cos(hunt.headings[0]))
    np.testing.assert_allclose(start.V, np.sin(hunt.headings[0]))
    plot.plt.close(fig)
    # The animation draws the arrows too: its first frames are enough.
    start = plot_input.Hunt.from_trace(trace[:3], scenario)
    with Image.open(plot.animate(start, scenario, tmp_path / "hunt.gif")) as image:
        assert image.size == GIF_SIZE and image.n_frames == 3


def two_prey_line(iteration, robot, prey, targets, caught):
    drawn = line(iteration, robot, targets[0])
    drawn.update(targets=[list(t) for t in targets], caught=caught, leaders=["a", None])
    drawn["robots"]["a"]["prey"] = prey
    return drawn


def test_with_several_prey_each_robot_is_measured_to_its_own_prey(paper):
    # robot a hunts prey 1 at (10, 0) from (13, 4): 5 m (3-4-5); prey 0 is caught at
    # iteration 1, where a has turned to prey 0 at (0, 0) from (3, 4): 5 m again.
    hunt = plot_input.Hunt.from_trace([
        two_prey_line(0, (13.0, 4.0), 1, [(0.0, 0.0), (10.0, 0.0)], [None, None]),
        two_prey_line(1, (3.0, 4.0), 0, [(0.0, 0.0), (10.0, 1.0)], [1, None])], paper)
    np.testing.assert_allclose(hunt.distance_to_prey(), [[5.0], [5.0]])
    np.testing.assert_allclose(hunt.best_cost(), [[np.hypot(13.0, 4.0), 5.0],
                                                  [5.0, np.hypot(7.0, 3.0)]])
    assert hunt.caught == (1, None) and not hunt.captured
    assert hunt.capture_position(0).tolist() == [0.0, 0.0]
    assert hunt.capture_position(1) is None


def test_a_two_prey_hunt_is_drawn(tmp_path):
    scenario = random_scenario(0, 6, 6, n_prey=2)
    result = run(scenario, 0)
    hunt = plot_input.Hunt.from_trace(result.trace, scenario)
    assert hunt.caught == tuple(p["capture_iteration"] for p in result.summary["prey"])
    assert hunt.captured == result.summary["captured"]
    with Image.open(plot.summary_figure(hunt, scenario, tmp_path / "hunt.png", 0)) as image:
        assert image.size == SUMMARY_SIZE
    # The legend names each prey as its topics do, and nothing else.
    figure, ax = plot.plt.subplots()
    plot.draw_trajectories(ax, hunt, scenario)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    plot.plt.close(figure)
    assert "prey target" in labels and "prey target_2" in labels
    assert f"capture of target_2 (iteration {hunt.caught[1]})" in labels
    assert not [label for label in labels if "prey 0" in label or "prey 1" in label]


def test_the_scene_panels_show_the_workspace_or_zoom_to_a_hunt_that_is_a_speck_in_it(paper,
                                                                                  hunt_trace):
    hunt = plot_input.Hunt.from_trace(hunt_trace, paper)
    ws = paper.workspace
    assert plot.view(hunt, paper) == (ws.x_min, ws.x_max, ws.y_min, ws.y_max)
    # a robot from (13, 4) to (10, 1.5) and the prey at (10, 0) in a 200 x 200 field: the
    # span is 4 (y 0 to 4), the margin the capture radius (2 > 0.15 x 4), so a square of
    # half side 2 + 2 = 4 around the centre (11.5, 2)
    field = dataclasses.replace(paper, workspace=dataclasses.replace(
        ws, x_min=-100.0, x_max=100.0, y_min=-100.0, y_max=100.0), obstacles=())
    speck = plot_input.Hunt.from_trace([line(0, (13.0, 4.0), (10.0, 0.0)),
                                        line(1, (10.0, 1.5), (10.0, 0.0))], field)
    assert plot.view(speck, field) == pytest.approx((7.5, 15.5, -2.0, 6.0))
    # its virtual targets are in view, and so is an obstacle that reaches into their box:
    # a target at (9, 1.5) makes the box (9, 0)-(13, 4); an obstacle at (16, 2) of radius
    # 3.5 reaches 3.5 > 3 into it, so the box is (9, -1.5)-(19.5, 5.5), its span 10.5, the
    # margin 0.15 x 10.5 = 1.575 < 2: a square of half side 5.25 + 2 around (14.25, 2)
    trace = [line(0, (13.0, 4.0), (10.0, 0.0)), line(1, (10.0, 1.5), (10.0, 0.0))]
    trace[1]["robots"]["a"]["virtual_target"] = [9.0, 1.5]
    among = dataclasses.replace(field, obstacles=(Obstacle((16.0, 2.0), 3.5),
                                                  Obstacle((40.0, 2.0), 3.5)))
    assert plot.view(plot_input.Hunt.from_trace(trace, among), among) == pytest.approx(
        (7.0, 21.5, -5.25, 9.25))
    # at the field's edge the square stays inside it: around (98, 0), half side 1 + 2
    edge = plot_input.Hunt.from_trace([line(0, (99.0, 0.0), (97.0, 0.0))], field)
    assert plot.view(edge, field) == pytest.approx((94.0, 100.0, -3.0, 3.0))


def test_a_scene_without_obstacles_says_so_in_its_obstacle_panel(paper):
    field = dataclasses.replace(paper, obstacles=())
    hunt = plot_input.Hunt.from_trace([line(0, (13.0, 4.0), (10.0, 0.0))], field)
    ax = Figure().subplots()
    plot.draw_distance_to_obstacles(ax, hunt, field)
    assert [t.get_text() for t in ax.texts] == ["no obstacles in the scene"]
    assert not ax.lines
