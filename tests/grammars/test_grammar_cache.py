"""The cache of built grammar sets: fast starts, never stale, never trusted blindly."""

from __future__ import annotations

import lark as lark_module
import pytest

from grammars import parser as parser_module
from grammars.parser import Parser, build_grammar, grammar_cache_dir

TINY = 'start: "go"i WORD\nWORD: /[a-z]+/\n%ignore " "\n'


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("SEMMAP_CACHE_DIR", str(folder))
    monkeypatch.delenv("SEMMAP_NO_GRAMMAR_CACHE", raising=False)
    return folder


def _no_build(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the grammar was built, not loaded from the cache")
    monkeypatch.setattr(parser_module, "Lark", type("NoBuild", (), {"__new__": refuse, "load": lark_module.Lark.load}))


def test_a_built_grammar_is_saved_and_loaded_the_next_time(cache, monkeypatch):
    first = build_grammar(TINY)
    files = list(cache.glob("grammar-*.pickle"))
    assert len(files) == 1 and (files[0].stat().st_mode & 0o077) == 0
    _no_build(monkeypatch)
    again = build_grammar(TINY)
    assert again.parse("go home") == first.parse("go home")


def test_the_motion_set_from_the_cache_parses_as_the_built_one(cache):
    built = Parser().parse("go to the kitchen and take the remote control")
    loaded = Parser().parse("go to the kitchen and take the remote control")
    assert loaded == built and len(list(cache.glob("grammar-*.pickle"))) == 1


def test_a_changed_grammar_never_loads_the_old_tables(cache):
    build_grammar(TINY)
    other = build_grammar(TINY.replace('"go"i', '"run"i'))
    assert other.parse("run home") and len(list(cache.glob("grammar-*.pickle"))) == 2


def test_a_damaged_cache_file_is_rebuilt(cache):
    build_grammar(TINY)
    (path,) = cache.glob("grammar-*.pickle")
    path.write_bytes(b"not a pickle at all")
    path.chmod(0o600)
    assert build_grammar(TINY).parse("go home")
    assert path.read_bytes() != b"not a pickle at all"


def test_a_cache_file_others_can_write_is_not_trusted(cache, monkeypatch):
    build_grammar(TINY)
    (path,) = cache.glob("grammar-*.pickle")
    path.chmod(0o666)
    calls = []
    real = lark_module.Lark

    class Counting(real):
        def __init__(self, *args, **kwargs):
            calls.append(args)
            super().__init__(*args, **kwargs)
    monkeypatch.setattr(parser_module, "Lark", Counting)
    assert build_grammar(TINY).parse("go home")
    assert calls, "a group- or world-writable pickle was loaded"


def test_an_unwritable_cache_folder_still_gives_a_parser(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the folder should be")
    monkeypatch.setenv("SEMMAP_CACHE_DIR", str(blocker / "cache"))
    assert build_grammar(TINY).parse("go home")


def test_the_cache_can_be_turned_off(monkeypatch, tmp_path):
    monkeypatch.setenv("SEMMAP_NO_GRAMMAR_CACHE", "1")
    assert grammar_cache_dir() is None
    monkeypatch.delenv("SEMMAP_NO_GRAMMAR_CACHE")
    monkeypatch.delenv("SEMMAP_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert grammar_cache_dir() == tmp_path / "semmap"
