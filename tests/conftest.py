"""Shared pytest options (``--runslow`` enables the long validation tests) and the one run of
the tiny reproduction plan that the reproduction and kill tests share."""
import pytest


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run the long validation tests marked 'slow'")


def pytest_collection_modifyitems(config, items):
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
