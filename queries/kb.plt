/** <test> Tests of kb.pl over the hand-made fixture tests/data/facts/mini.pl

Run with `swipl -g "load_test_files([]), run_tests" -t halt queries/kb.pl`
(tests/queries/test_plunit.py does so). The facts are those of
tests/data/facts/mini.pl (two episodes, mA and mB); the foreign pose
lookups user:kb_pose_at/4 and user:kb_pose_range/5 are stubbed by
tests/data/facts/mini_poses.pl, so the Prolog logic runs without Python.
Expected values are read off the fixture by hand.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../tests/data/facts/mini.pl'], Facts),
   atomic_list_concat([Dir, '/../tests/data/facts/mini_poses.pl'], Poses),
   load_files(user:Facts, [silent(true)]),
   load_files(user:Poses, [silent(true)]).

%   k(+Local, -IRI), l(+Local, -IRI): IRIs in knowrob.owl# and unreal_log.owl#;
%   ks/2, ls/2: sorted lists of them.
k(L, I) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', L, I).
l(L, I) :- atom_concat('http://knowrob.org/kb/unreal_log.owl#', L, I).
ks(Ls, Is) :- maplist(k, Ls, Is0), msort(Is0, Is).
ls(Ls, Is) :- maplist(l, Ls, Is0), msort(Is0, Is).

		 /*******************************
		 *           FIXTURE            *
		 *******************************/

:- begin_tests(kb_fixture).
:- use_module(kb).

%   The statistics of mini.pl agree with its facts (the planner relies on them).
test(stat_events, true(N == 8)) :-
    aggregate_all(sum(X), kb_facts:stat_events(_, X), N),
    aggregate_all(count, kb_facts:event(_, _, _, _), N).
test(stat_prop_counts_triples, true(N == 73)) :-
    aggregate_all(sum(X), kb_facts:stat_prop(_, _, X, _, _), N),
    aggregate_all(count, kb_facts:triple(_, _, _), N).
test(inst_matches_rdf_type, true(Is == Ts)) :-
    findall(I-C, kb_facts:inst(I, C), Is0), msort(Is0, Is),
    findall(I-C, kb_facts:triple(I, 'http://www.w3.org/1999/02/22-rdf-syntax-ns#type', C), Ts0),
    msort(Ts0, Ts).
test(sub_reflexive, fail) :-
    kb_facts:is_class(C), \+ kb_facts:sub(C, C).
test(sub_transitive, fail) :-
    kb_facts:sub(A, B), kb_facts:sub(B, C), \+ kb_facts:sub(A, C).

:- end_tests(kb_fixture).

		 /*******************************
		 *           EPISODES           *
		 *******************************/

:- begin_tests(kb_episodes).
:- use_module(kb).

test(episode_all,
     [ setup((ls(['UnrealExperiment_mA', 'UnrealExperiment_mB'], Es))),
       set(E == Es)]) :-
    episode(E).
test(episode_by_tag) :-
    episode(mA).
test(episode_by_tag_case_insensitive) :-
    episode('MB').
test(episode_by_iri) :-
    episode('http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_mB').
test(episode_unknown, fail) :-
    episode(no_such_episode).
test(episode_tag_all,
     [ setup((l('UnrealExperiment_mA', A), l('UnrealExperiment_mB', B))),
       set(E-T == [A-mA, B-mB])]) :-
    episode_tag(E, T).
test(episode_tag_of_tag, true(T == mB)) :-
    episode_tag(mb, T).

:- end_tests(kb_episodes).

		 /*******************************
		 *            EVENTS            *
		 *******************************/

:- begin_tests(kb_occurs).
:- use_module(kb).

test(events_of_episode,
     [ setup((ls(['GraspingSomething_a1', 'GraspingSomething_a2', 'TouchingSituation_a1',
                   'TouchingSituation_a2', 'TouchingSituation_a3'], Evs))),
       set(Ev == Evs)]) :-
    occurs(mA, Ev, _, _).
test(event_times_numeric, true(S-E == 2.0-5.0)) :-
    occurs(_, 'GraspingSomething_a1', S, E).
test(event_episode, true(Ep == A)) :-
    l('UnrealExperiment_mB', A),
    occurs(Ep, log:'GraspingSomething_b1', _, _).
test(event_without_end_is_inf, true(E =:= inf)) :-
    occurs(mB, 'TouchingSituation_b2', _, E).
test(all_events_count, true(N == 8)) :-
    aggregate_all(count, occurs(_, _, _, _), N).
test(event_of_other_episode, fail) :-
    occurs(mB, 'GraspingSomething_a1', _, _).

:- end_tests(kb_occurs).

		 /*******************************
		 *        CLASSES & TYPES       *
		 *******************************/

:- begin_tests(kb_types).
:- use_module(kb).

test(type_of_individual,
     [ setup((ks(['Bowl', 'Container', 'PhysicalObject'], Cs))),
       set(C == Cs)]) :-
    type('Bowl_a1', C).
test(instances_of_superclass,
     [ setup((ls(['Bowl_a1', 'Bowl_b1', 'Cup_a1'], Is))),
       set(I == Is)]) :-
    type(I, 'Container').
test(instances_two_levels_up,
     [ setup((ls(['Bowl_a1', 'Bowl_b1', 'Counter_a1', 'Cup_a1', 'Table_a1', 'Table_b1'], Is))),
       set(I == Is)]) :-
    type(I, 'PhysicalObject').
test(type_alias_namespace,
     [ setup((ls(['Bowl_a1', 'Bowl_b1'], Is))),
       set(I == Is)]) :-
    type(I, knowrob_sim:'Bowl').
test(type_check_superclass) :-
    type('Bowl_a1', physicalobject).
test(type_check_wrong_class, fail) :-
    type('Bowl_a1', 'Surface').
test(type_pairs_unique, true(N == NS)) :-
    findall(I-C, type(I, C), Ps), length(Ps, N),
    sort(Ps, S), length(S, NS).
test(subclass_reflexive, nondet) :-
    subclass_of('Bowl', 'Bowl').
test(subclass_transitive) :-
    subclass_of('Bowl', 'PhysicalObject').
test(subclass_not_upwards, fail) :-
    subclass_of('Container', 'Bowl').
test(subclass_superclasses,
     [ setup((ks(['Bowl', 'Container', 'PhysicalObject'], Cs))),
       set(C == Cs)]) :-
    subclass_of(bowl, C).
test(subclass_individual_first, nondet) :-
    subclass_of('Bowl_a1', 'Container').
test(subclass_individual_wrong, fail) :-
    subclass_of('Table_b1', 'Container').
test(subclass_individual_classes,
     [ setup((ks(['Bowl', 'Container', 'PhysicalObject'], Cs))),
       set(C == Cs)]) :-
    subclass_of('Bowl_b1', C).
test(subclass_unbound_x,
     [ setup((ks(['Bowl', 'Container', 'Cup'], Xs1), ls(['Bowl_a1', 'Bowl_b1', 'Cup_a1'], Xs2), append(Xs1, Xs2, Xs0), msort(Xs0, Xs))),
       set(X == Xs)]) :-
    subclass_of(X, 'Container').

:- end_tests(kb_types).

		 /*******************************
		 *          PROPERTIES          *
		 *******************************/

:- begin_tests(kb_properties).
:- use_module(kb).

test(object_acted_on, true(O == B)) :-
    l('Bowl_a1', B),
    property('GraspingSomething_a1', objectActedOn, O).
test(super_property_subjects,
     [ setup((ls(['GraspingSomething_a1', 'TouchingSituation_a1', 'TouchingSituation_a3'], Ss))),
       set(S == Ss)]) :-
    property(S, eventParticipant, 'Bowl_a1').
test(super_property_objects,
     [ setup((ls(['Bowl_a1', 'Table_a1'], Os))),
       set(O == Os)]) :-
    property('TouchingSituation_a1', knowrob:eventParticipant, O).
test(alias_property,
     [ setup((ls(['TouchingSituation_b1', 'TouchingSituation_b2'], Ss))),
       set(S == Ss)]) :-
    property(S, knowrob_u:inContact, 'Table_b1').
test(alias_property_iri,
     [ setup((ls(['TouchingSituation_b1', 'TouchingSituation_b2'], Ss))),
       set(S == Ss)]) :-
    property(S, 'http://knowrob.org/kb/knowrob_sim.owl#inContact', 'Table_b1').
test(sub_property_not_super, fail) :-
    property('GraspingSomething_a1', inContact, _).
test(numeric_literal, true(D == 0.15)) :-
    property('Bowl_a1', depthOfObject, D).
test(string_literal, true(X == "mA")) :-
    property('UnrealExperiment_mA', experiment, X).
test(string_literal_bound) :-
    property(S, experiment, "mB"),
    l('UnrealExperiment_mB', S).
test(unbound_property_all_triples, true(N == 73)) :-
    aggregate_all(count, property(_, _, _), N).
test(dimensions, true(D == [0.15, 0.12, 0.07])) :-
    object_dimensions('Bowl_a1', D).
test(dimensions_missing, fail) :-
    object_dimensions('Cup_a1', _).
test(dimensions_all,
     [ setup((l('Bowl_a1', B))),
       all(O == [B])]) :-
    object_dimensions(O, _).

:- end_tests(kb_properties).

		 /*******************************
		 *             NAMES            *
		 *******************************/

:- begin_tests(kb_names).
:- use_module(kb).

test(bare_case_insensitive, true(I == B)) :-
    k('Bowl', B),
    kb_resolve('BOWL', I).
test(bare_individual, true(I == B)) :-
    l('Bowl_a1', B),
    kb_resolve(bowl_A1, I).
test(prefix_term, true(I == B)) :-
    k('Bowl', B),
    kb_resolve(knowrob:'Bowl', I).
test(prefix_atom, true(I == P)) :-
    k(inContact, P),
    kb_resolve('knowrob_sim:inContact', I).
test(prefix_alias_u, true(I == P)) :-
    k(inContact, P),
    kb_resolve(knowrob_u:inContact, I).
test(full_iri_alias, true(I == P)) :-
    k(inContact, P),
    kb_resolve('http://knowrob.org/kb/knowrob_sim.owl#inContact', I).
test(full_iri_canonical, true(I == P)) :-
    k(inContact, P),
    kb_resolve(P, I).
test(timepoint_spelling, true(I == T)) :-
    k('TimePoint', T),
    kb_resolve(knowrob_u:'Timepoint', I).
test(ambiguous_name,
     error(kb_error(ambiguous_name(countertop, [A, B])))) :-
    k('CounterTop', A), k('Countertop', B),
    kb_resolve(countertop, _).
test(ambiguous_name_in_goal, error(kb_error(ambiguous_name('CounterTop', _)))) :-
    type(_, 'CounterTop').
test(prefixed_disambiguates,
     [ setup((l('Counter_a1', C))),
       all(I == [C])]) :-
    type(I, knowrob:'CounterTop').
test(unknown_name_is_itself, true(I == nothing_like_this)) :-
    kb_resolve(nothing_like_this, I).
test(unknown_prefix, error(existence_error(prefix, nope))) :-
    kb_resolve(nope:thing, _).
test(non_atom_unchanged, true(I == 3)) :-
    kb_resolve(3, I).
test(documented_predicates, true(Missing == [])) :-
    module_property(kb, exports(Ex)),
    findall(PI, (member(PI, Ex), PI \== kb_predicate/3, \+ kb_predicate(PI, _, _)), Missing).

:- end_tests(kb_names).

		 /*******************************
		 *             TIME             *
		 *******************************/

:- begin_tests(kb_time).
:- use_module(kb).

test(value_number, true(S == 2.5)) :-
    time_value(2.5, S).
test(value_timepoint_name, true(S == 2.5)) :-
    time_value('timepoint_2.5', S).
test(value_timepoint_prefixed, true(S == 9.0)) :-
    time_value(log:'timepoint_9.0', S).
test(value_unknown_timepoint_iri, true(S == 7.25)) :-
    time_value('http://knowrob.org/kb/unreal_log.owl#timepoint_7.25', S).
test(value_numeric_string, true(S == 3.5)) :-
    time_value("3.5", S).
test(value_not_a_time, fail) :-
    time_value(bowl, _).
test(value_unbound, error(instantiation_error)) :-
    time_value(_, _).
test(between_lower_end) :-
    time_between(2.0, 2.0, 5.0).
test(between_upper_end) :-
    time_between(5.0, 2.0, 5.0).
test(between_integers) :-
    time_between(3, 2.0, 5).
test(between_above, fail) :-
    time_between(5.000001, 2.0, 5.0).
test(between_below, fail) :-
    time_between(1.999999, 2.0, 5.0).
test(between_timepoints) :-
    time_between('timepoint_5.0', 'timepoint_2.0', 'timepoint_5.0').
test(between_open_end_float) :-
    occurs(mB, 'TouchingSituation_b2', S, E),
    time_between(1000.0, S, E).
test(between_interval) :-
    time_between(5.0, [2.0, 5.0]).
test(between_interval_outside, fail) :-
    time_between(5.5, [2.0, 5.0]).
test(between_open_interval) :-
    time_between(4.0, ['timepoint_4.0']).
test(between_open_interval_before, fail) :-
    time_between(3.99, [4.0]).
test(between_bad_interval, error(type_error(interval, foo))) :-
    time_between(1.0, foo).
test(between_bad_time, error(type_error(time, bowl))) :-
    time_between(bowl, 0.0, 1.0).
%   The atom inf (what a user types) is an open end, like the float 1.0Inf.
test(between_inf_atom) :-
    time_between(5.0, 0.0, inf).
test(between_inf_atom_lower, fail) :-
    time_between(-1.0, 0.0, inf).

:- end_tests(kb_time).

		 /*******************************
		 *             POSES            *
		 *******************************/

:- begin_tests(kb_poses).
:- use_module(kb).

test(pose_at_sample_time, true(P == [1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8])) :-
    actor_pose(mA, 'Bowl_a1', 2.0, P).
test(pose_latest_before, true(P == [1.1, 0.5, 0.8, 0.0, 0.0, 0.0, 1.0])) :-
    actor_pose(mA, 'Bowl_a1', 1.999, P).
test(pose_at_timepoint, true(P == [1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8])) :-
    actor_pose(mA, 'Bowl_a1', 'timepoint_2.5', P).
test(pose_after_last, true(P == [1.5, 0.7, 1.0, 0.0, 0.0, 0.6, 0.8])) :-
    actor_pose(mA, 'Bowl_a1', 100.0, P).
test(pose_by_iris, true(P == [2.0, -1.0, 0.45, 0.0, 0.0, 0.0, 1.0])) :-
    l('UnrealExperiment_mB', E), l('Table_b1', A),
    actor_pose(E, A, 3.0, P).
test(pose_before_first_sample, fail) :-
    actor_pose(mB, 'Bowl_b1', 0.5, _).
test(pose_actor_without_track, fail) :-
    actor_pose(mA, 'Cup_a1', 5.0, _).
test(pose_actor_of_other_episode, fail) :-
    actor_pose(mB, 'Bowl_a1', 5.0, _).
test(pose_unknown_episode, error(existence_error(episode, nope))) :-
    actor_pose(nope, 'Bowl_a1', 1.0, _).
test(pose_unbound_episode, error(instantiation_error)) :-
    actor_pose(_, 'Bowl_a1', 1.0, _).
test(pose_unbound_actor, error(instantiation_error)) :-
    actor_pose(mA, _, 1.0, _).
test(pose_bad_time, error(type_error(time, bowl))) :-
    actor_pose(mA, 'Bowl_a1', bowl, _).
test(bone_pose, true(P == [0.95, 0.3, 1.1, 0.5, 0.5, 0.5, 0.5])) :-
    bone_pose(mA, 'Hand_a1', palm, 1.0, P).
test(bone_pose_before_first, fail) :-
    bone_pose(mA, 'Hand_a1', palm, 0.1, _).
test(bone_pose_unknown_bone, fail) :-
    bone_pose(mA, 'Hand_a1', thumb_01_r, 1.0, _).
test(trajectory_inclusive,
     true(T == [1.5-[1.1, 0.5, 0.8, 0.0, 0.0, 0.0, 1.0],
                2.0-[1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8],
                3.5-[1.5, 0.7, 1.0, 0.0, 0.0, 0.6, 0.8]])) :-
    actor_trajectory(mA, 'Bowl_a1', 1.5, 3.5, T).
test(trajectory_timepoints, true(Ts == [0.0, 1.5, 2.0])) :-
    actor_trajectory(mA, 'Bowl_a1', 'timepoint_0.0', 'timepoint_2.0', T),
    pairs_keys(T, Ts).
test(trajectory_empty_window, true(T == [])) :-
    actor_trajectory(mA, 'Bowl_a1', 4.0, 5.0, T).
test(trajectory_no_track, true(T == [])) :-
    actor_trajectory(mA, 'Cup_a1', 0.0, 9.0, T).
test(trajectory_unknown_episode, error(existence_error(episode, nope))) :-
    actor_trajectory(nope, 'Bowl_a1', 0.0, 9.0, _).

:- end_tests(kb_poses).

