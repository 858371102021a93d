"""Shared fixtures: a fresh world, the shared real data."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = ROOT.parent / "shared" / "data"


@pytest.fixture(scope="session", autouse=True)
def grammar_cache(tmp_path_factory):
    """Built grammars are cached in a folder of this test session (and shared with the CLI it runs)."""
    import os

    folder = tmp_path_factory.mktemp("grammar-cache")
    old = os.environ.get("SEMMAP_CACHE_DIR")
    os.environ["SEMMAP_CACHE_DIR"] = str(folder)
    yield folder
    if old is None:
        os.environ.pop("SEMMAP_CACHE_DIR", None)
    else:
        os.environ["SEMMAP_CACHE_DIR"] = old


@pytest.fixture
def world(tmp_path):
    """An open, empty world in a temporary folder."""
    from kb.store import WorldKB

    kb = WorldKB.open(tmp_path / "world", create=True)
    yield kb
    kb.close()


@pytest.fixture
def shared_data() -> Path:
    if not SHARED_DATA.is_dir():
        pytest.fail(f"the shared real data is missing: expected {SHARED_DATA}")
    return SHARED_DATA
