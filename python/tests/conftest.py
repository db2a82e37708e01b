"""Shared fixtures: a small rendered data set and a model trained by the ironbag command.

ctest sets PYTHONPATH to the build tree's copy of the package and IRONBAG_CLI to the command
(python/CMakeLists.txt); run by hand as

    PYTHONPATH=build/python IRONBAG_CLI=build/apps/cli/ironbag /usr/bin/python3 -m pytest python/tests
"""

import json
import os
import pathlib
import subprocess

import pytest

import ironbag

# Small enough for tests of a few seconds: 12 scans of each of 5 shapes (4 per size variant),
# 6 of each unknown shape, a 20-word code book.
SCANS_PER_CLASS = 12
CONFIG = {"codebook": {"words": 20}}


def cli_path() -> str:
    path = os.environ.get("IRONBAG_CLI")
    if not path:
        pytest.fail("IRONBAG_CLI must name the ironbag command (ctest sets it)")
    return path


def run_cli(*args, check=True):
    """Runs the ironbag command; returns the CompletedProcess (text)."""
    return subprocess.run([cli_path(), *map(str, args)], capture_output=True, text=True, check=check)


@pytest.fixture(scope="session", autouse=True)
def imported_from_build_tree():
    """The tests must exercise the build tree's module, not an installed one."""
    build = os.environ.get("IRONBAG_BUILD_DIR")
    if build:
        assert pathlib.Path(ironbag.__file__).resolve().is_relative_to(pathlib.Path(build).resolve())


@pytest.fixture(scope="session")
def data(tmp_path_factory):
    """The rendered data set: known classes, unknown shapes, a config file and a CLI-trained model."""
    root = tmp_path_factory.mktemp("data")
    shapes, unknown = root / "shapes", root / "unknown"
    run_cli("dataset", "shapes", "--out", shapes, "--unknown-out", unknown,
            "--scans-per-class", SCANS_PER_CLASS, "--quiet")
    config = root / "config.json"
    config.write_text(json.dumps(CONFIG))
    model = root / "cli.ibm"
    run_cli("train", "--data", shapes, "--out", model, "--config", config, "--quiet")
    return {"root": root, "shapes": shapes, "unknown": unknown, "config": config, "model": model}


@pytest.fixture(scope="session")
def model(data):
    return ironbag.Model.load(data["model"])


@pytest.fixture(scope="session")
def scans(data):
    """Every known and unknown scan path, sorted."""
    return sorted(str(p) for p in data["root"].rglob("*.pcd"))


@pytest.fixture(scope="session")
def cloud(data):
    return ironbag.read_cloud(data["shapes"] / "box" / "box-1" / "000000.pcd")
