/** <test> Tests of heuristics.pl over tests/data/facts/kitchen.pl */

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(heuristics).
:- use_module(heuristics).
:- use_module(footprints, [base_pose_free/3]).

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

:- end_tests(heuristics).
