"""Shared paths: the repository root (custom-elements.json, demo data) and the reference data."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(os.environ.get("BVV_REPO_ROOT", Path(__file__).resolve().parents[2]))
SHARED = Path(os.environ.get("BVV_SHARED_DATA", REPO.parent / "shared" / "data"))
DEMO = REPO / "demo" / "data"


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def demo() -> Path:
    return DEMO


@pytest.fixture(scope="session")
def shared() -> Path:
    if not SHARED.is_dir():
        pytest.skip(f"no reference data at {SHARED} (set BVV_SHARED_DATA)")
    return SHARED
