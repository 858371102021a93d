"""A SPARQL 1.1 store over HTTP: the fleet's shared map lives there, not in semmap.

:class:`SparqlStore` speaks the SPARQL 1.1 Protocol (queries and updates by
POST, results as ``application/sparql-results+json``) to any store that
implements it; Oxigraph's ``oxigraph serve`` names its endpoints ``/query``
and ``/update`` under a base URL, which is the default here.

The HTTP client is the standard library's ``urllib.request``: it is kept with
Python itself, honours the usual proxy variables, and every request has a
timeout, so a store that does not answer makes a sync fail in seconds rather
than hang.  A sync makes two to four requests, so connection reuse (httpx's
reason to exist) buys nothing measurable on a loopback or LAN store
(``bench/fleet.py`` prints the round trip beside the sync).

Errors: :class:`StoreUnavailable` (the store could not be reached, answered an
HTTP error, or answered something that is not SPARQL results) means "try
again later" (exit status 1); :class:`SyncError` is bad input (exit status 2).
"""

from __future__ import annotations

import http.client
import json
import socket
import urllib.error
import urllib.parse
import urllib.request
from dataclasses import dataclass
from typing import Any

from kb.errors import SemmapError

__all__ = ["SyncError", "StoreUnavailable", "SparqlStore", "store_from_urls", "binding_value"]


class SyncError(SemmapError):
    """Bad input to a fleet sync: a bad URL or robot name, a store graph semmap did not write."""


class StoreUnavailable(SyncError):
    """The store could not be reached, refused a request, or answered garbage; retry later."""


_MAX_ERROR_TEXT = 160


def _check_url(url: str, what: str) -> str:
    parts = urllib.parse.urlsplit(url)
    if parts.scheme not in ("http", "https") or not parts.netloc:
        raise SyncError(f"{what} {url!r} is not an http(s) URL: give one such as http://127.0.0.1:7878")
    return url


def store_from_urls(store: str | None, query_url: str | None = None, update_url: str | None = None,
                    timeout: float = 10.0) -> "SparqlStore":
    """A store from a base URL (``BASE/query``, ``BASE/update``) and/or explicit endpoints.

    Raises:
        SyncError: no URL given, or one that is not http(s).
    """
    if store:
        base = _check_url(store, "--store").rstrip("/")
        query_url = query_url or base + "/query"
        update_url = update_url or base + "/update"
    if not query_url or not update_url:
        raise SyncError("no store given: pass --store URL (or both --query-url and --update-url)")
    return SparqlStore(_check_url(query_url, "--query-url"), _check_url(update_url, "--update-url"), timeout)


@dataclass(frozen=True)
class SparqlStore:
    """The two endpoints of one SPARQL 1.1 store."""

    query_url: str
    update_url: str
    timeout: float = 10.0

    def select(self, query: str) -> list[dict[str, dict]]:
        """Run a SELECT; the bindings as SPARQL JSON dicts (``{"type": "uri", "value": ...}``)."""
        doc = self._results(query)
        try:
            bindings = doc["results"]["bindings"]
            if not isinstance(bindings, list) or not all(isinstance(b, dict) for b in bindings):
                raise TypeError
        except (KeyError, TypeError):
            raise StoreUnavailable(f"store {self.query_url} answered a document that is not SPARQL "
                                   "SELECT results (no results.bindings list)") from None
        return bindings

    def query_raw(self, query: str, accept: str) -> tuple[str, bytes]:
        """Run any query; the answer's content type and bytes (for ``semmap sparql --store``)."""
        return self._post(self.query_url, query, "application/sparql-query", accept)

    def update(self, update: str) -> None:
        """Run a SPARQL UPDATE request; returns when the store acknowledged it (HTTP 2xx)."""
        self._post(self.update_url, update, "application/sparql-update", "*/*")

    def _results(self, query: str) -> dict:
        kind, data = self._post(self.query_url, query, "application/sparql-query",
                                "application/sparql-results+json")
        try:
            doc = json.loads(data.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            raise StoreUnavailable(f"store {self.query_url} answered {kind or 'an unnamed type'} that is "
                                   "not SPARQL JSON results") from None
        if not isinstance(doc, dict):
            raise StoreUnavailable(f"store {self.query_url} answered JSON that is not SPARQL results")
        return doc

    def _post(self, url: str, text: str, content_type: str, accept: str) -> tuple[str, bytes]:
        request = urllib.request.Request(
            url, data=text.encode("utf-8"), method="POST",
            headers={"Content-Type": f"{content_type}; charset=utf-8", "Accept": accept})
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                return response.headers.get("Content-Type", ""), response.read()
        except urllib.error.HTTPError as e:
            detail = _error_text(e)
            raise StoreUnavailable(f"store {url} answered HTTP {e.code} {e.reason}"
                                   + (f": {detail}" if detail else "")) from None
        except urllib.error.URLError as e:
            reason = e.reason.strerror if isinstance(e.reason, OSError) and e.reason.strerror else e.reason
            raise StoreUnavailable(f"cannot reach store {url}: {reason}") from None
        except (socket.timeout, TimeoutError):
            raise StoreUnavailable(f"store {url} did not answer within {self.timeout:g} s") from None
        except (ConnectionError, OSError) as e:
            raise StoreUnavailable(f"connection to store {url} failed: {e.strerror or e}") from None
        except (http.client.HTTPException, ValueError) as e:  # a broken answer (cut short, bad status line)
            raise StoreUnavailable(f"store {url} answered a broken HTTP response: {e}") from None


def _error_text(error: urllib.error.HTTPError) -> str:
    try:
        text = error.read().decode("utf-8", "replace")
    except Exception:
        return ""
    return " ".join(text.split())[:_MAX_ERROR_TEXT]


def binding_value(row: dict, name: str) -> Any:
    """The plain value of one variable of a SPARQL JSON row, or None when unbound."""
    cell = row.get(name)
    if cell is None:
        return None
    if not isinstance(cell, dict) or "value" not in cell:
        raise StoreUnavailable(f"the store's results are malformed: variable ?{name} has no value")
    return cell["value"]
