"""The README's parameter tables are the ones the code generates."""

from __future__ import annotations

from pathlib import Path

from wolfhunt_ros.doc_tables import node_table, scenario_table

README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")


def test_readme_has_the_scenario_parameter_table():
    assert scenario_table() in README, "run python -m wolfhunt_ros.doc_tables"


def test_readme_has_the_node_parameter_table():
    assert node_table() in README, "run python -m wolfhunt_ros.doc_tables"
