"""The workspace builds with colcon, as on a stock ROS 2 install, into a temporary tree."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PYTHON_DIR = f"python{sys.version_info.major}.{sys.version_info.minor}"


@pytest.mark.slow
def test_colcon_build(tmp_path: Path) -> None:
    """``colcon build`` of src/ succeeds and installs both packages.

    The build goes to a temporary install tree, which this process never sources: the venv
    already holds wolfhunt_msgs, and the same message package must not be on the Python
    path twice.
    """
    venv = Path(sys.prefix)
    colcon = venv / "bin" / "colcon"
    assert colcon.is_file(), f"colcon not found in {venv}: run scripts/setup.sh"
    env = dict(os.environ)
    env.update(
        VIRTUAL_ENV=str(venv),
        PATH=f'{venv / "bin"}{os.pathsep}{env.get("PATH", "")}',
        AMENT_PREFIX_PATH=str(venv),
        CMAKE_PREFIX_PATH=str(venv),
        COLCON_HOME=str(tmp_path / "colcon_home"),
    )
    # A build must not see the packages of an overlay sourced in the caller's shell.
    env.pop("COLCON_PREFIX_PATH", None)
    install = tmp_path / "install"
    command = [
        str(colcon),
        "--log-base", str(tmp_path / "log"),
        "build",
        "--base-paths", "src",
        "--build-base", str(tmp_path / "build"),
        "--install-base", str(install),
        "--event-handlers", "console_direct-",
        "--cmake-args",
        f'-DPython3_EXECUTABLE={venv / "bin" / "python"}',
        "-DBUILD_TESTING=OFF",
    ]
    result = subprocess.run(
        command, cwd=REPO, env=env, capture_output=True, text=True, timeout=600,
        stdin=subprocess.DEVNULL, check=False,
    )
    output = f"{result.stdout}\n{result.stderr}"
    assert result.returncode == 0, f"colcon build failed:\n{output}"

    site_packages = Path("lib") / PYTHON_DIR / "site-packages"
    msgs_module = install / "wolfhunt_msgs" / site_packages / "wolfhunt_msgs"
    assert (msgs_module / "msg" / "_step.py").is_file(), output
    assert list(msgs_module.glob("wolfhunt_msgs_s__rosidl_typesupport_c*.so")), output
    ros_prefix = install / "wolfhunt_ros"
    assert list(ros_prefix.glob(f"{site_packages}/wolfhunt_ros*")), output
    assert (ros_prefix / "share" / "wolfhunt_ros" / "package.xml").is_file(), output
    index = ros_prefix / "share" / "ament_index" / "resource_index" / "packages" / "wolfhunt_ros"
    assert index.is_file(), output
    assert (ros_prefix / "lib" / "wolfhunt_ros" / "wolfhunt-sim").is_file(), output
    for config in sorted((REPO / "config").glob("*.yaml")):
        installed = ros_prefix / "share" / "wolfhunt_ros" / "config" / config.name
        assert installed.is_file(), f"{config.name} not installed:\n{output}"
    assert (install / "setup.bash").is_file(), output
    # Nothing was written into the repository.
    for name in ("build", "install", "log"):
        leaked = REPO / "src" / name
        assert not leaked.exists(), f"colcon left {leaked}"
