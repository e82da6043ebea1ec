/** <test> Tests of query_sandbox.pl (kb_safe_goal/1) over mini.pl

A goal is safe when it only reads the memory and computes; a goal that
changes the database, names a module holding the service's state, writes
unboundedly or catches the limit exceptions is rejected with
kb_error(rejected(Culprit, Why)).
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/kb'], KB),
   atomic_list_concat([Dir, '/../tests/data/facts/mini.pl'], Facts),
   user:use_module(KB),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(query_sandbox).
:- use_module(query_sandbox).

rejected(Goal, Why) :-
    catch(( kb_safe_goal(Goal), Why = accepted ),
          error(kb_error(rejected(_, Why0)), _),
          ( Why0 == denied -> Why = denied ; Why = refused )).

test(memory_query_is_safe) :-
    kb_safe_goal((episode(E), occurs(E, _, S, T), S < T)).
test(list_library_is_safe) :-
    kb_safe_goal((numlist(1, 5, L), sum_list(L, _))).
test(assert_is_denied, true(W == denied)) :-
    rejected(assertz(user:foo(1)), W).
test(nested_retract_is_denied, true(W == denied)) :-
    rejected((true, findall(x, retract(foo(_)), _)), W).
test(state_module_is_denied, true(W == denied)) :-
    rejected(kb_run_engine:open_query(_, _, _, _), W).
test(own_proofs_are_private, true(W == denied)) :-
    rejected(query_sandbox:proven_safe(_), W).
test(format_to_a_string_is_safe) :-
    kb_safe_goal(format(string(_), "~w-~a", [x, y])).
test(format_with_a_huge_column_is_denied, true(W == denied)) :-
    rejected(format(string(_), "~100000c", [0'x]), W).
test(format_with_a_star_argument_is_denied, true(W == denied)) :-
    rejected(format(string(_), "~*c", [5, 0'x]), W).
test(catch_all_is_denied, true(W == denied)) :-
    rejected(catch(true, _, true), W).
test(catch_of_the_time_limit_is_denied, true(W == denied)) :-
    rejected(catch(true, time_limit_exceeded, true), W).
test(catch_of_an_error_is_safe) :-
    kb_safe_goal(catch(atom_length(1, _), error(type_error(_, _), _), true)).
test(shell_is_refused, true(W == refused)) :-
    rejected(shell(ls), W).
test(code_loading_is_denied, true(W == denied)) :-
    rejected(use_module(library(inclpr)), W).
test(proof_is_remembered, true(N1 == N0)) :-
    kb_safe_goal(episode(_)),
    predicate_property(query_sandbox:proven_safe(_), number_of_clauses(N0)),
    kb_safe_goal(episode(_)),
    predicate_property(query_sandbox:proven_safe(_), number_of_clauses(N1)).

test(reading_a_global_is_denied, true(W == denied)) :-
    rejected(nb_getval(kb_alarm, _), W).
test(backtrackable_global_is_denied, true(W == denied)) :-
    rejected(b_getval(kb_alarm, _), W).
test(enumerating_globals_is_denied, true(W == denied)) :-
    rejected(findall(K-V, nb_current(K, V), _), W).
test(abolish_all_tables_is_denied, true(W == denied)) :-
    rejected(abolish_all_tables, W).
test(abolish_table_subgoals_is_denied, true(W == denied)) :-
    rejected(abolish_table_subgoals(environments:env_surfaces(_, _, _)), W).
test(abolish_module_tables_is_denied, true(W == denied)) :-
    rejected(abolish_module_tables(environments), W).
test(abolish_private_and_shared_tables_are_denied, true(Ws == [denied, denied, denied, denied])) :-
    maplist(rejected, [abolish_private_tables, abolish_shared_tables,
                       abolish_nonincremental_tables, abolish_monotonic_tables], Ws).
test(inspecting_tables_is_denied, true(W == denied)) :-
    rejected(current_table(_, _), W).
test(untable_is_denied, true(W == denied)) :-
    rejected(untable(environments:env_surfaces/3), W).

:- end_tests(query_sandbox).
