"""Shared pytest options (``--runslow`` enables the long validation tests), the order of the
tests (those marked 'heavy' first), the numba kernels compiled once in the background of a
``pytest -n`` run, and the one run of the tiny reproduction plan that the reproduction and
kill tests share."""
import os
import subprocess
import sys
from pathlib import Path

import pytest


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run the long validation tests marked 'slow'")


def pytest_configure(config):
    """In the controller of ``pytest -n N``: compile the common numba kernels in one background
    process (tests/warm_kernels.py) while the workers start on the heavy 3D tests, instead of
    once in each worker."""
    if config.getoption("numprocesses", None) and not hasattr(config, "workerinput"):
        # --dist loadgroup hands out its work (a group, or a test) in the order below, not
        # largest group first: a group's tests are not its cost
        config.option.loadscopereorder = False
        root = str(Path(__file__).resolve().parents[1])     # the tree under test, as `python -m pytest` has it
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")]))}
        config.warm_kernels = subprocess.Popen([sys.executable, str(Path(__file__).with_name("warm_kernels.py"))],
                                               env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def pytest_unconfigure(config):
    warm = getattr(config, "warm_kernels", None)
    if warm is not None and warm.poll() is None:
        warm.kill()
        warm.wait()


def pytest_collection_modifyitems(config, items):
    # the heavy tests first (a stable sort: the rest keep their order), so that under
    # pytest -n the workers end together instead of one finishing a long test alone
    items.sort(key=lambda item: "heavy" not in item.keywords)
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="long validation test: run with --runslow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session")
def tiny_reproduction(tmp_path_factory):
    """(folder, plan, claims) of the tiny plan run once, every step (tests/helpers.tiny_plan)."""
    from concurrent.futures import ThreadPoolExecutor
    from helpers import tiny_plan
    from reproduction import pipeline
    out = tmp_path_factory.mktemp("reproduce")
    plan = tiny_plan()
    pipeline.prepare(out, plan)
    with ThreadPoolExecutor(1) as ex:      # one at a time: pybullet and numba in one process
        found = pipeline.reproduce(out, plan, ex, ex, progress=False)
    return out, plan, found
