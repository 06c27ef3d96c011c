"""Shared pytest options: ``--runslow`` enables the long validation tests."""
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
