"""Shared fixtures: where the source tree, the reference corpus and the programs are."""

import os
import shutil
from pathlib import Path

import pytest

import fuzzymoor

#: The fuzzymoor source tree (this file is python/tests/conftest.py).
ROOT = Path(__file__).resolve().parents[2]


def shared_dir() -> Path:
    """The reference material (``FUZZYMOOR_SHARED``, else ``../shared`` beside the tree), as the
    Rust conformance tests find it."""
    env = os.environ.get("FUZZYMOOR_SHARED")
    return Path(env) if env else ROOT.parent / "shared"


def _program(name: str) -> Path:
    """The newest build of `name` in target/release or target/debug (`cargo test --workspace`
    builds the debug one), else on PATH."""
    built = [ROOT / "target" / profile / name for profile in ("release", "debug")]
    built = [p for p in built if p.is_file()]
    if built:
        return max(built, key=lambda p: p.stat().st_mtime)
    found = shutil.which(name)
    if found:
        return Path(found)
    if os.environ.get("CI") == "true":
        raise RuntimeError(f"{name} not built under CI=true (cargo build --release --workspace)")
    pytest.skip(f"{name} not built (cargo build --release --workspace)")


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def corpus() -> Path:
    d = shared_dir() / "fis-corpus"
    if not d.is_dir():
        if os.environ.get("CI") == "true":
            raise RuntimeError(f"reference corpus not found at {d} (set FUZZYMOOR_SHARED)")
        pytest.skip(f"reference corpus not found at {d} (set FUZZYMOOR_SHARED)")
    return d


@pytest.fixture(scope="session")
def fis_program() -> Path:
    return _program("fis")


@pytest.fixture(scope="session")
def harness_program() -> Path:
    """The harness program (``FUZZYMOOR_HARNESS`` if set, else the newest build); fuzzymoor.harness
    is pointed at the same one."""
    env = os.environ.get("FUZZYMOOR_HARNESS")
    p = Path(env) if env else _program("aqwa-harness")
    os.environ["FUZZYMOOR_HARNESS"] = str(p)
    return p


@pytest.fixture(scope="session")
def fis5() -> "fuzzymoor.Fis":
    return fuzzymoor.Fis.read(ROOT / "fis" / "active_mooring_5x5.fis")
