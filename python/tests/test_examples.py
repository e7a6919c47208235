"""Each example of examples/python runs (short settings) and succeeds."""
import os
import subprocess
import sys

import pytest

from conftest import GARDENS_POINT, SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples" / "python"


def run(name, *args, cwd):
    out = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], capture_output=True, text=True,
                         env=os.environ, cwd=cwd, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


def test_sim_closed_loop(tmp_path):
    assert "reached" in run("sim_closed_loop.py", "--seed", 1, "--top-down", tmp_path / "td.png", cwd=tmp_path)
    assert (tmp_path / "td.png").stat().st_size > 0


def test_own_models(tmp_path):
    assert "localized to frame" in run("own_models.py", "--frames", 8, cwd=tmp_path)


def test_gardens_point(tmp_path):
    if not (GARDENS_POINT / "day_left").is_dir():
        pytest.skip(f"Gardens Point data not found at {GARDENS_POINT}")
    run("gardens_point.py", GARDENS_POINT / "day_left", "--frames", 10, "-o", tmp_path / "plan.png", cwd=tmp_path)
    assert (tmp_path / "plan.png").stat().st_size > 0


def test_text_query(tmp_path):
    out = run("text_query.py", "--seed", 1, "--frames", 8, cwd=tmp_path)
    assert "categories found" in out and "best shows" in out
