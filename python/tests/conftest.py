"""Shared fixtures: the CLI binary the Python results are checked against, and a packing
cache both use (a cached packing gives the same bits as a generated one)."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs `rockjoint` (ROCKJOINT_CLI, else the workspace's release build) and returns its
    completed process; the tests compare Python with it, so a missing binary fails."""
    exe = pathlib.Path(os.environ.get("ROCKJOINT_CLI", REPO / "target" / "release" / "rockjoint"))
    if not exe.is_file():
        pytest.fail(f"{exe}: no rockjoint CLI to compare with (cargo build --release, or set ROCKJOINT_CLI)")

    def run(*args, check=True):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"rockjoint {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("packings")


@pytest.fixture(scope="session")
def table2_path():
    return REPO / "data" / "paper_table2.csv"
