"""The README is a test: every command it shows runs, as shown, with the installed ``semmap``.

The blocks run are, in ``README.md`` and every ``docs/*.md`` (found when the tests are
collected, so new pages and sections are picked up):

- every fenced block tagged ``console``;
- every other fenced block whose first non-blank line starts with ``$ `` (a shell prompt).

Each file's blocks run in order, in one fresh temporary folder outside the checkout
(blocks build on each other: ``init``, then ``build``, then ``query``), with the venv's
``bin`` first on ``PATH``, ``HOME`` in that folder, stdin empty.  The conventions (the
README's Development section sums them up for writers):

- ``$ CMD`` is a command, run by ``bash -c`` (pipes, ``>``, ``&&`` work; a ``cd`` carries
  over to the next command, variables do not).  A line ending in ``\\`` continues it.
- The lines after a command, up to the next ``$``, are its output (stdout and stderr, as a
  terminal shows them).  A command shown with no output has only its exit status checked;
  one shown with output must print exactly those lines (blank lines aside), where
  ``…`` (or ``...``) inside a line stands for any text (a distance, a time, a path) and a
  line that is only ``…`` (or ``...``) stands for any number of lines.
- Lines starting with ``#`` are comments, not output.
- The exit status must be 0, unless the command ends with the comment ``# exit N``.
- An interactive session: after the command, a line that starts with the REPL's prompt
  ``semmap> `` is typed by the user (the text after the prompt), and so is a ``;`` or
  ``.`` at the end of an answer line (``C = 'Door' ;``: the toplevel's "more?" reply).
  Such a command runs on a pseudo-terminal and the whole screen is compared.
- A command ending in `` &`` runs in the background, as in a shell, until the page ends
  (the harness waits for the port its command names, ``--port N`` or ``HOST:N``, or for
  its shown output, or 2 s); it must still be running then.
- HTML comments just before a block's opening fence say how to run it:
  ``<!-- readme-test: background -->`` (optionally ``port=8000``): the block's first
  command is a server; it is started in the background (the harness waits for the port,
  or for its shown output, or 2 s), the block's other commands run against it, and it is
  stopped at the end of the block; ``<!-- readme-test: setup CMD -->`` runs a hidden
  command first (``setup semmap init -w world --example office``: the world the page
  assumes); ``<!-- readme-test: fresh -->`` starts the block in a new empty folder;
  ``<!-- readme-test: timeout=N -->`` allows N seconds a command (default 600).
- A block the harness cannot run fails with what to do: a known server (``semmap
  serve``, ``roscore``, ``oxigraph serve``, ``semmap ... --watch``) in an unmarked block, or any command that
  does not finish in time.  Nothing is skipped.

Every failing command of a file is reported, with its file and line, expected and got.
"""

from __future__ import annotations

import difflib
import os
import pty
import re
import select
import signal
import socket
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROMPTS = ("semmap> ",)
"""Prompts of interactive commands (``semmap repl``'s: :data:`semmap.repl.PROMPT`)."""
SERVERS = re.compile(r"(^|[\s;&|(])(semmap\s+serve|roscore|oxigraph\s+serve|python3?\s+-m\s+http\.server)\b"
                     r"|^semmap\s.*\s--watch\b")
"""Commands that run until stopped: their block must be marked background."""
DEFAULT_TIMEOUT = 600.0
ELLIPSES = ("…", "...")
QUIET = 0.5
"""Seconds without output after which an interactive program is taken to wait for input."""
MARK = "readme-test:"
ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]|\x1b[()][A-Z0-9]|\x1b[=>]")


def doc_files() -> list[Path]:
    """README.md and docs/*.md, as they are now."""
    return [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))


# ---------------------------------------------------------------------- parsing


@dataclass
class Command:
    """One ``$ CMD`` of a block and what the page shows after it."""

    text: str
    line: int
    shown: list[str] = field(default_factory=list)
    exit: int = 0

    @property
    def interactive(self) -> bool:
        return any(s.startswith(PROMPTS) for s in self.shown)


@dataclass
class Block:
    """A fenced block of commands and the directives written before it."""

    path: str
    line: int
    commands: list[Command]
    background: bool = False
    port: int | None = None
    setup: list[str] = field(default_factory=list)
    fresh: bool = False
    timeout: float = DEFAULT_TIMEOUT
    problems: list[str] = field(default_factory=list)


_FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*([\w+-]*)")
_EXIT = re.compile(r"\s#\s*exit(?:\s+status)?\s+(\d+)\b")


def parse_markdown(text: str, name: str) -> list[Block]:
    """The command blocks of a Markdown page, with their directives."""
    lines = text.splitlines()
    blocks, i, directives = [], 0, []
    while i < len(lines):
        line = lines[i]
        fence = _FENCE.match(line)
        if not fence:
            directives = _directives_before(line, directives)
            i += 1
            continue
        end = next((j for j in range(i + 1, len(lines)) if lines[j].strip().startswith(fence.group(2))), len(lines))
        body = lines[i + 1:end]
        first = next((b.strip() for b in body if b.strip()), "")
        if fence.group(3) == "console" or first.startswith("$ "):
            blocks.append(_block(name, i + 1, body, fence.group(1), directives))
        directives, i = [], end + 1
    return blocks


def _directives_before(line: str, directives: list[str]) -> list[str]:
    """Keep the ``readme-test`` comments seen since the last non-blank text line."""
    found = re.findall(r"<!--\s*" + re.escape(MARK) + r"(.*?)-->", line) if line.lstrip().startswith("<!--") else []
    if found:
        return directives + [f.strip() for f in found]
    return directives if not line.strip() else []


def _block(name: str, line: int, body: list[str], indent: str, directives: list[str]) -> Block:
    block = Block(name, line, _commands(body, line, indent))
    for d in directives:
        word, _, rest = d.partition(" ")
        if word == "background":
            block.background = True
            port = re.search(r"port=(\d+)", rest)
            block.port = int(port.group(1)) if port else None
        elif word == "setup":
            block.setup.append(rest.strip())
        elif word == "fresh":
            block.fresh = True
        elif word.startswith("timeout="):
            block.timeout = float(word.split("=", 1)[1])
        else:
            block.problems.append(f"unknown directive <!-- {MARK} {d} --> "
                                  "(known: background [port=N], setup CMD, fresh, timeout=N)")
    return block


def _commands(body: list[str], first_line: int, indent: str) -> list[Command]:
    commands: list[Command] = []
    k = 0
    while k < len(body):
        raw = body[k][len(indent):] if body[k].startswith(indent) else body[k].lstrip()
        if raw.startswith("$ "):
            text, start = raw[2:], k
            while text.endswith("\\") and k + 1 < len(body):
                k += 1
                text += "\n" + body[k]
            exit_mark = _EXIT.search(" " + text)
            commands.append(Command(text, first_line + 1 + start, exit=int(exit_mark.group(1)) if exit_mark else 0))
        elif commands and raw.strip() and not raw.lstrip().startswith("#"):
            commands[-1].shown.append(raw.rstrip())
        k += 1
    return commands


# ---------------------------------------------------------------------- matching


def _line_pattern(line: str) -> str:
    parts = re.split("|".join(re.escape(e) for e in ELLIPSES), line)
    return ".*?".join(re.escape(p) for p in parts)


def output_matches(shown: list[str], got: str) -> bool:
    """True when the output ``got`` is what the page shows (placeholders allowed)."""
    actual = [g.rstrip() for g in clean(got).split("\n") if g.strip()]
    pattern = "".join(r"(?:[^\n]*\n)*?" if s.strip() in ELLIPSES else _line_pattern(s) + r"\n"
                      for s in shown if s.strip())
    return re.fullmatch(pattern, "".join(a + "\n" for a in actual), re.DOTALL) is not None


def clean(text: str) -> str:
    """Terminal output as text: no colour or cursor codes, no carriage returns."""
    text = ANSI.sub("", text).replace("\r\n", "\n")
    # a progress line rewritten with "\r" shows only its last state
    return "\n".join(part.rsplit("\r", 1)[-1] for part in text.split("\n"))


def _diff(shown: list[str], got: str) -> str:
    actual = [g.rstrip() for g in clean(got).split("\n") if g.strip()]
    wanted = _as_printed([s for s in shown if s.strip()], actual)
    lines = [d for d in difflib.unified_diff(wanted, actual, "shown", "printed", lineterm="", n=1)
             if d[1:].strip() not in ELLIPSES or not d.startswith("-")]  # a `…` line is no difference
    return "\n".join(lines[:40]) + ("\n    ..." if len(lines) > 40 else "")


def _as_printed(wanted: list[str], actual: list[str]) -> list[str]:
    """The shown lines with each placeholder line replaced by the printed line it stands
    for (the next one it matches), so that a diff shows only the real differences."""
    out, k = [], 0
    for w in wanted:
        pattern = re.compile(_line_pattern(w))
        hit = next((j for j in range(k, len(actual)) if pattern.fullmatch(actual[j])), None) \
            if w.strip() not in ELLIPSES else None
        if hit is None:
            out.append(w)
        else:
            out.append(actual[hit])
            k = hit + 1
    return out


# ---------------------------------------------------------------------- running


def environment(folder: Path) -> dict[str, str]:
    """The user's environment, with the installed ``semmap`` first on PATH and HOME in ``folder``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV", "PYTEST"))}
    home = folder / ".home"
    home.mkdir(exist_ok=True)
    env.update(PATH=f"{installed_bin()}{os.pathsep}{env.get('PATH', '/usr/bin:/bin')}", HOME=str(home),
               PYTHONUNBUFFERED="1", LC_ALL="C.UTF-8", TERM="dumb", COLUMNS="100",
               OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    return env


def installed_bin() -> Path:
    """The venv's ``bin`` holding the ``semmap`` console script."""
    for candidate in (ROOT / ".venv" / "bin", Path(sys.executable).parent):
        if (candidate / "semmap").is_file():
            return candidate
    pytest.fail("no installed `semmap` next to the test's Python or in .venv/bin: run `make install`")


@dataclass
class Result:
    code: int | None
    output: str
    problem: str = ""


class Session:
    """Runs a file's blocks in order in one folder, as a user at a terminal would."""

    def __init__(self, folder: Path):
        self.base = folder
        self.cwd = folder
        self.fresh_count = 0
        self.failures: list[str] = []
        self.jobs: list[tuple[Block, Command, _Job]] = []  # `CMD &`: until the page ends

    def run_block(self, block: Block) -> None:
        for problem in block.problems:
            self.fail(block.path, block.line, "(the block)", problem)
        if block.fresh:
            self.fresh_count += 1
            self.cwd = self.base / f"fresh-{self.fresh_count}"
            self.cwd.mkdir()
        for setup in block.setup:
            res = self.shell(setup, block.timeout)
            if res.code != 0:
                self.fail(block.path, block.line, setup, f"the setup command failed (exit {res.code}):\n{res.output}")
        commands = list(block.commands)
        server = None
        if block.background and commands:
            server, commands = commands[0], commands[1:]
        served = self.start_background(block, server, block.port) if server else None
        if server is not None and served is None:
            return
        try:
            for c in commands:
                self.run_command(block, c)
        finally:
            if served is not None:
                self.stop_background(block, server, served)

    def run_command(self, block: Block, c: Command) -> None:
        if _JOB.search(c.text):
            job = self.start_background(block, c, _port_of(c.text))
            if job is not None:
                self.jobs.append((block, c, job))
        elif SERVERS.search(c.text):
            self.fail(block.path, c.line, c.text, "runs until it is stopped, so it cannot run here as it is: put "
                      f"`<!-- {MARK} background -->` (with `port=N` if it listens) on the line before its block, "
                      "and it as the block's first command (the others then run while it serves); or end it "
                      "with ` &` (it then runs until the page ends)")
        else:
            self.check(block, c, self.interactive(c, block.timeout) if c.interactive else self.shell(c.text, block.timeout))

    def close(self) -> None:
        """Stop the page's ``CMD &`` jobs (each must still be running)."""
        for block, c, job in reversed(self.jobs):
            self.stop_background(block, c, job)
        self.jobs = []

    def check(self, block: Block, c: Command, res: Result) -> None:
        if res.problem:
            self.fail(block.path, c.line, c.text, res.problem + (f"\n{clean(res.output)[-2000:]}" if res.output else ""))
        elif res.code != c.exit:
            hint = "" if c.exit else " (if the page means it to fail, end the command with `# exit N`)"
            self.fail(block.path, c.line, c.text, f"exit status {res.code}, the page says {c.exit}{hint}:\n"
                      f"{clean(res.output)[-2000:]}")
        elif c.shown and not output_matches(c.shown, res.output):
            self.fail(block.path, c.line, c.text, "printed something else than the page shows "
                      f"(`…` in a line stands for any text, a line `…` for any lines):\n{_diff(c.shown, res.output)}")

    def fail(self, path: str, line: int, command: str, message: str) -> None:
        self.failures.append(f"{path}:{line}: $ {command}\n  " + message.replace("\n", "\n  "))

    # -- plain commands

    def shell(self, text: str, timeout: float) -> Result:
        """Run ``text`` with bash in the current folder; a ``cd`` in it carries over."""
        pwd_file = self.base / ".readme-test-pwd"
        script = f'{text}\n__rc=$?\npwd > "{pwd_file}"\nexit $__rc\n'
        proc = subprocess.Popen(["bash", "-c", script], cwd=self.cwd, env=environment(self.base),
                                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            out, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            _kill(proc)
            out = proc.communicate()[0]
            return Result(None, out.decode("utf-8", "replace"), _timeout_problem(timeout))
        if pwd_file.is_file():
            self.cwd = Path(pwd_file.read_text().strip() or self.cwd)
            pwd_file.unlink()
        return Result(proc.returncode, out.decode("utf-8", "replace"))

    # -- interactive commands, on a pseudo-terminal

    def interactive(self, c: Command, timeout: float) -> Result:
        """Type the page's input when the program waits for it; the screen is the output."""
        master, slave = pty.openpty()
        proc = subprocess.Popen(["bash", "-c", c.text], cwd=self.cwd, env=dict(environment(self.base), TERM="dumb"),
                                stdin=slave, stdout=slave, stderr=slave, start_new_session=True, close_fds=True)
        os.close(slave)
        screen = _Screen(master, proc)
        try:
            for wait, send in typed_steps(c.shown):
                if not screen.wait_for(wait, timeout):
                    return Result(proc.poll(), screen.text, f"waited (up to {timeout:.0f} s) for {wait.strip()!r} to type "
                                  f"{send.strip()!r}; the program printed something else or stopped")
                screen.type(send)
            if not screen.wait_exit(timeout):
                return Result(None, screen.text, "the session did not end: end it as a user would (`halt.`)")
            return Result(proc.returncode, screen.text)
        finally:
            if proc.poll() is None:
                _kill(proc)
            os.close(master)

    # -- servers

    def start_background(self, block: Block, c: Command, port: int | None) -> _Job | None:
        log = self.base / f".background-{c.line}.log"
        text = _JOB.sub("", c.text)
        proc = subprocess.Popen(["bash", "-c", f"exec {text}"], cwd=self.cwd, env=environment(self.base),
                                stdin=subprocess.DEVNULL, stdout=log.open("wb"), stderr=subprocess.STDOUT,
                                start_new_session=True)
        deadline = time.monotonic() + min(block.timeout, 120.0)
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                self.fail(block.path, c.line, c.text, f"the background command stopped (exit {proc.returncode}) "
                          f"before the block ran:\n{clean(log.read_text(errors='replace'))[-2000:]}")
                return None
            if self._ready(c, log, port):
                return proc, log
            time.sleep(0.2)
        _kill(proc)
        self.fail(block.path, c.line, c.text, "the background command was not ready in time "
                  + (f"(nothing listening on port {port})" if port else "(its shown output did not appear)"))
        return None

    @staticmethod
    def _ready(c: Command, log: Path, port: int | None) -> bool:
        if port is not None:
            with socket.socket() as s:
                s.settimeout(0.5)
                return s.connect_ex(("127.0.0.1", port)) == 0
        if c.shown:
            return output_matches(c.shown + ["…"], log.read_text(errors="replace"))
        time.sleep(2.0)
        return True

    def stop_background(self, block: Block, c: Command, started: _Job) -> None:
        proc, log = started
        if proc.poll() is not None:
            self.fail(block.path, c.line, c.text, f"the background command stopped (exit {proc.returncode}) "
                      f"while the block ran:\n{clean(log.read_text(errors='replace'))[-2000:]}")
            return
        _kill(proc)
        if c.shown and not output_matches(c.shown + ["…"], log.read_text(errors="replace")):
            self.fail(block.path, c.line, c.text, f"printed something else than the page shows:\n"
                      f"{_diff(c.shown, log.read_text(errors='replace'))}")


_Job = tuple[subprocess.Popen, Path]
_JOB = re.compile(r"(?<![&|])&\s*(#.*)?$")
"""A command ending in ``&`` (not ``&&``), before any comment: a job in the background."""


def _port_of(text: str) -> int | None:
    """The port a backgrounded server listens on, when its command says (``--port N``,
    ``--bind HOST:N``, ``127.0.0.1:N``), to wait for it."""
    found = re.search(r"--port[ =](\d+)|(?:127\.0\.0\.1|localhost|0\.0\.0\.0):(\d+)", text)
    return int(found.group(1) or found.group(2)) if found else None


def typed_steps(shown: list[str]) -> list[tuple[str, str]]:
    """What the user types in a shown session, and the screen text it is typed after."""
    steps = []
    for s in shown:
        prompt = next((p for p in PROMPTS if s.startswith(p)), None)
        if prompt is not None:
            steps.append((prompt, s[len(prompt):] + "\n"))
        elif re.search(r"\s[;.]$", s):
            steps.append((s[:-1], s[-1] + "\n"))
    return steps


class _Screen:
    """What a pseudo-terminal shows, read as it comes."""

    def __init__(self, master: int, proc: subprocess.Popen):
        self.master, self.proc, self.raw = master, proc, b""
        self.mark = 0  # where the screen was when the user last typed

    def type(self, text: str) -> None:
        self.mark = len(self.raw)
        os.write(self.master, text.encode())

    @property
    def text(self) -> str:
        return clean(self.raw.decode("utf-8", "replace"))

    def _read(self, seconds: float) -> bool:
        ready, _, _ = select.select([self.master], [], [], seconds)
        if not ready:
            return False
        try:
            chunk = os.read(self.master, 65536)
        except OSError:  # the program ended and closed the terminal
            return False
        self.raw += chunk
        return bool(chunk)

    def wait_for(self, tail: str, timeout: float) -> bool:
        """Read until the last (unfinished) line of the screen is ``tail`` (placeholders
        allowed) and the program has printed nothing more for a moment: it is waiting to
        read (typing earlier would echo twice, once by the terminal, once by readline)."""
        pattern = re.compile(_line_pattern(tail.rstrip()) + r"\s*")
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            moved_on = b"\n" in self.raw[self.mark:]  # the typed line ended: a new prompt is a new one
            waiting = (moved_on or self.mark == 0) and pattern.fullmatch(self.text.rsplit("\n", 1)[-1])
            got = self._read(QUIET if waiting else 0.2)
            if waiting and not got:
                return True
            if not got and self.proc.poll() is not None:
                return False
        return False

    def wait_exit(self, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            got = self._read(0.2)
            if not got and self.proc.poll() is not None:
                return True
        return False


def _timeout_problem(timeout: float) -> str:
    return (f"did not finish in {timeout:.0f} s. A server or a command that waits for its user cannot run as it "
            f"is: mark its block `<!-- {MARK} background -->` (servers) or show the session's input after its "
            f"prompt; a command that is just slow: `<!-- {MARK} timeout=N -->`")


def _kill(proc: subprocess.Popen) -> None:
    """Stop a command and everything it started (its own process group)."""
    for sig, wait in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 10.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=wait)
            return
        except subprocess.TimeoutExpired:
            continue


# ---------------------------------------------------------------------- the tests


def _files_with_commands() -> list[Path]:
    return [p for p in doc_files() if parse_markdown(p.read_text(encoding="utf-8"), p.name)]


@pytest.mark.parametrize("page", _files_with_commands(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_command_of_the_page_runs_as_shown(page, tmp_path):
    folder = tmp_path / "user"
    folder.mkdir()
    assert not folder.resolve().is_relative_to(ROOT.resolve())
    session = Session(folder)
    try:
        for block in parse_markdown(page.read_text(encoding="utf-8"), str(page.relative_to(ROOT))):
            session.run_block(block)
    finally:
        session.close()
    assert not session.failures, f"{len(session.failures)} command(s) of {page.name} do not run as shown:\n\n" + \
        "\n\n".join(session.failures)


def test_the_readme_shows_a_session_of_console_blocks():
    blocks = parse_markdown((ROOT / "README.md").read_text(encoding="utf-8"), "README.md")
    first = [c.text.split("#")[0].strip() for c in blocks[0].commands][:3]
    assert first[0].startswith("semmap init") and len(blocks) >= 2


# -- the harness itself, on small pages

PAGE = """
Intro.

```console
$ echo one two   # a comment
one …
$ printf 'a\\nb\\nc\\n'
a
…
$ semmap --version
semmap …
```

```console
# a comment line, not output
$ ls missing   # exit 2
…
$ cd sub 2>/dev/null || mkdir sub && cd sub
$ pwd
…/sub
```
"""


def test_commands_output_and_exit_marks_are_parsed():
    blocks = parse_markdown(PAGE, "page.md")
    assert [len(b.commands) for b in blocks] == [3, 3]
    first = blocks[0].commands[0]
    assert first.text == "echo one two   # a comment" and first.shown == ["one …"] and first.line == 5
    assert blocks[1].commands[0].exit == 2 and blocks[1].commands[0].shown == ["…"]


def test_placeholders_stand_for_text_and_for_lines():
    assert output_matches(["I am in the lab (… m)."], "I am in the lab (8.7 m).\n")
    assert not output_matches(["I am in the lab (… m)."], "I am in the lab.\n")
    assert output_matches(["a", "…", "d"], "a\nb\nc\nd\n") and output_matches(["a", "…", "d"], "a\nd\n")
    assert not output_matches(["a", "d"], "a\nb\nd\n")
    assert not output_matches(["a"], "a\nextra\n")


def test_a_page_runs_in_sequence_in_a_folder_outside_the_checkout(tmp_path):
    session = Session(tmp_path)
    for block in parse_markdown(PAGE, "page.md"):
        session.run_block(block)
    assert session.failures == []


def test_a_wrong_output_or_status_fails_with_the_line_and_a_diff(tmp_path):
    page = "```console\n$ echo got\nshown\n$ false\n```\n"
    session = Session(tmp_path)
    for block in parse_markdown(page, "p.md"):
        session.run_block(block)
    assert len(session.failures) == 2
    assert session.failures[0].startswith("p.md:2: $ echo got") and "+got" in session.failures[0]
    assert "exit status 1" in session.failures[1] and "# exit N" in session.failures[1]


def test_an_unmarked_server_fails_saying_how_to_mark_it(tmp_path):
    session = Session(tmp_path)
    for block in parse_markdown("```console\n$ semmap serve -w world --port 8765\n```\n", "p.md"):
        session.run_block(block)
    assert len(session.failures) == 1 and "<!-- readme-test: background -->" in session.failures[0]


def test_a_command_that_never_ends_fails_saying_how_to_mark_it(tmp_path):
    session = Session(tmp_path)
    for block in parse_markdown("<!-- readme-test: timeout=2 -->\n```console\n$ sleep 30\n```\n", "p.md"):
        session.run_block(block)
    assert len(session.failures) == 1 and "did not finish in 2 s" in session.failures[0]


def test_a_background_block_serves_its_other_commands_and_is_stopped(tmp_path):
    port = _free_port()
    page = (f"<!-- readme-test: background port={port} -->\n```console\n"
            f"$ python3 -m http.server {port} --bind 127.0.0.1\n"
            f"$ python3 -c 'import urllib.request as u; print(u.urlopen(\"http://127.0.0.1:{port}/\").status)'\n"
            "200\n```\n")
    session = Session(tmp_path)
    for block in parse_markdown(page, "p.md"):
        session.run_block(block)
    assert session.failures == []
    with socket.socket() as s:
        assert s.connect_ex(("127.0.0.1", port)) != 0  # stopped after the block


def test_a_job_ended_with_an_ampersand_runs_until_the_page_ends(tmp_path):
    port = _free_port()
    page = (f"```console\n$ python3 -m http.server {port} --bind 127.0.0.1:{port} &\n```\n\ntext\n\n"
            f"```console\n$ python3 -c 'import urllib.request as u; print(u.urlopen(\"http://127.0.0.1:{port}/\").status)'\n"
            "200\n```\n")
    assert _port_of(f"oxigraph serve --location s --bind 127.0.0.1:{port} &") == port
    session = Session(tmp_path)
    for block in parse_markdown(page.replace(f"--bind 127.0.0.1:{port}", "--bind 127.0.0.1"), "p.md"):
        session.run_block(block)
    assert session.failures == [] and len(session.jobs) == 1
    session.close()
    with socket.socket() as s:
        assert s.connect_ex(("127.0.0.1", port)) != 0


def test_an_interactive_session_is_typed_at_its_prompts(tmp_path):
    (tmp_path / "loop.py").write_text("while True:\n    s = input('semmap> ')\n    print('got', s)\n"
                                      "    if s == 'halt.':\n        break\n")
    page = "```console\n$ python3 loop.py\nsemmap> hello\ngot hello\nsemmap> halt.\ngot halt.\n```\n"
    blocks = parse_markdown(page, "p.md")
    assert typed_steps(blocks[0].commands[0].shown) == [("semmap> ", "hello\n"), ("semmap> ", "halt.\n")]
    session = Session(tmp_path)
    session.run_block(blocks[0])
    assert session.failures == []


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unknown_directives_fail_the_page(tmp_path):
    session = Session(tmp_path)
    for block in parse_markdown("<!-- readme-test: skip -->\n```console\n$ true\n```\n", "p.md"):
        session.run_block(block)
    assert len(session.failures) == 1 and "unknown directive <!-- readme-test: skip -->" in session.failures[0]


def test_directives_count_only_on_their_own_line_just_before_the_block():
    page = ("Text with `<!-- readme-test: fresh -->` inline.\n\n```console\n$ true\n```\n"
            "<!-- readme-test: fresh -->\n\n<!-- readme-test: timeout=5 -->\n```console\n$ true\n```\n")
    first, second = parse_markdown(page, "p.md")
    assert not first.fresh and second.fresh and second.timeout == 5


def test_the_diff_shows_only_real_differences():
    diff = _diff(["I am in the lab (… m).", "…", "C = 'Opening' ;"], "I am in the lab (13.7 m).\nx\n;\n")
    assert "-I am in the lab" not in diff and "+I am in the lab" not in diff
    assert "-C = 'Opening' ;" in diff and "+;" in diff
