"""Shared fixtures of the Python package's tests: the `jump` binary (the CLI the package must
agree with bit for bit) and the repository's model files."""

import os
import pathlib

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    return REPO


@pytest.fixture(scope="session")
def jump_bin() -> str:
    """The `jump` binary: $JUMP_BIN, else the workspace's target/release/jump. Required: a
    missing binary fails the tests that compare with it (`cargo build --release -p jump-cli`)."""
    path = os.environ.get("JUMP_BIN") or str(REPO / "target" / "release" / "jump")
    if not os.access(path, os.X_OK):
        pytest.fail(f"no jump binary at {path}: run `cargo build --release -p jump-cli` or set JUMP_BIN")
    return path
