/** <test> Tests of robcog.pl over the hand-made fixture tests/data/facts/mini.pl

The knowrob_robcog API over mini.pl's two episodes (mA, mB) and the pose
samples of tests/data/facts/mini_poses.pl (which also stubs the foreign
pose lookups). Expected values are read off the fixture by hand.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../tests/data/facts/mini.pl'], Facts),
   atomic_list_concat([Dir, '/../tests/data/facts/mini_poses.pl'], Poses),
   load_files(user:Facts, [silent(true)]),
   load_files(user:Poses, [silent(true)]).

k(L, I) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', L, I).
l(L, I) :- atom_concat('http://knowrob.org/kb/unreal_log.owl#', L, I).

:- begin_tests(robcog_symbolic).
:- use_module(robcog).

test(ep_inst, set(E == ['UnrealExperiment_mA', 'UnrealExperiment_mB'])) :-
    ep_inst(I), l(E, I).
test(ep_tag, set(T == [mA, mB])) :-
    ep_tag(_, T).
test(ep_tag_bound, true(L == 'UnrealExperiment_mB')) :-
    ep_tag(I, mB), l(L, I).
test(u_occurs_2, true(N == 5)) :-
    l('UnrealExperiment_mA', Ep),
    aggregate_all(count, u_occurs(Ep, _), N).
%   Start and End are the timepoint IRIs of the startTime/endTime triples.
test(u_occurs_4_iris, [nondet, true(S-E == S0-E0)]) :-
    l('UnrealExperiment_mA', Ep), l('GraspingSomething_a1', Ev),
    l('timepoint_2.0', S0), l('timepoint_5.0', E0),
    u_occurs(Ep, Ev, S, E).
%   TouchingSituation_b2 has no end time: left out.
test(u_occurs_4_needs_end, set(L == ['GraspingSomething_b1', 'TouchingSituation_b1'])) :-
    l('UnrealExperiment_mB', Ep),
    u_occurs(Ep, Ev, _, _), l(L, Ev).
test(u_occurs_5_direct_type, set(L == ['GraspingSomething_a1', 'GraspingSomething_a2'])) :-
    l('UnrealExperiment_mA', Ep),
    u_occurs(Ep, Ev, knowrob:'GraspingSomething', _, _), l(L, Ev).
%   No reasoning: Event is a superclass of every event type.
test(u_occurs_5_no_superclass, fail) :-
    u_occurs(_, _, knowrob:'Event', _, _).
test(u_occurs_5_type_out, set(T == ['GraspingSomething', 'TouchingSituation'])) :-
    l('UnrealExperiment_mA', Ep),
    u_occurs(Ep, _, T0, _, _), k(T, T0).
test(event_type, all(T == ['GraspingSomething'])) :-
    l('GraspingSomething_a1', Ev),
    event_type(Ev, T0), k(T, T0).
test(obj_type, set(L == ['Bowl_a1', 'Bowl_b1'])) :-
    obj_type(O, knowrob:'Bowl'), l(L, O).
test(obj_type_no_superclass, fail) :-
    obj_type(_, knowrob:'Container').
test(acted_on, all(T == ['Cup'])) :-
    acted_on('GraspingSomething_a2', T0), k(T, T0).
test(u_acted_on, all(N == ['Bowl_a1'])) :-
    l('GraspingSomething_a1', Ev),
    u_acted_on(Ev, N).
test(performed_by_absent, fail) :-
    performed_by('GraspingSomething_a1', _).
test(in_contact, set(T1-T2 == ['Bowl'-'Table', 'Table'-'Bowl'])) :-
    in_contact('TouchingSituation_a1', A, B), k(T1, A), k(T2, B).
test(in_contact_bound, nondet) :-
    in_contact('TouchingSituation_a3', knowrob:'Bowl', knowrob:'CounterTop').

:- end_tests(robcog_symbolic).

:- begin_tests(robcog_poses).
:- use_module(robcog).

%   Bowl_a1 samples (mini_poses.pl): 0.0, 1.5, 2.0, 3.5.
test(actor_pose_number, true(P == [1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8])) :-
    actor_pose(mA, 'Bowl_a1', 2.0, P).
test(actor_pose_iri, true(P == [1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8])) :-
    l('UnrealExperiment_mA', Ep), l('timepoint_2.0', T),
    actor_pose(Ep, 'Bowl_a1', T, P).
%   A timepoint is rounded to milliseconds: 1.9996 reads as 2.0 ...
test(actor_pose_iri_rounded, true(P == [1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8])) :-
    actor_pose(mA, 'Bowl_a1', 'timepoint_1.9996', P).
%   ... a number is not: the latest sample at or before 1.9996 is at 1.5.
test(actor_pose_number_exact, true(P == [1.1, 0.5, 0.8, 0.0, 0.0, 0.0, 1.0])) :-
    actor_pose(mA, 'Bowl_a1', 1.9996, P).
%   Hand_a1's first sample is at 0.5.
test(actor_pose_before_first, true(P == [])) :-
    actor_pose(mA, 'Hand_a1', 0.2, P).
test(actor_pose_unknown_actor, true(P == [])) :-
    actor_pose(mA, 'Nobody_x', 1.0, P).
test(actor_pose_unknown_episode, error(existence_error(episode, nowhere))) :-
    actor_pose(nowhere, 'Bowl_a1', 1.0, _).
test(actor_pose_bad_time, error(type_error(time, 'no time'))) :-
    actor_pose(mA, 'Bowl_a1', 'no time', _).
%   Decimation counts from time 0: the sample at 0.0 is not more than 0 after it.
test(actor_traj_all, true(T == [[1.1, 0.5, 0.8, 0.0, 0.0, 0.0, 1.0],
                                [1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8],
                                [1.5, 0.7, 1.0, 0.0, 0.0, 0.6, 0.8]])) :-
    actor_traj(mA, 'Bowl_a1', 0.0, 4.0, 0.0, T).
%   DT 1.0: 1.5 (> 0 + 1), not 2.0 (only 0.5 after 1.5), 3.5 (2.0 after 1.5).
test(actor_traj_decimated, true(T == [[1.1, 0.5, 0.8, 0.0, 0.0, 0.0, 1.0],
                                      [1.5, 0.7, 1.0, 0.0, 0.0, 0.6, 0.8]])) :-
    actor_traj(mA, 'Bowl_a1', 0.0, 4.0, 1.0, T).
test(actor_traj_iri_window, true(T == [[1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8]])) :-
    actor_traj(mA, 'Bowl_a1', 'timepoint_2.0', 'timepoint_3.0', 0.1, T).
%   No sample in [3.6, 3.9]: the latest before 3.6 (at 3.5).
test(actor_traj_empty_window, true(T == [[1.5, 0.7, 1.0, 0.0, 0.0, 0.6, 0.8]])) :-
    actor_traj(mA, 'Bowl_a1', 3.6, 3.9, 0.1, T).
test(actor_traj_before_first, true(T == [[]])) :-
    actor_traj(mA, 'Hand_a1', 0.0, 0.2, 0.1, T).
%   Kept samples 1.5, 2.0, 3.5: steps (0.1, 0.1, 0.05) and (0.3, 0.1, 0.15),
%   lengths 0.15 and 0.35.
test(traveled_distance, true(abs(D - 0.5) < 1.0e-9)) :-
    actor_traveled_distance(mA, 'Bowl_a1', 0.0, 4.0, 0.0, D).
test(traveled_distance_xy, true(abs(D - (sqrt(0.02) + sqrt(0.1))) < 1.0e-9)) :-
    actor_traveled_distance_xy(mA, 'Bowl_a1', 0.0, 4.0, 0.0, D).
test(traveled_distance_none, true(D == 0.0)) :-
    actor_traveled_distance(mA, 'Bowl_a1', 3.6, 3.9, 0.0, D).
test(bone_pose, true(P == [0.95, 0.3, 1.1, 0.5, 0.5, 0.5, 0.5])) :-
    bone_pose(mA, 'Hand_a1', palm, 1.0, P).
test(bone_pose_before_first, true(P == [])) :-
    bone_pose(mA, 'Hand_a1', palm, 0.1, P).
test(bone_traj, true(T == [[0.95, 0.3, 1.1, 0.5, 0.5, 0.5, 0.5]])) :-
    bone_traj(mA, 'Hand_a1', palm, 0.0, 9.0, 0.1, T).
test(bones_names, true(B == [palm])) :-
    bones_names(mA, 'Hand_a1', B).
test(bones_names_none, true(B == [])) :-
    bones_names(mA, 'Bowl_a1', B).

:- end_tests(robcog_poses).
