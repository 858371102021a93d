"""``semmap serve`` on the command line: bad input is one line and exit status 2."""

from __future__ import annotations

import json
import subprocess
import sys
import time
import urllib.request

from semmap.cli import main


def test_serve_unbuilt_world_exits_2_saying_how_to_build(tmp_path, capsys):
    from kb.store import WorldKB

    WorldKB.open(tmp_path / "empty", create=True).close()
    assert main(["serve", "-w", str(tmp_path / "empty"), "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "semmap build" in err


def test_serve_missing_world_exits_2(tmp_path, capsys):
    assert main(["serve", "-w", str(tmp_path / "nowhere"), "--port", "0"]) == 2
    assert "semmap init" in capsys.readouterr().err


def test_serve_bad_port_exits_2(office, capsys):
    try:
        main(["serve", "-w", str(office), "--port", "70000"])
    except SystemExit as e:
        assert e.code == 2
    assert "0..65535" in capsys.readouterr().err


def test_serve_busy_port_exits_2_and_names_it(office, live, capsys):
    port = live.server.server_address[1]
    assert main(["serve", "-w", str(office), "--port", str(port)]) == 2
    assert f"127.0.0.1:{port}" in capsys.readouterr().err


def test_serve_prints_its_url_and_answers_there(office):
    proc = subprocess.Popen([sys.executable, "-m", "semmap.cli", "serve", "-w", str(office), "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.startswith(f"serving world {office} at http://127.0.0.1:")
        url = line.split(" at ")[1].split()[0]
        deadline = time.monotonic() + 20
        while True:
            try:
                with urllib.request.urlopen(url + "api/version", timeout=5) as r:
                    assert json.load(r) == {"version": 1}
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def _serve(office, *options):
    proc = subprocess.Popen([sys.executable, "-m", "semmap.cli", "serve", "-w", str(office), "--port", "0", *options],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    return proc, int(line.split(" at ")[1].split()[0].rsplit(":", 1)[1].rstrip("/"))


def _status(port: int, host: str) -> int:
    import http.client

    deadline = time.monotonic() + 20
    while True:
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
        try:
            conn.request("GET", "/api/version", headers={"Host": host})
            return conn.getresponse().status
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.2)
        finally:
            conn.close()


def test_serve_on_every_address_answers_allowed_hosts_only(office):
    proc, port = _serve(office, "--host", "0.0.0.0", "--allow-host", "robot.local")
    try:
        assert _status(port, f"robot.local:{port}") == 200
        assert _status(port, f"localhost:{port}") == 200
        assert _status(port, f"attacker.example:{port}") == 421
    finally:
        proc.terminate()
        proc.wait(timeout=20)


def test_serve_on_every_address_without_allow_host_says_so(office):
    proc, port = _serve(office, "--host", "0.0.0.0")
    try:
        assert _status(port, f"192.168.1.20:{port}") == 421
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=20)
    assert "add --allow-host NAME" in err
