"""``semmap serve``: the web view of a world (see :mod:`semmap.web`).

``semmap serve -w W [--host H] [--port P] [--allow-host NAME ...] [--allow-prolog]``
serves the page on http://127.0.0.1:8000/ until Ctrl-C or SIGTERM.  It binds the
loopback address unless ``--host`` says otherwise; it answers only requests whose
Host header is a loopback name, the address bound, or a ``--allow-host`` name (so
``--host 0.0.0.0`` needs ``--allow-host robot.local`` to be reached as
http://robot.local:8000/); the Prolog query box answers only with
``--allow-prolog``; ``--seed N`` seeds the simulated robot's sensors.
"""

from __future__ import annotations

import argparse
import ipaddress
import resource
import signal
import sys
import threading

from semmap.cli_common import add_world_option, number_in, world_path

# semmap.web (cv2, numpy) is imported by cmd_serve, not here: `semmap query` and
# `semmap --help` build this module's parser too.

__all__ = ["register", "cmd_serve"]


_port = number_in(int, 0, 65535, "a port is a number")


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def _more_open_files(wanted: int = 8192) -> None:
    """Raise this process's open-file limit towards ``wanted``: each connection is a file."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    target = wanted if hard == resource.RLIM_INFINITY else min(wanted, hard)
    if soft != resource.RLIM_INFINITY and soft < target:
        resource.setrlimit(resource.RLIMIT_NOFILE, (target, hard))


def _every_address(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_unspecified
    except ValueError:
        return False


def cmd_serve(args: argparse.Namespace) -> int:
    """Serve the world until interrupted."""
    from semmap.web import WebError, make_server

    if not args.host.strip():
        raise WebError("--host is empty: give an address such as 127.0.0.1")
    log = (lambda line: print(line, file=sys.stderr, flush=True)) if args.verbose else None
    from semmap.cli_fleet import session_sync_tasks
    server = make_server(world_path(args), host=args.host, port=args.port,
                         allow_prolog=args.allow_prolog, log=log, seed=args.seed,
                         allow_hosts=args.allow_host, background=session_sync_tasks(args))
    _more_open_files()
    print(f"serving world {world_path(args)} at {server.url} "
          f"(Prolog box {'on' if args.allow_prolog else 'off'}; Ctrl-C stops)", flush=True)
    if _every_address(args.host) and not args.allow_host:
        print(f"note: only requests for localhost are answered; to reach the page as "
              f"http://NAME:{server.server_address[1]}/ from elsewhere, add --allow-host NAME",
              file=sys.stderr, flush=True)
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
    p.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                   help="a host name or address the page may be reached by, besides localhost "
                        "(repeatable; e.g. robot.local with --host 0.0.0.0)")
    p.add_argument("--allow-prolog", action="store_true",
                   help="answer the page's Prolog query box (goals run in SWI-Prolog's sandbox, 2 s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the simulated robot's sensors (default 0)")
    p.add_argument("--verbose", action="store_true", help="log each request on stderr")
    from semmap.cli_fleet import add_store_options  # the fleet: --store URL syncs while serving
    add_store_options(p, session=True)
    p.set_defaults(func=cmd_serve)
