"""The robustness preset and its page, in a quick run: the numbers' shape, and each verdict."""

from __future__ import annotations

import dataclasses
import statistics

import pytest

from wolfhunt_ros.core.config import default_scenario_path, load_scenario, with_drive, with_engine
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.fidelity import SensingParams
from wolfhunt_ros.study import experiments, presets, robustness, runs

SEEDS = 2


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    folder = tmp_path_factory.mktemp("robustness")
    patch = pytest.MonkeyPatch()
    patch.setattr(robustness, "SEEDS", SEEDS)
    patch.setattr(robustness, "GRID_SEEDS", SEEDS)
    # Each study at exact poses only (the baseline of the "how far" table): the targets'
    # values are the target sets', and the long runs (a delay of 0.5 s stalls diff-drive
    # robots to the iteration limit) are for the full preset.
    patch.setattr(robustness, "SWEEPS", tuple((study, field, (0.0,))
                                              for study, field, _ in robustness.SWEEPS))
    try:
        doc = folder / "docs" / "robustness_results.md"
        # The paper scene's diff-drive sets: the targets are judged there (and the holonomic
        # sets are the same code with another drive).
        paper_sets = [s.name for s in presets.robustness_preset()
                      if s.name.startswith("paper-diff_drive")]
        assert experiments.main(["--preset", "robustness", "--sets", *paper_sets, "--jobs",
                                 "2", "--out", str(folder / "out"), "--doc", str(doc)]) == 0
    finally:
        patch.undo()
    return folder / "out", doc


def test_the_preset_has_the_target_sets_and_the_grid():
    specs = presets.robustness_preset()
    # engines x drives x (5 target conditions + paper's 3 sweeps + random's 3 sweeps + all)
    assert len(specs) == 2 * 2 * (5 + 3 + 4)
    fields = {s.sweep[0][0]: s.sweep[0][1] for s in specs if s.sweep}
    assert fields == {"sensing.pose_noise": (0.0, 0.02, 0.05, 0.1, 0.2),
                      "sensing.pose_delay": (0.0, 0.05, 0.1, 0.2, 0.5),
                      "sensing.pose_drop": (0.0, 0.1, 0.3, 0.5)}
    together = next(s for s in specs if s.name == "random-diff_drive-mujoco-all")
    scenario = together.runs()[0][1]
    assert scenario.sensing == SensingParams(pose_noise=0.05, pose_delay=0.1, pose_drop=0.1)
    assert scenario.robot.drive == "diff_drive" and len(scenario.robots) == 4
    assert scenario.world.engine == "mujoco"
    assert next(s for s in specs if s.name == "paper-holonomic-noise").base().world.engine \
        == "kinematic"
    delay = next(s for s in specs if s.name == "paper-holonomic-mujoco-target-delay")
    assert delay.base().sensing == SensingParams(pose_delay=0.1)
    assert delay.base().world.engine == "mujoco"
    assert all(s.strategies == ("paper", "encircle") for s in specs)
    assert {s.seeds for s in specs if "-target-" in s.name} == {200}
    assert {s.seeds for s in specs if "-target-" not in s.name} == {20}


def test_the_page_marks_each_target_from_its_runs(page):
    out, doc = page
    text = doc.read_text()
    rows = runs.read_runs(out / "runs.csv").rows
    # 2 engines x 2 strategies x (5 target conditions + 3 sweep points) x the seeds
    assert len(rows) == 2 * 2 * 8 * SEEDS
    for heading in ("## Targets", "## How far each imperfection can go", "## Figures",
                    "### paper-diff_drive-target-all", "### paper-diff_drive-mujoco-target-all"):
        assert heading in text
    verdicts = [line for line in text.splitlines() if line.endswith(("| met |", "| **missed** |"))]
    assert len(verdicts) == 2 * 2 * 4  # engines x strategies x 4 conditions
    # MuJoCo's verdict, from the exact-poses target sets of the diff-drive robots.
    def exact(set_name):
        return [r for r in rows if r.set == set_name and r.strategy == "paper"]
    kinematic, mujoco = (exact("paper-diff_drive-target-exact"),
                         exact("paper-diff_drive-mujoco-target-exact"))
    medians = [statistics.median([r.capture_iteration for r in runs_ if r.captured] or [0])
               for runs_ in (kinematic, mujoco)]
    met = (all(r.captured for r in mujoco) and sum(r.collisions for r in mujoco) == 0
           and abs(medians[1] - medians[0]) <= 0.2 * medians[0])
    verdict = next(line for line in text.splitlines() if line.startswith("MuJoCo, exact poses"))
    assert (": met." in verdict) == met and (": **missed**." in verdict) == (not met)
    # The together-set on MuJoCo, recomputed from its runs and from the core.
    mine = [r for r in rows
            if r.set == "paper-diff_drive-mujoco-target-all" and r.strategy == "paper"]
    scenario = dataclasses.replace(
        with_engine(with_drive(load_scenario(default_scenario_path()), "diff_drive"), "mujoco"),
        sensing=SensingParams(pose_noise=0.05, pose_delay=0.1, pose_drop=0.1))
    assert [r.iterations for r in mine] == [run(scenario, r.seed).summary["iterations"]
                                            for r in mine]
    met = all(r.captured for r in mine) and sum(r.collisions for r in mine) == 0
    line = next(v for v in verdicts
                if v.startswith("| all three | paper-diff_drive-mujoco-target-all | `paper`"))
    assert line.endswith("| met |" if met else "| **missed** |")
    for name in ("sweep_sensing.pose_noise.png", "sweep_sensing.pose_delay.png",
                 "sweep_sensing.pose_drop.png"):
        assert (doc.parent / "robustness_results" / name).stat().st_size > 1000
        assert f"(robustness_results/{name})" in text
