:- begin_tests(kb_load_fact_parts).
:- use_module(kb).
:- use_module(fact_load).
:- use_module(library(process)).
:- use_module(library(time)).

%   fact_files(+Facts, -Pairs): each of Facts (a list) written to a .pl
%   file of its own and compiled to its .qlf (Source-Qlf) by another
%   swipl, as the engine's are (a file compiled and unloaded here would
%   come back with its clauses in another order).
fact_files(FactLists, Pairs) :-
    findall(F-Q, ( member(Facts, FactLists),
                   tmp_file(lp, B), atom_concat(B, '.pl', F),
                   setup_call_cleanup(open(F, write, O),
                                      forall(member(Fact, Facts), format(O, "~q.~n", [kb_facts:Fact])),
                                      close(O)),
                   file_name_extension(B, qlf, Q) ), Pairs),
    pairs_keys(Pairs, Fs),
    module_property(kb, file(Kb)),
    format(atom(Goal), "use_module(~q), maplist(qcompile, ~q)", [Kb, Fs]),
    process_create(path(swipl), ['-q', '-g', Goal, '-t', halt], [process(Pid)]),
    process_wait(Pid, exit(0)).

remove_fact_files(Pairs) :-
    forall(member(F-Q, Pairs), (unload_file(F), delete_file(F), delete_file(Q))).

no_load_left :-
    \+ kb_fact_load:index_task(_, _, _),
    \+ kb_fact_load:part_loaded(_, _).

%   200 triples, 40 subjects of 5 predicates each, every object its own:
%   SWI-Prolog indexes triple/3 on subject and predicate together and on
%   the object, the two triple/3 goals of fact_index/2; nothing is left
%   of the load's task list. The first test of triple/3: SWI-Prolog keeps
%   what it found of a predicate's arguments when it had three clauses.
test(indexes_built, [Ix == [multi([1, 2]), single(3)], cleanup(remove_fact_files(Pairs))]) :-
    findall(triple(S, P, O), ( between(1, 40, I), between(1, 5, J),
                               format(atom(S), "ix_s~d", [I]), format(atom(P), "ix_p~d", [J]),
                               format(atom(O), "ix_o~d_~d", [I, J]) ), Ts),
    length(Ts0, 100), append(Ts0, Ts1, Ts),
    fact_files([[stat_events(ix_a, 1)], Ts0, Ts1], Pairs),
    pairs_values(Pairs, [Rest, T0, T1]),
    kb_load_fact_parts([Rest], [T0, T1], true),
    predicate_property(kb_facts:triple(_, _, _), indexed(L)),
    pairs_keys(L, Ix0), msort(Ix0, Ix),
    assertion(no_load_left).

%   Two lists loaded at once, one in a thread of its own: each
%   predicate's clauses in its list's order.
test(parts_in_order, [Es, Xs] == [[lp_a-1, lp_b-2, lp_c-3], [3, 2, 1]]) :-
    fact_files([[stat_events(lp_a, 1)], [stat_events(lp_b, 2)], [stat_events(lp_c, 3)],
                [triple(lp_s, lp_p, 3)], [triple(lp_s, lp_p, 2)], [triple(lp_s, lp_p, 1)]], Pairs),
    pairs_values(Pairs, Qs),
    length(Rest, 3), append(Rest, Triples, Qs),
    kb_load_fact_parts(Rest, Triples, true),
    findall(N-X, (kb_facts:stat_events(N, X), sub_atom(N, 0, _, _, lp_)), Es),
    findall(X, kb_facts:triple(lp_s, lp_p, X), Xs),
    remove_fact_files(Pairs).

test(parts_error, error(existence_error(source_sink, '/nonexistent/lp.qlf'))) :-
    kb_load_fact_parts([], ['/nonexistent/lp.qlf'], false).

%   The triples' part fails while the other thread, its own tasks done,
%   waits for it: the failed part still counts as loaded, so the error
%   comes back instead of a wait without end (5 s is ample for no facts).
test(parts_error_indexing, [error(existence_error(source_sink, '/nonexistent/lp.qlf')), cleanup(assertion(no_load_left))]) :-
    call_with_time_limit(5, kb_load_fact_parts([], ['/nonexistent/lp.qlf'], true)).

%   The choice of a thread that has loaded its part, over a list of
%   tasks: the first task on a loaded part, a wait while the tasks left
%   are on the part still loading, done when none is left.
test(next_task, Steps == [wait, run(r1), wait, run(t1), run(r2), done]) :-
    Run = test_run,
    forall(member(P-G, [triples-t1, rest-r1, rest-r2]), assertz(kb_fact_load:index_task(Run, P, G))),
    take(Run, S1),                                        % nothing loaded
    assertz(kb_fact_load:part_loaded(Run, rest)),
    take(Run, S2), retract(kb_fact_load:index_task(Run, rest, r2)),
    take(Run, S3),                                        % only the triples' task left
    assertz(kb_fact_load:index_task(Run, rest, r2)),
    assertz(kb_fact_load:part_loaded(Run, triples)),
    take(Run, S4), take(Run, S5), take(Run, S6),
    Steps = [S1, S2, S3, S4, S5, S6],
    retractall(kb_fact_load:part_loaded(Run, _)).

take(Run, Next) :-
    kb_fact_load:next_task(Run, Next).

:- end_tests(kb_load_fact_parts).
