"""Fixtures of the application tests: a built office world, copied per test."""

import shutil

import pytest


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    """The office example, built once per test session (read-only: copy it)."""
    from semmap.cli_mapping import init_example

    path = tmp_path_factory.mktemp("office") / "world"
    init_example(path, "office")
    return path


@pytest.fixture
def office(built, tmp_path):
    """A fresh copy of the built office world for one test."""
    path = tmp_path / "world"
    shutil.copytree(built, path)
    return path
