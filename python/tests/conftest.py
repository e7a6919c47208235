"""Fixtures of the robohop Python suite: the CLI built beside the package, the
demo sequence it writes, and the Gardens Point data beside the checkout."""
import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("ROBOHOP_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
GARDENS_POINT = SOURCE_DIR.parent / "shared" / "data" / "gardens_point"


def cli_path():
    path = os.environ.get("ROBOHOP_BIN", "")
    return path if path and os.path.exists(path) else None


def run_cli(*args, timeout=120):
    """Runs `robohop ARGS --json` and returns the parsed JSON output."""
    out = subprocess.run([cli_path(), *map(str, args), "--json"], capture_output=True, text=True, timeout=timeout)
    assert out.returncode in (0, 3), out.stderr
    return json.loads(out.stdout)


@pytest.fixture(scope="session")
def cli_bin():
    """The robohop CLI's path, for tests that run it themselves (skipped when it is not built)."""
    if cli_path() is None:
        pytest.skip("the robohop CLI is not built (ROBOHOP_BIN)")
    return cli_path()


@pytest.fixture(scope="session")
def cli(cli_bin):
    return run_cli


@pytest.fixture(scope="session")
def demo(tmp_path_factory, cli):
    """`robohop demo` on 12 frames: (folder, map path, image paths)."""
    d = tmp_path_factory.mktemp("demo")
    cli("demo", "-o", d, "--frames", 12)
    images = sorted(str(p) for p in (d / "images").glob("frame_*.png"))
    assert len(images) == 12
    return d, d / "demo.db", images


@pytest.fixture(scope="session")
def gardens_point(tmp_path_factory, cli):
    """The first 15 day_left images mapped by the CLI, and 3 day_right queries."""
    left, right = GARDENS_POINT / "day_left", GARDENS_POINT / "day_right"
    if not left.is_dir() or not right.is_dir():
        pytest.skip(f"Gardens Point data not found at {GARDENS_POINT} (../shared/data beside the checkout)")
    images = [str(left / f"Image{i:03d}.jpg") for i in range(15)]
    queries = [str(right / f"Image{i:03d}.jpg") for i in (2, 7, 12)]
    for p in images + queries:
        if not os.path.exists(p):
            pytest.skip(f"Gardens Point image {p} not found")
    d = tmp_path_factory.mktemp("gp")
    cli("map", *images, "-o", d / "gp.db")
    return d / "gp.db", images, queries


@pytest.fixture(scope="module")
def images():
    """The demo sequence's first 6 frames, as arrays."""
    import robohop
    return robohop.sim.demo_sequence(6)


@pytest.fixture(scope="module")
def small_map(images):
    """A map of `images` built in Python with the default (classical) options."""
    import robohop
    builder = robohop.MapBuilder()
    for image in images:
        builder.add_frame(image)
    return builder.build()


def pytest_sessionfinish(session, exitstatus):
    """With ROBOHOP_PYTEST_SKIP_EXIT=77 (the CTest entry of the tests that need
    ../shared), a run whose tests were skipped and none failed exits 77, which
    that entry's SKIP_RETURN_CODE makes CTest report as skipped, not passed."""
    code = os.environ.get("ROBOHOP_PYTEST_SKIP_EXIT")
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    skipped = reporter.stats.get("skipped") if reporter is not None else None
    if code and exitstatus == 0 and skipped:
        session.exitstatus = int(code)
