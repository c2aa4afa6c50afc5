"""docs/experiments.md's block that replays one run of the open-field page, run as written.

The block writes the run's scene to a scenario file, then runs it headless
(``wolfhunt-sim``) and as the node graph (``run_demo.sh``) in a folder of its own, in a
shell that has sourced ``scripts/env.sh``: both traces must be the page's run's, bit for bit.
"""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
from pathlib import Path

from ros_testing import RUN_TIMEOUT_SEC, demo_env
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.io import read_jsonl
from wolfhunt_ros.study.presets import open_preset

REPO = Path(__file__).resolve().parents[2]


def test_one_run_of_the_open_page_replays_alone_headless_and_as_the_graph(ros_context,
                                                                          tmp_path):
    text = (REPO / "docs" / "experiments.md").read_text(encoding="utf-8")
    block = next(b for b in re.findall(r"```bash\n(.*?)```", text, re.S) if "EOF_SCENE" in b)
    # the shell of a user who sourced scripts/env.sh: this venv's commands, WOLFHUNT_ROOT
    env = {**demo_env(ros_context.get_domain_id()), "WOLFHUNT_ROOT": str(REPO),
           "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    result = subprocess.run(["bash", "-e", "-c", block], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=RUN_TIMEOUT_SEC)
    assert result.returncode == 0, result.stdout + result.stderr
    spec = next(s for s in open_preset() if s.name == "open-inside-gap-0.8-4")
    _, scene, seed, _ = dataclasses.replace(spec, first_seed=7, seeds=1).runs()[0]
    page_run = run(dataclasses.replace(scene, strategy="hull"), seed)
    assert read_jsonl(tmp_path / "open-7.jsonl") == page_run.trace  # headless
    (graph_run,) = (tmp_path / "runs").iterdir()
    assert read_jsonl(graph_run / "trace.jsonl") == page_run.trace  # the node graph
