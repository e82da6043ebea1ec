/** <test> Tests of demonstrations.pl over tests/data/facts/kitchen.pl

The one demonstration: the bowl grasped from 2.0 to 4.0 s by the right
hand, from the VR counter (a contact that ended 0.05 s before the grasp)
onto the VR dining table (in contact at 4.0 + 1 s).
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(demonstrations).
:- use_module(demonstrations).

v(L, I) :- atom_concat('http://knowrob.org/kb/unreal_log.owl#', L, I).
k(L, I) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', L, I).

the_demo(demo(Ep, b_1, Bowl, Hand, 2.0, 4.0, Counter, Table)) :-
    v('UnrealExperiment_b_1', Ep), v('Bowl_v', Bowl), v('RightHand_v', Hand),
    v('Counter_v', Counter), v('Table_v', Table).

test(the_bowl_demonstration, true(Ds == [D])) :-
    the_demo(D), findall(X, vr_demonstration(bowl, [], X), Ds).
test(in_the_batch, true(D == D0)) :-
    the_demo(D0), vr_demonstration(bowl, [batch(b)], D).
test(other_batch, fail) :-
    vr_demonstration(bowl, [batch(c)], _).
%   The contact with the counter ended 0.05 s before the grasp: no
%   lookback, no source surface, no demonstration.
test(no_lookback, fail) :-
    vr_demonstration(bowl, [lookback(0.0)], _).
test(negative_lookback, [error(domain_error(non_negative, -1))]) :-
    vr_demonstration(bowl, [lookback(-1)], _).
test(other_destination, fail) :-
    vr_demonstration(bowl, [destination('CounterTop')], _).
test(never_grasped, fail) :-
    vr_demonstration(cup, [], _).
test(unknown_type, [error(existence_error(class, teapot))]) :-
    vr_demonstration(teapot, [], _).
test(default_lookback, true(L == 0.1)) :-
    default_lookback(L).
test(head, true(H == Head)) :-
    v('UnrealExperiment_b_1', Ep), v('Head_v', Head), head_actor(Ep, H).
test(contact_at_release, true(S == Table)) :-
    v('UnrealExperiment_b_1', Ep), v('Bowl_v', Bowl), v('Table_v', Table),
    k('HorizontalSupportingSurface', HSS),
    contact_surface(Ep, Bowl, HSS, 5.0, 0.0, 0.0, S).
%   The counter is not tracked: its pose comes from the episode's map.
test(untracked_surface_pose, true(P == [1.0, 0.0, 0.45, 0.0, 0.0, 0.0, 1.0])) :-
    v('UnrealExperiment_b_1', Ep), v('Counter_v', Counter),
    surface_pose(Ep, Counter, 2.0, P).

:- end_tests(demonstrations).
