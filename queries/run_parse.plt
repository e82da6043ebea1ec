/** <test> Tests of run_parse.pl (prepared/4, kb_forget_plans/0) over mini.pl

Run with `swipl -g "load_test_files([]), run_tests" -t halt queries/run_parse.pl`.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/kb'], KB),
   atomic_list_concat([Dir, '/../tests/data/facts/mini.pl'], Facts),
   user:use_module(KB),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(run_parse).
:- use_module(run_parse).

remembered(N) :- aggregate_all(count, run_parse:prepared_query(_, _, _, _, _), N).

test(public_vars_leave_out_underscores, true(Names == ['X', 'Y'])) :-
    prepared("member(X-Y, [a-b]), _Z = 1", trusted, _, Pub),
    maplist(arg(1), Pub, Names).
test(goal_is_planned_and_callable, true(Xs == [1, 2])) :-
    prepared("member(X, [1, 2])", trusted, G, [_ = X]),
    findall(X, call(G), Xs).
test(a_text_asked_again_is_remembered, true(N1-N2 == 1-1)) :-
    kb_forget_plans,
    prepared("X = 1", trusted, _, _), remembered(N1),
    prepared("X = 1", trusted, _, _), remembered(N2).
test(modes_are_remembered_apart, true(N == 2)) :-
    kb_forget_plans,
    prepared("X = 1", trusted, _, _),
    prepared("X = 1", sandboxed, _, _),
    remembered(N).
test(forget_plans_forgets, true(N == 0)) :-
    prepared("X = 2", trusted, _, _),
    kb_forget_plans,
    remembered(N).
test(sandboxed_rejects_assert, error(kb_error(rejected(assertz(foo(1)), denied)))) :-
    prepared("assertz(foo(1))", sandboxed, _, _).
test(second_clause_is_a_syntax_error, error(syntax_error(kb_one_goal("halt.")))) :-
    prepared("true. halt.", trusted, _, _).
test(full_stop_is_optional, true(Pub == ['X' = 1])) :-
    prepared("X = 1.", trusted, G, Pub), call(G).

:- end_tests(run_parse).
