"""Language latency: parse per command, and parse + ground with 10,000 labels in the KB.

Goals: <= 0.3 ms parse median; <= 1 ms parse + ground median.  The baseline,
measured in the same run, is the same motion grammar parsed by Lark's Earley
parser (what the grammar would cost without LALR); ratios are printed.
Start-up: building the three grammar sets' LALR tables from scratch, against
loading them from the grammar cache (grammars.parser.build_grammar), both in a
cache folder of this run.  Commands: the HuRIC corpus when ``../shared/data`` is there, else a built-in
list.  Ends with one JSON line of all figures.
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lark import Lark  # noqa: E402

from grammars.frames import ParseError  # noqa: E402
from grammars.parser import Context, Parser, _SETS, _grammar_text, build_grammar  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "huric" / "huric_en.jsonl"
BUILTIN = ["go to the phd room", "follow me", "turn left", "go to the kitchen and then follow me",
           "check whether the window in the corridor is open", "find the printer in the lab",
           "go near the window in the office", "stop", "go home", "bring me the book"]


def commands() -> list[str]:
    if DATA.exists():
        return [json.loads(line)["text"] for line in DATA.read_text(encoding="utf-8").splitlines() if line.strip()]
    return BUILTIN


def timed(fn, items, repeat=1) -> list[float]:
    out = []
    for _ in range(repeat):
        for x in items:
            t0 = time.perf_counter()
            try:
                fn(x)
            except ParseError:
                pass
            out.append((time.perf_counter() - t0) * 1000.0)
    return out


def p99(xs: list[float]) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(0.99 * len(xs)))]


def startup() -> dict:
    """Seconds to build every grammar set with an empty cache, and to load them from it."""
    with tempfile.TemporaryDirectory() as folder:
        old = os.environ.get("SEMMAP_CACHE_DIR")
        os.environ["SEMMAP_CACHE_DIR"] = folder
        try:
            out = {}
            for label in ("build", "load"):
                t0 = time.perf_counter()
                for c in Context:
                    build_grammar(_grammar_text(_SETS[c][0]))
                out[f"grammars_{label}_s"] = round(time.perf_counter() - t0, 3)
        finally:
            if old is None:
                os.environ.pop("SEMMAP_CACHE_DIR")
            else:
                os.environ["SEMMAP_CACHE_DIR"] = old
    return out


def main() -> int:
    texts = commands()
    start = startup()
    print(f"start-up: grammar sets built in {start['grammars_build_s']} s, loaded from the cache in "
          f"{start['grammars_load_s']} s ({start['grammars_build_s'] / start['grammars_load_s']:.1f}x faster)")
    parser = Parser()
    for c in Context:
        parser.grammar(c)  # build outside the timings
    lalr = timed(lambda t: parser.parse(t, Context.MOTION), texts, repeat=3)
    files, _ = _SETS[Context.MOTION]
    earley = Lark(_grammar_text(files), parser="earley", propagate_positions=True)
    sample = texts[:60]
    def earley_parse(t):
        try:
            earley.parse(t)
        except Exception:
            pass
    base = timed(earley_parse, sample)
    figures = {"commands": len(texts), "parse_median_ms": round(statistics.median(lalr), 4),
               "parse_p99_ms": round(p99(lalr), 4),
               "earley_median_ms": round(statistics.median(base), 4), "earley_p99_ms": round(p99(base), 4),
               **start}
    figures["earley_over_lalr"] = round(figures["earley_median_ms"] / figures["parse_median_ms"], 1)
    print(f"parse (LALR, motion set first): median {figures['parse_median_ms']} ms, p99 {figures['parse_p99_ms']} ms"
          f"  over {len(lalr)} parses")
    print(f"baseline Earley, same grammar:  median {figures['earley_median_ms']} ms, p99 {figures['earley_p99_ms']} ms"
          f"  -> LALR is {figures['earley_over_lalr']}x faster")

    from kb.grounding import ground
    from kb.store import WorldKB
    from kb.terms import term
    with tempfile.TemporaryDirectory() as tmp:
        kb = WorldKB.open(Path(tmp) / "w", create=True)
        with kb.transaction():
            for i in range(10_000):
                sym = f"room{i}"
                kb.assert_(term("area", sym))
                kb.assert_(term("label", sym, f"room number {i}"))
                kb.assert_(term("topo_node", f"n{i}", "dynamic", term("pose", float(i), 1.0, 0.0), sym))
        queries = [f"go to room number {i}" for i in range(0, 10_000, 37)]
        def both(t):
            for f in parser.parse(t, Context.MOTION):
                ground(kb, f)
        pg = timed(both, queries, repeat=2)
        parse_only = timed(lambda t: parser.parse(t, Context.MOTION), queries, repeat=2)
        kb.close()
    figures.update({"labels": 10_000, "parse_ground_median_ms": round(statistics.median(pg), 4),
                    "parse_ground_p99_ms": round(p99(pg), 4),
                    "same_commands_parse_median_ms": round(statistics.median(parse_only), 4)})
    figures["ground_over_parse"] = round(figures["parse_ground_median_ms"] / figures["same_commands_parse_median_ms"], 1)
    print(f"parse + ground, 10,000 labels:  median {figures['parse_ground_median_ms']} ms, "
          f"p99 {figures['parse_ground_p99_ms']} ms  ({figures['ground_over_parse']}x the parse alone)")
    # the fallback, on the project's own commands (what a proposal costs when the grammars refuse)
    own = [json.loads(line)["text"] for line in
           (ROOT / "tests" / "grammars" / "commands.jsonl").read_text(encoding="utf-8").splitlines() if line.strip()]
    fb = timed(parser.propose, own)
    figures.update({"propose_median_ms": round(statistics.median(fb), 4), "propose_p99_ms": round(p99(fb), 4)})
    figures["propose_over_parse"] = round(figures["propose_median_ms"] / figures["parse_median_ms"], 1)
    print(f"fallback proposal ({len(own)} own commands): median {figures['propose_median_ms']} ms, "
          f"p99 {figures['propose_p99_ms']} ms ({figures['propose_over_parse']}x a parse)")
    print(f"goals: parse median <= 0.3 ms: {'met' if figures['parse_median_ms'] <= 0.3 else 'NOT met'}; "
          f"parse + ground median <= 1 ms: {'met' if figures['parse_ground_median_ms'] <= 1 else 'NOT met'}")
    print(json.dumps(figures, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
