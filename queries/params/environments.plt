/** <test> Tests of environments.pl over tests/data/facts/kitchen.pl */

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(environments).
:- use_module(environments).

k(L, I) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', L, I).
m(L, I) :- atom_concat('http://knowrob.org/kb/u_map.owl#', L, I).
ep('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_b_1').

test(two_environments, true(Es == [Rk, V])) :-
    m('SemanticMap_rk', Rk), m('SemanticMap_v', V),
    findall(E, environment(E), Es0), msort(Es0, Es).
test(environment_by_iri, nondet) :-
    m('SemanticMap_rk', Rk), environment(Rk).
test(env_map_of_tag, true(M == Rk)) :-
    m('SemanticMap_rk', Rk), env_map(rk, M).
test(env_map_of_vr_episode, true(M == V)) :-
    m('SemanticMap_v', V), ep(Ep), env_map(Ep, M).
test(env_map_unknown, [error(existence_error(environment, nowhere))]) :-
    env_map(nowhere, _).
test(environment_object_class, [nondet, true(C == Counter)]) :-
    k('CounterTop', Counter), m('Counter_rk', O),
    environment_object(rk, O, C, _).
test(surfaces_of_the_kitchen, true(Ss == [C, T])) :-
    m('Counter_rk', C), m('Table_rk', T), m('SemanticMap_rk', Map),
    k('HorizontalSupportingSurface', HSS),
    findall(S, env_surface(Map, HSS, S, _, _), Ss0), msort(Ss0, Ss).
test(dining_table_surface, true(P-D == [3.0, 1.0, 0.375, 0.0, 0.0, 0.0, 1.0]-[0.8, 1.2, 0.75])) :-
    m('SemanticMap_rk', Map), k('DiningTable', DT),
    env_surface(Map, DT, _, P, D).
test(room, true(R == r(0.0, 0.0, 4.0, 2.5))) :-
    m('SemanticMap_rk', Map), room(Map, X0, Y0, X1, Y1), R = r(X0, Y0, X1, Y1).
test(obstacles_without_the_floor, true(Os == [C, T])) :-
    m('Counter_rk', C), m('Table_rk', T), m('SemanticMap_rk', Map),
    findall(O, obstacle(Map, O, _, _), Os0), msort(Os0, Os).
%   The re-anchored bowl stands on the counter's top (0.9 m).
test(surface_below_the_bowl, true(P == [0.5, 1.0, 0.45, 0.0, 0.0, 0.0, 1.0])) :-
    m('SemanticMap_rk', Map), k('HorizontalSupportingSurface', HSS),
    surface_below(Map, [0.65, 1.3, 0.935], HSS, P, _).
test(nothing_below, [error(existence_error(supporting_surface, [2.0, 2.0, 0.9]))]) :-
    m('SemanticMap_rk', Map), k('HorizontalSupportingSurface', HSS),
    surface_below(Map, [2.0, 2.0, 0.9], HSS, _, _).

:- end_tests(environments).
