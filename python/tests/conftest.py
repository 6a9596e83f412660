"""Tests run from the repository root or from python/: paths are resolved against the repository."""

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)
    yield


def pytest_configure(config):
    config.addinivalue_line(
        "markers",
        "once: a long test of the Rust side through Python, the same on every CPython; `make python` runs it on "
        "the building CPython (3.11) only (-m 'not once' on the others)",
    )
