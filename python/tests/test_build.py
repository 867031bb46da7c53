"""The wheel's build: without the front-end bundle it stops with what to do."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PYTHON_DIR = Path(__file__).resolve().parents[1]


def test_building_without_the_bundle_says_to_run_npm_build(tmp_path: Path) -> None:
    pytest.importorskip("build")
    pytest.importorskip("hatchling")
    copy = tmp_path / "python"
    shutil.copytree(PYTHON_DIR, copy, ignore=shutil.ignore_patterns("static", "dist", "__pycache__", "*.egg-info", ".pytest_cache"))
    assert not (copy / "src" / "brain_volume_viewer" / "static").exists()
    result = subprocess.run(
        [sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(tmp_path / "dist"), str(copy)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert result.returncode != 0
    assert "npm run build" in result.stdout + result.stderr
    assert not (tmp_path / "dist").exists() or not list((tmp_path / "dist").glob("*.whl"))
