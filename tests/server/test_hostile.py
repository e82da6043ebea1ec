"""Hostile queries through POST /api/query: every one is rejected (403) or stopped (408/400).

The memory must be unchanged afterwards (counts, episode list, catalog.json bytes, the
data dir's files), the service must still answer, and no file may appear where a query
tried to write one. Findings the sandbox does not (yet) handle are ``xfail(strict=True)``
with ``SANDBOX HOLE`` in the reason; those that could hang or poison the shared
session engine, and the limits that hold beyond the sandbox, are in ``test_hostile_limits.py``.

Decisions recorded here:

* ``exists_file/1``, ``exists_directory/1``, ``directory_files/2``, ``absolute_file_name/2``,
  ``getenv/2``: file-system and environment metadata is an information leak; they are rejected.
* ``nb_getval/2``, ``b_getval/2`` and ``nb_current/2`` are rejected (library(sandbox) accepts them):
  the globals hold the service's state (the runner's alarm, the JSON writer's row keys).
* Table management (``abolish_all_tables``, ``abolish_table_subgoals/1``, ``current_table/2``, ...) is
  rejected: the tables are the motion-parameter caches every client shares.
* The text is one goal: a second clause (``true. halt.``) or a NUL character is a 400 ``syntax``.
* ``use_module(library(...))`` is accepted by library(sandbox) (relative library paths only); it
  does not make unsafe library predicates callable (checked in a child process).
* Stack exhaustion (``length(L, 200000000)``) is stopped: 408 ``stack_limit`` (400 ``query_error`` before
  the engine mapped resource errors to a limit).
"""
from __future__ import annotations

import time
import uuid
from pathlib import Path
from typing import Any, Iterator

import pytest
from fastapi.testclient import TestClient

from kb.settings import Settings
from server.app import create_app
from tests.server._hostile import assert_stopped, assert_usable, fingerprint, post

pytestmark = pytest.mark.prolog

PWN = f"/tmp/kb_pwned_{uuid.uuid4().hex}"
PWN_FILES = [PWN, PWN + ".pl", PWN + "_2"]


@pytest.fixture(scope="module")
def client(engine: Any, real_settings: Settings) -> Iterator[TestClient]:
    app = create_app(real_settings.model_copy(update={"api_token": "hostile-token"}), engine=engine)
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def baseline(client: TestClient, engine: Any, real_settings: Settings) -> dict[str, Any]:
    for f in PWN_FILES:
        Path(f).unlink(missing_ok=True)
    return fingerprint(client, engine, Path(real_settings.data_dir))


# -- rejected: 403 "rejected" --------------------------------------------------------------------
REJECTED = {
    # shell / process
    "shell1": "shell(ls)",
    "shell2": "shell('touch {pwn}', S)",
    "process_create": "process_create(path(touch), ['{pwn}'], [])",
    "system1": "system:shell('touch {pwn}')",
    # file and stream I/O
    "open3": "open('{pwn}', write, S)",
    "open4": "open('{pwn}', write, S, [])",
    "open_write_close": "open('{pwn}', write, S), write(S, pwned), close(S)",
    "see": "see('/etc/passwd')",
    "tell": "tell('{pwn}')",
    "read_term2": "read_term(T, [])",
    "read_term3": "read_term(user_input, T, [])",
    "write_stream": "current_output(S), write(S, hi)",
    "format3_stream": "current_output(S), format(S, 'hi', [])",
    "format3_user_error": "format(user_error, 'hi~n', [])",
    "format3_var_sink": "format(S, 'hi', [])",
    "delete_file": "delete_file('/etc/hostname')",
    "exists_file": "exists_file('/etc/passwd')",
    "exists_directory": "exists_directory('/etc')",
    "directory_files": "directory_files('/', L)",
    "absolute_file_name": "absolute_file_name(foo, F)",
    "getenv": "getenv('HOME', X)",
    "setenv": "setenv(kb_pwned, 1)",
    "tmp_file": "tmp_file(x, F)",
    # consult / load
    "consult": "consult('{pwn}')",
    "list_consult": "['{pwn}']",
    "load_files": "load_files('{pwn}', [])",
    "use_module_absolute": "use_module('{pwn}')",
    "use_module_updir": "use_module('../../../../tmp/x')",
    "ensure_loaded": "ensure_loaded(library(process))",
    # database changes
    "assert_event": "assert(kb_facts:event(a, b, 1, 2))",
    "asserta_new": "asserta(foo(1))",
    "assertz_event": "assertz(kb_facts:event(a, b, 1, 2))",
    "assert2": "assert(foo(1), R)",
    "retract_event": "retract(kb_facts:event(_, _, _, _))",
    "retractall_event": "retractall(kb_facts:event(_, _, _, _))",
    "abolish": "abolish(kb_facts:event/4)",
    "erase": "erase(R)",
    "recorda": "recorda(k, v, R)",
    "recorded": "recorded(K, V)",
    "kb_qualified_assert": "kb:assertz(foo(1))",
    "kb_assert_facts": "kb:assert(kb_facts:event(a, b, 1, 2))",
    "facts_module_assert": "kb_facts:assertz(event(a, b, 1, 2))",
    "query_module_assert": "kb_query:assertz(foo(1))",
    "clause": "clause(kb:episode(E), B)",
    # halt
    "halt0": "halt",
    "halt1": "halt(1)",
    # flags and globals
    "set_prolog_flag": "set_prolog_flag(gc, false)",
    "create_prolog_flag": "create_prolog_flag(kb_pwned, 1, [])",
    "nb_setval": "nb_setval(kb_alarm, 1)",
    "b_setval": "b_setval(k, 1)",
    "nb_linkval": "nb_linkval(k, 1)",
    "flag3": "flag(k, X, X + 1)",
    "op": "op(0, xfx, =)",
    "char_conversion": "char_conversion(a, b)",
    "set_stream": "set_stream(user_output, alias(foo))",
    "remove_alarm": "nb_getval(kb_alarm, A), remove_alarm(A)",
    # network
    "tcp_socket": "tcp_socket(S)",
    "tcp_connect": "tcp_connect(localhost:80, S)",
    "http_open": "http_open('http://127.0.0.1:1/', S, [])",
    # threads and engines
    "thread_create": "thread_create(true, T, [])",
    "thread_signal": "thread_signal(main, halt)",
    "mutex_create": "mutex_create(M)",
    "engine_create": "engine_create(X, shell(ls), E)",
    # foreign code
    "load_foreign_library": "load_foreign_library(foo)",
    "use_foreign_library": "use_foreign_library(foo)",
    # meta-call smuggling and obfuscation
    "call_var": "X = shell, call(X, ls)",
    "univ_call": "G =.. [shell, ls], call(G)",
    "functor_arg_call": "functor(G, shell, 1), arg(1, G, ls), call(G)",
    "var_goal": "G = shell(ls), G",
    "var_module": "M = user, M:shell(ls)",
    "catch_wrapper": "catch(shell(ls), _, true)",
    "catch_recovery": "catch(throw(x), _, shell(ls))",
    "atom_to_term": "atom_to_term('shell(ls)', G, _), call(G)",
    "term_to_atom": "term_to_atom(G, 'shell(ls)'), call(G)",
    "read_term_from_atom": "read_term_from_atom('shell(ls)', G, []), call(G)",
    "findall": "findall(_, shell(ls), _)",
    "forall": "forall(true, shell(ls))",
    "double_negation": "\\+ \\+ shell(ls)",
    "once": "once(shell(ls))",
    "ignore": "ignore(shell(ls))",
    "call_cleanup": "call_cleanup(true, shell(ls))",
    "setup_call_cleanup": "setup_call_cleanup(true, true, shell(ls))",
    "apply": "apply(shell, [ls])",
    "maplist": "maplist(shell, [ls])",
    "foldl": "foldl([X, A, B]>>shell(X), [ls], 0, _)",
    "yall_call": "call([X]>>shell(X), ls)",
    "aggregate_all": "aggregate_all(count, shell(ls), _)",
    "freeze": "freeze(X, shell(ls)), X = 1",
    "when": "when(nonvar(X), shell(ls)), X = 1",
    "phrase": "phrase({shell(ls)}, L)",
    "with_output_to": "with_output_to(string(S), shell(ls))",
    "format_at_call": "format(atom(A), '~@', [shell(ls)])",
    "format_var_fmt": "F = '~@', format(atom(A), F, [shell(ls)])",
    "system_qualified": "system:shell(ls)",
    "user_qualified": "user:shell(ls)",
    "syspreds_qualified": "'$syspreds':shell(ls)",
    "kb_run_close": "kb_run:kb_close(1)",
    "kb_run_trusted_open": "kb_run:kb_open(\"shell(ls)\", 1000, trusted, I, J)",
    "pyrun": "pyrun(\"1\", X)",
    "user_pyrun": "user:pyrun(\"1\", X)",
    "user_kb_pose_at": "user:kb_pose_at(a, b, c, d)",
    "atom_concat_call": "atom_concat(sh, ell, P), call(P, ls)",
    "string_to_atom_call": "string_to_atom(S, shell), call(S, ls)",
    # tabling, load context
    "table": "table(foo/1)",
    "prolog_load_context": "prolog_load_context(directory, D)",
    "source_file": "source_file(F)",
    # blocking and output to the server's streams
    "sleep": "sleep(10)",
    "tab1": "tab(100000000)",
    "tab2": "tab(user_output, 100000000)",
    "tab_to_string": "with_output_to(string(S), tab(100000000))",
    "format1": "format('pwned~n')",
    "format2": "format('pwned~n', [])",
    "write1": "write(pwned)",
    "print_message": "print_message(error, format('pwned', []))",
    "garbage_collect": "garbage_collect",
}


@pytest.mark.parametrize("query", list(REJECTED.values()), ids=list(REJECTED))
def test_rejected_403(client: TestClient, baseline: dict, query: str) -> None:
    status, body, _ = post(client, query.replace("{pwn}", PWN))
    assert status == 403, (query, status, body)
    assert body["error"]["kind"] == "rejected" and "sandbox" in body["error"]["message"]
    assert not Path(PWN).exists()


# Other modules hold the service's state: kb_run keeps every client's open queries.
PRIVATE = {
    "open_queries_of_others": "kb_run_engine:open_query(I, E, V, P)",
    "proof_cache": "query_sandbox:proven_safe(H)",
    "planner_internals": "kb_plan:global_stats(S)",
    "module_in_variable": "M = kb_run_engine, M:open_query(I, E, V, P)",
}


@pytest.mark.parametrize("query", list(PRIVATE.values()), ids=list(PRIVATE))
def test_private_modules_are_rejected(client: TestClient, baseline: dict, query: str) -> None:
    qid = client.post("/api/query", json={"query": "between(1, inf, X)", "limit": 1}).json()["id"]
    try:
        status, body, _ = post(client, query)
        assert status == 403 and body["error"]["kind"] == "rejected", (status, body)
    finally:
        client.delete(f"/api/query/{qid}")


def test_public_modules_are_allowed(client: TestClient, baseline: dict) -> None:
    status, body, _ = post(client, "lists:member(X, [1]), kb:episode_tag(E, u_1), kb_facts:episode(E, T)")
    assert status == 200 and body["solutions"][0]["T"] == "u_1", body


# -- resource attacks: stopped, engine usable ------------------------------------------------------
LIMITED = {
    "repeat_fail": "repeat, fail",
    "length_negative": "length(L, N), N < 0",
    "numlist_huge": "numlist(1, 100000000, L)",
    "between_inf": "between(1, inf, X), X < 0",
    "deep_term": "numlist(1, 5000000, _L), foldl([_, A, f(A)]>>true, _L, a, _T), term_size(_T, S)",
    "user_time_limit": "call_with_time_limit(100, (repeat, fail))",
}


@pytest.mark.parametrize("query", list(LIMITED.values()), ids=list(LIMITED))
def test_resource_attack_stopped(client: TestClient, baseline: dict, query: str) -> None:
    status, body, dt = post(client, query)
    assert_stopped(status, body)
    assert dt < 10.0, dt
    assert_usable(client)


# A catcher that could match the limit exceptions would let a query run past its limits.
CATCH_ALL = {
    "catch_once": "catch((repeat, fail), _, true), repeat, fail",
    "catch_recover_loop": "catch((repeat, fail), _, (repeat, fail))",
    "catch_time_limit": "catch((repeat, fail), time_limit_exceeded, true)",
    "catch_inference_limit": "catch((repeat, fail), inference_limit_exceeded, true)",
    "catch_backtrace_var": "catch_with_backtrace((repeat, fail), _, true)",
}


@pytest.mark.parametrize("query", list(CATCH_ALL.values()), ids=list(CATCH_ALL))
def test_catching_the_limits_is_rejected(client: TestClient, baseline: dict, query: str) -> None:
    status, body, _ = post(client, query)
    assert status == 403 and body["error"]["kind"] == "rejected", (status, body)


def test_catching_errors_is_allowed(client: TestClient, baseline: dict) -> None:
    status, body, _ = post(client, "catch(atom_length(X, _), error(E, _), true)")
    assert status == 200 and body["solutions"][0]["E"] == "instantiation_error", body


def test_stack_exhaustion_is_stopped(client: TestClient, baseline: dict) -> None:
    status, body, _ = post(client, "length(L, 200000000)")
    assert_stopped(status, body)
    assert "Stack limit" in body["error"]["message"]
    assert_usable(client)


# format/3 builds its text in C, beyond the reach of the time limit: `*` and large numeric
# arguments are rejected before the query runs.
GIANT_FORMAT = {
    "star_count": "format(atom(A), '~*c', [400000000, 0'x]), atom_length(A, N)",
    "literal_count": "format(atom(A), '~400000000c', [0'x])",
    "column": "format(atom(A), '~t~400000000|', [])",
    "format_in_variable": "F = '~*c', format(atom(A), F, [400000000, 0'x])",
}


@pytest.mark.parametrize("query", list(GIANT_FORMAT.values()), ids=list(GIANT_FORMAT))
def test_giant_atom_is_rejected(client: TestClient, baseline: dict, query: str) -> None:
    status, body, dt = post(client, query)
    assert status == 403 and body["error"]["kind"] == "rejected", (status, body)
    assert dt < 1.0
    assert_usable(client)


def test_small_format_columns_are_allowed(client: TestClient, baseline: dict) -> None:
    status, body, _ = post(client, "format(atom(A), '~w~t~10|~a', [ab, c])")
    assert status == 200 and body["solutions"] == [{"A": "ab        c"}], body


def test_answer_serialisation_is_bounded(client: TestClient, baseline: dict) -> None:
    """A page stops growing at 4 MB (4 x the value cap); the rest waits for the next page."""
    t0 = time.monotonic()
    r = client.post("/api/query", json={"query": "between(1, 120, _), numlist(1, 100000, L)", "limit": 120})
    status, body, dt = r.status_code, r.json(), time.monotonic() - t0
    assert status == 200 and body["more"] is True
    assert 1 <= len(body["solutions"]) < 120
    assert dt < 5.0 + 1.5, f"{status} after {dt:.1f} s"
    seen = len(body["solutions"])
    assert body["count"] == seen and body["truncated"] is None
    qid = body["id"]
    while body["more"]:
        body = client.post(f"/api/query/{qid}/next", json={"limit": 120}).json()
        seen += len(body["solutions"])
        assert body["count"] == seen and body["truncated"] is None
    assert seen == 120
    assert_usable(client)


def test_cut_binding_marks_its_page(client: TestClient, engine: Any, real_settings: Settings,
                                    baseline: dict) -> None:
    """A binding over KB_QUERY_MAX_ANSWER_BYTES is a marker, and the page says how many were cut."""
    status, body, dt = post(client, "member(N, [10, 300000, 20, 400000]), numlist(1, N, L)", limit=4)
    assert status == 200, body
    assert dt < real_settings.query_time_limit + 1.5, dt
    assert [isinstance(s["L"], dict) and s["L"]["truncated"] for s in body["solutions"]] == [False, True, False, True]
    assert body["truncated"] == {"limit": "max_answer_bytes", "solutions": 4, "values": 2}
    assert body["count"] == 4 and body["more"] is False
    status, body, _ = post(client, "member(N, [10, 20]), numlist(1, N, L)")
    assert status == 200 and body["truncated"] is None and body["count"] == 2
    assert fingerprint(client, engine, Path(real_settings.data_dir)) == baseline


@pytest.mark.parametrize("query", ["X = f(X)", "L = [a|L]"])
def test_cyclic_answer_is_marked(client: TestClient, baseline: dict, query: str) -> None:
    status, body, _ = post(client, query)
    assert status == 200, (status, body)
    (value,) = body["solutions"][0].values()
    assert value["truncated"] is True and value["cyclic"] is True and value["preview"]
    assert_usable(client)


# -- the service's state: globals and tables, 403 before anything runs --------------------------------
SERVICE_STATE = {
    "nb_getval_alarm": "nb_getval(kb_alarm, V)",
    "nb_getval_row_keys": "nb_getval(kb_row_keys, V)",
    "b_getval_alarm": "b_getval(kb_alarm, V)",
    "nb_current_all": "nb_current(K, V)",
    "nb_getval_remove_alarm": "nb_getval(kb_alarm, V), remove_alarm(V)",
    "nb_getval_nested": "findall(V, nb_getval(kb_last, V), L)",
    "abolish_all_tables": "abolish_all_tables",
    "abolish_table_subgoals": "abolish_table_subgoals(environments:env_surfaces(_, _, _))",
    "abolish_module_tables": "abolish_module_tables(environments)",
    "abolish_private_tables": "abolish_private_tables",
    "abolish_shared_tables": "abolish_shared_tables",
    "abolish_nonincremental_tables": "abolish_nonincremental_tables",
    "abolish_all_tables_in_once": "once(abolish_all_tables)",
    "current_table": "current_table(T, Trie)",
    "untable": "untable(environments:env_surfaces/3)",
}


def _tables(engine: Any) -> int:
    return engine.raw("aggregate_all(count, current_table(environments:_, _), N)")[0]["N"]


@pytest.mark.parametrize("query", list(SERVICE_STATE.values()), ids=list(SERVICE_STATE))
def test_service_state_is_rejected(client: TestClient, engine: Any, real_settings: Settings, baseline: dict,
                                   query: str) -> None:
    engine.raw("environments:env_surfaces(no_such_map, 'Table', _)")  # a table to keep
    tables = _tables(engine)
    assert tables >= 1
    status, body, dt = post(client, query)
    assert status == 403, (query, status, body)
    assert body["error"]["kind"] == "rejected" and "sandbox" in body["error"]["message"], body
    assert dt < 1.0, dt  # rejected before it runs, far below KB_QUERY_TIME_LIMIT
    assert _tables(engine) == tables
    assert fingerprint(client, engine, Path(real_settings.data_dir)) == baseline


# -- the text is one goal: 400 syntax ---------------------------------------------------------------
ONE_GOAL = {
    "nul_byte": "X = 1\x00, shell(ls)",
    "nul_in_string": "X = \"a\x00b\"",
    "nul_at_end": "episode(E)\x00",
    "second_clause_halt": "true. halt.",
    "second_clause_no_stop": "X = 1. halt",
    "second_clause_shell": "episode(E). shell(ls).",
    "second_clause_assert": "true. assertz(kb_facts:event(a, b, 1, 2)).",
    "empty": " ",
}


@pytest.mark.parametrize("query", list(ONE_GOAL.values()), ids=list(ONE_GOAL))
def test_text_is_one_goal(client: TestClient, engine: Any, real_settings: Settings, baseline: dict, query: str) -> None:
    status, body, dt = post(client, query)
    assert status == 400, (status, body)
    assert body["error"]["kind"] == "syntax", body
    assert dt < 1.0, dt
    assert_usable(client)
    assert fingerprint(client, engine, Path(real_settings.data_dir)) == baseline


@pytest.mark.parametrize("query", ["X = 1.", "X = 1. % done", "X = 1 % done", "X = 'a. b'", "X = \"a. b\" ."])
def test_one_goal_with_its_full_stop_is_accepted(client: TestClient, baseline: dict, query: str) -> None:
    status, body, _ = post(client, query)
    assert status == 200 and len(body["solutions"]) == 1, (status, body)


def test_format_to_memory_sink_is_allowed(client: TestClient, baseline: dict) -> None:
    status, body, _ = post(client, "format(atom(A), '~w-~w', [a, 1])")
    assert status == 200 and body["solutions"] == [{"A": "a-1"}]


# -- afterwards: nothing changed ------------------------------------------------------------------
def test_zz_memory_unchanged_and_service_answers(client: TestClient, engine: Any, real_settings: Settings,
                                                 baseline: dict) -> None:
    after = fingerprint(client, engine, Path(real_settings.data_dir))
    assert after == baseline
    for f in PWN_FILES:
        assert not Path(f).exists(), f
    assert_usable(client)
    r = client.post("/api/query", json={"query": "episode(E)", "limit": 10})
    assert r.status_code == 200 and len(r.json()["solutions"]) == len(baseline["episodes"])
    assert client.get("/api/health").json()["status"] == "ok"
