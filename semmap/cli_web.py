"""``semmap serve``: the web view of a world (see :mod:`semmap.web`).

``semmap serve -w W [--host H] [--port P] [--allow-prolog]`` serves the page on
http://127.0.0.1:8000/ until Ctrl-C.  It binds the loopback address unless
``--host`` says otherwise; the Prolog query box answers only with
``--allow-prolog``; ``--seed N`` seeds the simulated robot's sensors.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from semmap.cli_common import add_world_option, world_path

# semmap.web (cv2, numpy) is imported by cmd_serve, not here: `semmap query` and
# `semmap --help` build this module's parser too.

__all__ = ["register", "cmd_serve"]


def _port(text: str) -> int:
    try:
        port = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a port is a number 0..65535, got {text!r}") from None
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"a port is a number 0..65535, got {port}")
    return port


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def cmd_serve(args: argparse.Namespace) -> int:
    """Serve the world until interrupted."""
    from semmap.web import WebError, make_server

    if not args.host.strip():
        raise WebError("--host is empty: give an address such as 127.0.0.1")
    log = (lambda line: print(line, file=sys.stderr, flush=True)) if args.verbose else None
    server = make_server(world_path(args), host=args.host, port=args.port,
                         allow_prolog=args.allow_prolog, log=log, seed=args.seed)
    print(f"serving world {world_path(args)} at {server.url} "
          f"(Prolog box {'on' if args.allow_prolog else 'off'}; Ctrl-C stops)", flush=True)
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _interrupt)  # `kill PID` stops it as Ctrl-C does
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
    finally:
        server.close()
    return 0


def register(subparsers) -> None:
    """Add ``serve`` to the ``semmap`` command line."""
    p = subparsers.add_parser("serve", help="the web view: map, rooms, objects, graphs, go-to buttons")
    add_world_option(p)
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=_port, default=8000, metavar="P",
                   help="TCP port (default 8000; 0 picks a free one)")
    p.add_argument("--allow-prolog", action="store_true",
                   help="answer the page's Prolog query box (read-only goals only)")
    p.add_argument("--seed", type=int, default=0, help="seed of the simulated robot's sensors (default 0)")
    p.add_argument("--verbose", action="store_true", help="log each request on stderr")
    p.set_defaults(func=cmd_serve)
