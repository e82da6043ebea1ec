/** <test> Tests of run.pl (kb_open/4, kb_next/4, kb_close/1) over mini.pl

Run with `swipl -g "load_test_files([]), run_tests" -t halt queries/run.pl`.
Queries run in module user, as under the engine, so kb.pl is imported into
user here; facts are tests/data/facts/mini.pl, pose stubs
tests/data/facts/mini_poses.pl. Json results are parsed back into dicts.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/kb'], KB),
   atomic_list_concat([Dir, '/../tests/data/facts/mini.pl'], Facts),
   atomic_list_concat([Dir, '/../tests/data/facts/mini_poses.pl'], Poses),
   user:use_module(KB),
   load_files(user:Facts, [silent(true)]),
   load_files(user:Poses, [silent(true)]).

:- use_module(library(http/json)).

%   open_(+Text, -Id): open with a generous inference limit.
open_(Text, Id) :-
    kb_run:kb_open(Text, 10000000, Id, Json),
    must_be(string, Json),
    Id > 0.

%   next_(+Id, +N, +TimeLimit, -Dict): one page, parsed.
next_(Id, N, TL, Dict) :-
    kb_run:kb_next(Id, N, TL, Json),
    page_dict(Json, Dict).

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

page(Dict, Sols, More) :-
    Sols = Dict.solutions, More = Dict.more.

xs(Dict, Xs) :-
    findall(X, member(_{'X': X}, Dict.solutions), Xs).

:- begin_tests(kb_run).
:- use_module(run).

test(open_reports_vars, true(V == ["X", "Y"])) :-
    kb_open("member(X-Y, [1-a]), _Hidden = 1", 1000, Id, Json),
    atom_json_dict(Json, D, [value_string_as(string)]),
    get_dict(vars, D, V),
    kb_close(Id).
test(paging_more, true(Pages == [[1,2]-true, [3,4]-true, [5]-false])) :-
    open_("member(X, [1,2,3,4,5])", Id),
    next_(Id, 2, 5.0, P1), xs(P1, X1),
    next_(Id, 2, 5.0, P2), xs(P2, X2),
    next_(Id, 2, 5.0, P3), xs(P3, X3),
    Pages = [X1-P1.more, X2-P2.more, X3-P3.more].
test(paging_exact_end, true(Pages == [[1,2]-true, [3,4]-false])) :-
    open_("member(X, [1,2,3,4])", Id),
    next_(Id, 2, 5.0, P1), xs(P1, X1),
    next_(Id, 2, 5.0, P2), xs(P2, X2),
    Pages = [X1-P1.more, X2-P2.more].
test(closed_after_last_page, true(K == "unknown_query")) :-
    open_("member(X, [1])", Id),
    next_(Id, 5, 5.0, P1), P1.more == false,
    next_(Id, 1, 5.0, P2),
    K = P2.error.kind.
test(no_solutions, true(S-M == []-false)) :-
    open_("episode(no_such_episode)", Id),
    next_(Id, 10, 5.0, P),
    page(P, S, M).
test(memory_query, true(Tags == ["mA", "mB"])) :-
    open_("episode_tag(_E, T)", Id),
    next_(Id, 10, 5.0, P),
    findall(T, member(_{'T': T}, P.solutions), Tags0), msort(Tags0, Tags).
test(json_values, true(Row =@= _{'A': 1, 'B': 2.5, 'C': "x", 'D': "s", 'E': [1, "a"],
                                 'F': _{functor: "f", args: [1]}, 'G': null, 'H': "inf"})) :-
    open_("A = 1, B = 2.5, C = x, D = \"s\", E = [1, a], F = f(1), G = _, H is inf", Id),
    next_(Id, 1, 5.0, P),
    P.solutions = [Row].
test(open_end_is_inf_string, true(E == "inf")) :-
    open_("occurs(mB, 'TouchingSituation_b2', _, E)", Id),
    next_(Id, 1, 5.0, P),
    P.solutions = [_{'E': E}].
test(syntax_error, true(Id-K == -1-"syntax")) :-
    kb_open("member(X, [1,2", 1000, Id, Json),
    atom_json_dict(Json, D, [value_string_as(string)]),
    K = D.error.kind.
test(syntax_error_has_message, true(Msg \== "")) :-
    kb_open("foo(", 1000, _, Json),
    atom_json_dict(Json, D, [value_string_as(string)]),
    Msg = D.error.message.
test(not_callable, true(K == "runtime")) :-
    kb_open("42", 1000, -1, Json),
    atom_json_dict(Json, D, [value_string_as(string)]),
    K = D.error.kind.
test(ambiguous_name_error, true(K-Msg == "ambiguous_name"-true)) :-
    open_("type(_, 'CounterTop')", Id),
    next_(Id, 1, 5.0, P),
    K = P.error.kind,
    ( sub_string(P.error.message, _, _, _, "Countertop") -> Msg = true ; Msg = false ).
test(runtime_error_closes, true(K-N == "runtime"-0)) :-
    open_("actor_pose(nope, x, 1.0, _)", Id),
    next_(Id, 1, 5.0, P),
    K = P.error.kind,
    kb_open_count(N).
test(time_limit, true(K-K2-S == "time_limit"-"unknown_query"-[1])) :-
    open_("repeat, fail", Id),
    get_time(T0),
    next_(Id, 1, 0.2, P),
    get_time(T1),
    assertion(T1 - T0 < 2.0),
    K = P.error.kind,
    next_(Id, 1, 0.2, P2),
    K2 = P2.error.kind,
    open_("X = 1", Id2),
    next_(Id2, 1, 5.0, P3),
    xs(P3, S).
test(inference_limit, true(K == "inference_limit")) :-
    kb_open("repeat, fail", 10000, Id, _),
    next_(Id, 1, 5.0, P),
    K = P.error.kind.
test(inference_limit_per_solution, true(Xs == [1, 2, 3])) :-
    kb_open("member(X, [1,2,3])", 10000, Id, _),
    next_(Id, 10, 5.0, P),
    xs(P, Xs).
test(close_frees, true(N0-N1 == 1-0)) :-
    kb_open_count(B),
    open_("member(X, [1,2,3])", Id),
    kb_open_count(C), N0 is C - B,
    kb_close(Id),
    kb_open_count(D), N1 is D - B.
test(close_unknown_is_noop) :-
    kb_close(999999).
test(query_is_planned, true(Evs == ["http://knowrob.org/kb/unreal_log.owl#GraspingSomething_b1"])) :-
    open_("occurs(E, Ev, _, _), type(Ev, 'GraspingSomething'), episode_tag(E, mB)", Id),
    next_(Id, 10, 5.0, P),
    findall(Ev, member(_{'E': _, 'Ev': Ev}, P.solutions), Evs).

test(sandboxed_rejects_assert, true(Id-K == -1-"rejected")) :-
    kb_open("assertz(foo(1))", 1000, sandboxed, Id, Json),
    atom_json_dict(Json, D, [value_string_as(string)]),
    K = D.error.kind.
test(sandboxed_accepts_memory_query, true(Xs == [1])) :-
    kb_open("episode(mA), X = 1", 100000, sandboxed, Id, _),
    Id > 0,
    next_(Id, 5, 5.0, P),
    xs(P, Xs).

%   A cap below the 200-character preview still gives a marker.
test(tiny_value_cap_marks_short_values, true(T-B == true-6)) :-
    open_("X = abcd", Id),
    kb_run:kb_next(Id, 5, 5.0, 3, Json),
    page_dict(Json, D),
    [Row] = D.solutions,
    T = Row.'X'.truncated, B = Row.'X'.bytes.
test(negative_page_size, error(type_error(nonneg, -1))) :-
    open_("member(X, [1,2])", Id),
    kb_run:kb_next(Id, -1, 5.0, 1000, _).
test(rows_after_the_budget_wait, true(Ns == [2, 2])) :-
    open_("member(X, [1,2,3,4]), atom_length(abcdefghij, _)", Id),
    findall(N, ( between(1, 2, _),
                 kb_run:kb_next(Id, 2, 5.0, 1000000, J),
                 page_dict(J, D),
                 length(D.solutions, N) ), Ns).


%   The text is one goal: what follows its full stop is an error, not ignored.
error_kind(Text, K) :-
    kb_open(Text, 1000, Id, Json),
    assertion(Id == -1),
    atom_json_dict(Json, D, [value_string_as(string)]),
    K = D.error.kind.
test(second_clause_is_a_syntax_error, true(Ks == ["syntax", "syntax", "syntax"])) :-
    maplist(error_kind, ["true. halt.", "X = 1. Y = 2", "true. halt"], Ks).
test(second_clause_is_named, true(Sub == true)) :-
    kb_open("true. halt.", 1000, _, Json),
    atom_json_dict(Json, D, [value_string_as(string)]),
    ( sub_string(D.error.message, _, _, _, "expected one goal") -> Sub = true ; Sub = false ).
test(empty_text_is_a_syntax_error, true(K == "syntax")) :-
    error_kind("  ", K).
test(full_stop_and_comments_are_accepted, true(Xs == [[1], [1], [1], ["a. b"]])) :-
    findall(X1, ( member(T, ["X = 1.", "X = 1. % done", "X = 1 % done", "X = 'a. b'"]),
                  open_(T, Id), next_(Id, 5, 5.0, P), xs(P, X1) ), Xs).

%   The page counts the bindings it replaced by a marker.
test(page_counts_cut_values, true(Cut-More == 2-false)) :-
    open_("member(A, [abcdefgh, ab, abcdefghij])", Id),
    kb_run:kb_next(Id, 5, 5.0, 8, Json),
    page_dict(Json, D),
    Cut = D.cut, More = D.more.
test(page_without_cuts_says_0, true(Cut == 0)) :-
    open_("member(A, [a, b])", Id),
    kb_run:kb_next(Id, 5, 5.0, 1000, Json),
    page_dict(Json, D),
    Cut = D.cut.

test(kill_of_an_ended_query_signals_nothing, [true(S == false)]) :-
    kb_kill(987654321, S).

test(throttle_of_an_ended_query_is_a_no_op) :-
    kb_throttle(987654321).

%   A page's alarm is removed once: an engine whose next page fails to open (here its MaxBytes is not
%   an integer) does not remove the previous page's alarm again. A removed alarm's memory goes to the
%   next alarm this thread makes (the sentinel here); removing the stale handle again would remove
%   the sentinel, which then never fires.
test(a_removed_page_alarm_is_not_removed_again, true(Fired-K == true-"runtime")) :-
    kb_open("member(X, [1,2,3])", 10000, Id, _),
    kb_next(Id, 1, 5.0, _),
    nb_setval(run_plt_sentinel, false),
    alarm(0.05, nb_setval(run_plt_sentinel, true), S, [remove(false)]),
    kb_next(Id, 1, 5.0, not_a_size, json, Json),
    atom_json_dict(Json, D, [value_string_as(string)]),
    K = D.error.kind,
    sleep(0.3),
    nb_getval(run_plt_sentinel, Fired),
    (   Fired == true
    ->  remove_alarm(S)
    ;   true                            % removed (freed) already: its handle is stale
    ).

%   Pages go to user:kb_query_reply/2 (in the engine, Python's): here, to a fact.
:- dynamic all_reply/2.
user:kb_query_reply(Id, Json) :- assertz(all_reply(Id, Json)).

%   A kill is also the next request of a thread that waits for its next
%   page (its abort's wake-up can be missed): the thread ends on the request
%   alone, without computing another page.
test(a_query_waiting_for_its_next_page_ends_on_the_kill_request, true(Pages-Ended == 1-yes)) :-
    Id = 2000001,
    retractall(all_reply(_, _)),
    kb_spawn(Id, "member(X, [1,2,3])", 1000000, 64000000, page(1, 5.0, 1000, normal, json), _),
    get_time(T0), Until is T0 + 5,
    reply_came(Id, Until),
    with_mutex(kb_query_threads, retract(kb_run:query_in(Id, T))),
    thread_send_message(T, kb_killed),
    Gone is -Id,
    ( reply_came(Gone, Until) -> Ended = yes ; Ended = no ),
    aggregate_all(count, all_reply(Id, _), Pages),
    retractall(all_reply(_, _)).

%   reply_came(+Id, +Until): a reply to Id came, or fail at Until.
reply_came(Id, Until) :-
    (   all_reply(Id, _)
    ->  true
    ;   get_time(Now), Now < Until,
        sleep(0.01),
        reply_came(Id, Until)
    ).

%   Query threads killed at random moments of their pages (throttled or not, some past their time
%   limit) leave library(time)'s alarms sound. An alarm removed twice (at its page's end, then by the
%   thread's at_exit after a kill came in between) crashed the process within a few seconds of this
%   load (pl-rec.c: scanAtomsRecord, freeRecord).
%   The test waits until the killed threads are gone (they leave no thread to end while the process
%   halts: library(time) of SWI-Prolog 9.0 can deadlock its halt against a thread ending then).
test(killed_query_threads_keep_the_alarms_sound, true(Left-Busy == 0-0)) :-
    busy_threads(B0),
    set_random(seed(17)),
    get_time(T0), End is T0 + 4,
    kill_load(End, 1000000),
    kb_thread_count(Left),
    get_time(T1), Until is T1 + 10,
    threads_back(B0, Until, Busy),
    retractall(all_reply(_, _)).

%   busy_threads(-N): Prolog threads running, less the idle query threads (run.pl's queue kb_idle).
busy_threads(N) :-
    aggregate_all(count, thread_property(_, status(running)), R),
    message_queue_property(kb_idle, size(I)),
    N is R - I.

%   threads_back(+B0, +Until, -More): More threads busy than B0 once they are back, or at Until.
threads_back(B0, Until, More) :-
    busy_threads(B),
    get_time(Now),
    (   ( B =< B0 ; Now > Until )
    ->  More is max(0, B - B0)
    ;   sleep(0.05),
        threads_back(B0, Until, More)
    ).

kill_load(End, _) :-
    get_time(Now), Now > End, !.
kill_load(End, Id0) :-
    forall(between(1, 6, K), ( Id is Id0 + K, spawn_killed(Id) )),
    Id1 is Id0 + 6,
    kill_load(End, Id1).

spawn_killed(Id) :-
    random_member(Mode, [normal, throttled, throttled]),
    random_member(TL, [0.004, 0.02, 5.0]),
    random_member(Goal, ["between(1, inf, X), numlist(1, 300, L), sum_list(L, _)",
                         "between(1, 40, X), numlist(1, 30000, L), sum_list(L, _)", "member(X, [1,2,3])"]),
    kb_spawn(Id, Goal, 100000000, 64000000, page(2, TL, 1000, Mode, json), _),
    random(R),
    (   R < 0.3
    ->  true
    ;   R < 0.6
    ->  ignore(kb_post(Id, page(2, 0.01, 1000, throttled, json))),
        kb_throttle(Id)
    ;   ignore(kb_post(Id, page(1, 0.05, 1000, normal, json))),
        kb_throttle(Id),
        S is R / 50, sleep(S)
    ),
    kb_kill(Id).

%   A kill whose abort signal was lost (SWI-Prolog 9.0 drops one that comes
%   while the thread is inside some foreign predicates) still stops the
%   page: here the thread is only marked killed, as kb_kill/2 marks it,
%   and no signal is sent; the page's inference watch ends the thread
%   within its next tick, long before the page's 5 s time limit.
test(a_kill_without_its_signal_stops_the_page_at_the_next_watch_tick, true(Ended == yes)) :-
    Id = 2000201,
    retractall(all_reply(_, _)),
    kb_spawn(Id, "between(1, inf, X), X < 0", 100000000, 64000000, page(1, 5.0, 1000, normal, json), _),
    sleep(0.05),
    with_mutex(kb_query_threads, retract(kb_run:query_in(Id, T))),
    assertz(kb_run:killed(T)),
    get_time(T0), Until is T0 + 1,
    Gone is -Id,
    ( reply_came(Gone, Until) -> Ended = yes ; Ended = no ),
    retractall(all_reply(_, _)).

%   kb_stop_threads/2 ends every query thread, whether it runs a query, waits
%   for its next page or waits idle for its next query; the process then has
%   none left to end while Prolog cleans up at exit.
test(stop_threads_ends_running_waiting_and_idle_threads, true(Left-W-I == 0-0-0)) :-
    retractall(all_reply(_, _)),
    Page = page(1, 5.0, 1000, normal, json),
    kb_spawn(2000101, "between(1, inf, X), X < 0", 100000000, 64000000, Page, _),
    kb_spawn(2000102, "member(X, [1,2,3])", 1000000, 64000000, Page, _),
    kb_spawn(2000103, "member(X, [1])", 1000000, 64000000, page(5, 5.0, 1000, normal, json), _),
    get_time(T0), Until is T0 + 5,
    reply_came(2000102, Until),
    reply_came(2000103, Until),
    idle_came(Until),
    kb_stop_threads(5, Left),
    aggregate_all(count, kb_run:worker_thread(_), W),
    message_queue_property(kb_idle, size(I)),
    retractall(all_reply(_, _)).

%   An idle thread ends on kb_stop_threads/2's stop request, and runs it
%   as no query.
test(an_idle_thread_ends_on_the_stop_request_alone, true(Gone-Replies == yes-[])) :-
    retractall(all_reply(_, _)),
    kb_spawn(2000301, "member(X, [1])", 1000000, 64000000, page(5, 5.0, 1000, normal, json), _),
    get_time(T0), Until is T0 + 5,
    reply_came(2000301, Until),
    idle_came(Until),
    thread_get_message(kb_idle, idle(T), [timeout(0)]),
    thread_send_message(T, run(kb_stop, true, [], 0, 0)),
    ( gone_by(T, Until) -> Gone = yes ; Gone = no ),
    findall(J, all_reply(kb_stop, J), Replies),     % not run as a query
    retractall(all_reply(_, _)).

%   gone_by(+Thread, +Until): Thread has ended, or fail at Until.
gone_by(T, Until) :-
    (   \+ catch(thread_property(T, status(_)), _, fail)
    ->  true
    ;   get_time(Now), Now < Until,
        sleep(0.01),
        gone_by(T, Until)
    ).

%   idle_came(+Until): a query thread waits idle in kb_idle, or fail at Until.
idle_came(Until) :-
    (   message_queue_property(kb_idle, size(S)), S > 0
    ->  true
    ;   get_time(Now), Now < Until,
        sleep(0.01),
        idle_came(Until)
    ).

:- end_tests(kb_run).
