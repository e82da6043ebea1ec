/** <test> Tests of run_all.pl (kb_all/10) over mini.pl

Run with `swipl -g "load_test_files([]), run_tests" -t halt queries/run_all.pl`.
Queries run in module user, as under the engine, so kb.pl is imported into
user here; facts are tests/data/facts/mini.pl. Pages are parsed back into
dicts.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/kb'], KB),
   atomic_list_concat([Dir, '/../tests/data/facts/mini.pl'], Facts),
   user:use_module(KB),
   load_files(user:Facts, [silent(true)]).

:- use_module(library(http/json)).

%   page_dict(+Json, -Dict): a page (header line, newline, rows array: answer_json.pl)
%   as one dict with the rows as `solutions`; an error as its dict.
page_dict(Json, Dict) :-
    (   sub_string(Json, Before, 1, After, "\n")
    ->  sub_string(Json, 0, Before, _, Head),
        sub_string(Json, _, After, 0, Rows),
        atom_json_dict(Head, H, [value_string_as(string)]),
        atom_json_dict(Rows, Sols, [value_string_as(string)]),
        Dict = H.put(solutions, Sols)
    ;   atom_json_dict(Json, Dict, [value_string_as(string)])
    ).

xs(Dict, Xs) :-
    findall(X, member(_{'X': X}, Dict.solutions), Xs).

:- begin_tests(kb_run_all).
:- use_module(run_all).

%   kb_all/10 hands its page to user:kb_query_reply/2 (in the engine, Python's): here, to a fact.
:- dynamic all_reply/2.
user:kb_query_reply(Id, Json) :- assertz(all_reply(Id, Json)).

%   all_(+Text, +IL, +Mode, +N, +TL, -Vars, -Page): kb_all/10's page, parsed, and its variables.
all_(Text, IL, Mode, N, TL, Vars, Page) :-
    retractall(all_reply(_, _)),
    kb_run_all:kb_all(7, Text, IL, Mode, N, TL, 1000, json, reply, VJson),
    atom_json_dict(VJson, V, [value_string_as(string)]),
    Vars = V.vars,
    all_reply(7, Json),
    page_dict(Json, Page).

test(all_gives_every_solution, true(V-Xs-M == ["X"]-[1, 2, 3]-false)) :-
    all_("member(X, [1,2,3])", 10000, trusted, 10, 5.0, V, P),
    xs(P, Xs), M = P.more.
test(all_stops_after_n, true(Xs-M-N == [1, 2]-true-2)) :-
    all_("member(X, [1,2,3])", 10000, trusted, 2, 5.0, _, P),
    xs(P, Xs), M = P.more, N = P.n.
test(all_exactly_n_has_no_more, true(Xs-M == [1, 2]-false)) :-
    all_("member(X, [1,2])", 10000, trusted, 2, 5.0, _, P),
    xs(P, Xs), M = P.more.
test(all_time_limit, true(K-V == "time_limit"-[])) :-
    get_time(T0),
    all_("repeat, fail", 100000000, trusted, 10, 0.2, V, P),
    get_time(T1),
    assertion(T1 - T0 < 2.0),
    K = P.error.kind.
test(all_inference_limit, true(K == "inference_limit")) :-
    all_("repeat, fail", 10000, trusted, 10, 5.0, _, P),
    K = P.error.kind.
test(all_inference_limit_stops_a_search_without_solutions, true(K == "inference_limit")) :-
    % no solution ever comes: only the watch's alarm can stop it before the time limit (30 s)
    all_("repeat, fail", 2000000, trusted, 10, 30.0, _, P),
    K = P.error.kind.
test(all_inference_watch_leaves_no_alarm, true(W == none)) :-
    all_("between(1, 5, X)", 10000, trusted, 10, 5.0, _, _),
    all_("repeat, fail", 10000, trusted, 10, 5.0, _, _),
    nb_getval(kb_inference_watch, W).
test(all_inference_limit_per_solution, true(N == 300)) :-
    all_("between(1, 300, X), atom_length(abc, _)", 100, trusted, 1000, 5.0, _, P),
    N = P.n.
test(all_a_later_solution_past_the_limit, true(K == "inference_limit")) :-
    all_("member(N, [1, 100000]), numlist(1, N, _)", 5000, trusted, 10, 5.0, _, P),
    K = P.error.kind.
test(all_sandboxed_rejects_assert, true(K == "rejected")) :-
    all_("assertz(foo(1))", 1000, sandboxed, 10, 5.0, _, P),
    K = P.error.kind.
test(all_syntax_error, true(K == "syntax")) :-
    all_("X = ", 1000, trusted, 10, 5.0, _, P),
    K = P.error.kind.
test(all_counts_cut_values, true(Cut-N == 2-3)) :-
    retractall(all_reply(_, _)),
    kb_run_all:kb_all(8, "member(A, [abcdefgh, ab, abcdefghij])", 10000, trusted, 10, 5.0, 8, json, reply, _),
    all_reply(8, Json),
    page_dict(Json, D),
    Cut = D.cut, N = D.n.
test(all_keeps_the_c_writers_page, true(R-Xs == []-[1, 2])) :-
    (   answer_json:native_pages
    ->  retractall(all_reply(_, _)),
        kb_run_all:kb_all(9, "member(X, [1,2])", 10000, trusted, 10, 5.0, 1000, json, keep, _),
        findall(J, all_reply(9, J), R),
        answer_json:kb_answer_taken(9, Json),
        page_dict(Json, D), xs(D, Xs),
        assertion(\+ answer_json:kb_answer_taken(9, _))
    ;   R = [], Xs = [1, 2]               % without the C writer the page is replied
    ).

:- end_tests(kb_run_all).
