"""A tiny HTTP client for the API tests (http.client, so any header can be set)."""

from __future__ import annotations

import http.client
import json
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit


def request(url: str, method: str = "GET", path: str = "/", body: bytes | str | None = None,
            headers: dict[str, str] | None = None) -> tuple[int, Any, bytes]:
    parts = urlsplit(url)
    conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=30)
    try:
        if isinstance(body, str):
            body = body.encode("utf-8")
        conn.request(method, path, body=body, headers=headers or {})
        r = conn.getresponse()
        return r.status, r.headers, r.read()  # header names in any case, as HTTP says
    finally:
        conn.close()


def post_json(live, path: str, payload, *, token: str | None = "page", headers: dict | None = None):
    """POST ``payload`` (a value, or raw text when a str) as JSON; the page's token by default."""
    h = {"Content-Type": "application/json"}
    if token == "page":
        h["X-CSRF-Token"] = live.token
    elif token is not None:
        h["X-CSRF-Token"] = token
    h.update(headers or {})
    body = payload if isinstance(payload, (str, bytes)) else json.dumps(payload)
    status, hdrs, data = request(live.url, "POST", path, body, h)
    return status, json.loads(data.decode("utf-8")) if data else None


def world_bytes(world: Path) -> dict[str, bytes]:
    """The contents of the world's knowledge files, to show a request changed nothing."""
    return {n: (world / n).read_bytes() for n in ("world.pl", "journal.pl", "tags.yaml")
            if (world / n).exists()}
