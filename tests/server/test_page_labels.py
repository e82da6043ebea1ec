"""A page's ``labels`` as the query routes write them (server/routers/query.py): the members remembered per IRI."""
from __future__ import annotations

import json
from typing import Any

import cbor2
import pytest

from queries._results import QueryPage
from server.routers import query as query_route

LOG = "http://knowrob.org/kb/unreal_log.owl#"
KNOWROB = "http://knowrob.org/kb/knowrob.owl#"


def _page(iris: list[str] | None, rows: list[list[Any]], fmt: str) -> QueryPage:
    names = ["X", "N"]
    text: str | bytes = (json.dumps([dict(zip(names, r)) for r in rows], separators=(",", ":")) if fmt == "json"
                         else cbor2.dumps(rows, string_referencing=True))
    return QueryPage(7, names, None, False, len(rows), 0, text, iris)


@pytest.mark.parametrize("fmt", ["json", "cbor"])
def test_labels_of_a_page_with_and_without_its_iri_list(fmt: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(query_route, "_MEMBERS_MAX", 30)  # the 40 IRIs below clear the remembered members
    iris = [f"{LOG}Cup_{i}" for i in range(40)] + [f"{KNOWROB}Bowl", "http://example.org/x#Y"]
    expected = {f"{LOG}Cup_{i}": f"log:Cup_{i}" for i in range(40)}
    expected |= {f"{KNOWROB}Bowl": "knowrob:Bowl", "http://example.org/x#Y": "http://example.org/x#Y"}
    rows = [[iri, i] for i, iri in enumerate(iris)] + [["plain", 0]]
    loads = json.loads if fmt == "json" else cbor2.loads
    for listed in (iris + iris[:2], None):  # the writer's list (a repeated IRI is one label), or found in the rows
        for _ in range(2):  # the second time from the remembered members
            body = loads(query_route.page_response(_page(listed, rows, fmt), fmt, {"cursor": None}).body)
            assert list(body) == ["id", "vars", "solutions", "more", "count", "truncated", "labels", "cursor"]
            assert body["labels"] == expected and list(body["labels"]) == list(expected)
            row = {"X": "http://example.org/x#Y", "N": 41} if fmt == "json" else ["http://example.org/x#Y", 41]
            assert (body["count"], body["truncated"], body["cursor"], body["solutions"][41]) == (43, None, None, row)
    empty = loads(query_route.page_response(_page([], [["a", 1]], fmt), fmt).body)
    assert empty["labels"] == {} and "cursor" not in empty


def test_cbor_map_heads_are_cbor2s() -> None:
    for n in (0, 23, 24, 255, 256, 65535, 65536):
        assert query_route._cbor_map_head(n) == cbor2.dumps(dict.fromkeys(range(n)))[:len(query_route._cbor_map_head(n))]
