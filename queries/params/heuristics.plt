/** <test> Tests of heuristics.pl over tests/data/facts/kitchen.pl */

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(heuristics).
:- use_module(heuristics).
:- use_module(footprints, [base_pose_free/3]).
:- use_module(library(aggregate)).

rk('http://knowrob.org/kb/u_map.owl#SemanticMap_rk').
bowl('http://knowrob.org/kb/knowrob.owl#Bowl').

%   The bowl's four grasps in a seeded random order, 1/4 each.
test(grasps_permuted, true((Sorted == [front, 'left-side', 'right-side', top], Ss == [0.25, 0.25, 0.25, 0.25]))) :-
    bowl(T), rk(Map),
    heuristic_answer(grasp, T, Map, pr2, [], Cs),
    findall(G, member(candidate(G, _, heuristic), Cs), Gs), msort(Gs, Sorted),
    findall(S, member(candidate(_, S, _), Cs), Ss).
test(same_seed_same_answer, true(A == B)) :-
    bowl(T), rk(Map),
    heuristic_answer(grasp, T, Map, pr2, [seed(3)], A),
    heuristic_answer(grasp, T, Map, pr2, [seed(3)], B).
test(arms, true(As == [left, right])) :-
    bowl(T), rk(Map),
    heuristic_answer(arm, T, Map, pr2, [], Cs),
    findall(A, member(candidate(A, 0.5, heuristic), Cs), As0), msort(As0, As).
%   Samples on a supporting surface's top: the bowl's centre is half its
%   height (0.035 m) above the counter (0.9) or the table (0.75).
test(likely_locations_on_tops, [nondet, true(Zs == [ok])]) :-
    bowl(T), rk(Map),
    heuristic_answer(object_likely_location, T, Map, pr2, [samples(5)], Cs),
    length(Cs, 5),
    findall(Ok, ( member(candidate([_, _, Z|_], 0.2, heuristic), Cs),
                  ( ( abs(Z - 0.935) < 1.0e-9 ; abs(Z - 0.785) < 1.0e-9 ) -> Ok = ok ; Ok = Z ) ), Oks),
    sort(Oks, Zs).
%   Bases on the PR2's reach ring (0.45 .. 0.85 m) around the given
%   object pose, collision-free.
test(bases_on_the_ring, true(Bad == [])) :-
    bowl(T), rk(Map),
    heuristic_answer(base_location_for_perceiving, T, Map, pr2,
                     [object_pose([0.65, 1.3, 0.935, 0.0, 0.0, 0.0, 1.0]), samples(4)], Cs),
    Cs \== [],
    findall(B, ( member(candidate(B, _, heuristic), Cs), B = [X, Y|_],
                 D is sqrt((X - 0.65)**2 + (Y - 1.3)**2),
                 \+ ( D >= 0.45, D =< 0.85, base_pose_free(Map, footprint(0.66, 0.66), B) ) ), Bad).

%   Fitted (the default) bases for grasping are in the PR2's window
%   (0.64 .. 0.70 m) from the object, or up to sqrt(0.70^2 + 0.2^2) =
%   0.728 m when shifted 0.2 m aside off furniture, and free; unfitted
%   ones lie anywhere on the ring, some outside the window.
test(fitted_bases_in_the_window, true(Bad == [])) :-
    bowl(T), rk(Map),
    heuristic_answer(base_location_for_grasping, T, Map, pr2,
                     [object_pose([0.65, 1.3, 0.935, 0.0, 0.0, 0.0, 1.0]), samples(8)], Cs),
    length(Cs, 8),
    findall(B, ( member(candidate(B, _, heuristic), Cs), B = [X, Y|_],
                 D is sqrt((X - 0.65)**2 + (Y - 1.3)**2),
                 \+ ( D >= 0.64 - 1.0e-9, D =< 0.728, base_pose_free(Map, footprint(0.66, 0.66), B) ) ), Bad).
test(unfitted_bases_leave_the_window, true(Out > 0)) :-
    bowl(T), rk(Map),
    heuristic_answer(base_location_for_grasping, T, Map, pr2,
                     [fit(none), object_pose([0.65, 1.3, 0.935, 0.0, 0.0, 0.0, 1.0]), samples(8)], Cs),
    aggregate_all(count, ( member(candidate([X, Y|_], _, _), Cs),
                           D is sqrt((X - 0.65)**2 + (Y - 1.3)**2), ( D < 0.64 ; D > 0.728 ) ), Out).
%   Fitted placements are at most 0.34 m in from a side the PR2 stands
%   at (robot_fit.plt: -x, edge x 2.6, or +y, edge y 1.6); unfitted ones
%   are 0.10 m in from the edges (x 2.7 .. 3.3, y 0.5 .. 1.5).
test(fitted_placements_within_reach, [nondet, true(Bad == [])]) :-
    bowl(T), rk(Map),
    heuristic_answer(object_placement_location, T, Map, pr2, [samples(10)], Cs),
    length(Cs, 10),
    findall(X-Y, ( member(candidate([X, Y|_], _, _), Cs),
                   \+ ( X =< 2.94 + 1.0e-9 ; Y >= 1.26 - 1.0e-9 ) ), Bad).
test(unfitted_placements_on_the_whole_top, [nondet, true(Bad == [])]) :-
    bowl(T), rk(Map),
    heuristic_answer(object_placement_location, T, Map, pr2, [fit(none), samples(10)], Cs),
    findall(X-Y, ( member(candidate([X, Y|_], _, _), Cs),
                   \+ ( X >= 2.7 - 1.0e-9, X =< 3.3 + 1.0e-9, Y >= 0.5 - 1.0e-9, Y =< 1.5 + 1.0e-9 ) ), Bad).

:- end_tests(heuristics).
