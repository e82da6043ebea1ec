/** <test> Tests of plan.pl (kb_plan/2,3) over tests/data/facts/mini.pl

Run with `swipl -g "load_test_files([]), run_tests" -t halt queries/plan.pl`.
The expected plan of the object-likely-location query is computed by hand
from the statistics in mini.pl (2 episodes, 8 events, 3 grasps, 5
touches, 2 bowls, objectActedOn 3 triples over 3 objects, inContact 10
triples over 5 subjects and 6 objects), following the cost model of
plan.pl; ties go to the goal written first.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../tests/data/facts/mini.pl'], Facts),
   atomic_list_concat([Dir, '/../tests/data/facts/mini_poses.pl'], Poses),
   load_files(user:Facts, [silent(true)]),
   load_files(user:Poses, [silent(true)]).

%   oll(?Vars, -Goal): the object-likely-location conjunction as the
%   literature writes it (FORMATS.md 1.5: bowl, episode, grasp event and
%   its interval, the object acted on, the touching situation that holds
%   the object at grasp start, the other party of it (the supporting
%   surface), and the poses of object and surface at grasp start).
oll(v(Object, Episode, Event, Start, End, Touch, TStart, TEnd, Surface, OPose, SPose),
    ( subclass_of(Object, bowl),
      episode(Episode),
      occurs(Episode, Event, Start, End),
      type(Event, 'GraspingSomething'),
      property(Event, objectActedOn, Object),
      occurs(Episode, Touch, TStart, TEnd),
      type(Touch, 'TouchingSituation'),
      property(Touch, inContact, Object),
      property(Touch, inContact, Surface),
      Surface \== Object,
      time_between(Start, TStart, TEnd),
      actor_pose(Episode, Object, Start, OPose),
      actor_pose(Episode, Surface, Start, SPose)
    )).

%   oll_planned(?Vars, -Goal): the order kb_plan/2 must produce on mini.pl.
oll_planned(v(Object, Episode, Event, Start, End, Touch, TStart, TEnd, Surface, OPose, SPose),
    ( episode(Episode),                         % 2
      subclass_of(Object, bowl),                % 3 (ties type/property at 3: first written)
      property(Event, objectActedOn, Object),   % 3/3 = 1
      occurs(Episode, Event, Start, End),       % 1 (Event bound)
      type(Event, 'GraspingSomething'),         % 1
      actor_pose(Episode, Object, Start, OPose),% 1 (ready now)
      property(Touch, inContact, Object),       % 10/6
      occurs(Episode, Touch, TStart, TEnd),     % 1
      time_between(Start, TStart, TEnd),        % filter 0.5
      type(Touch, 'TouchingSituation'),         % 1
      property(Touch, inContact, Surface),      % 10/5
      Surface \== Object,                       % filter 0.5
      actor_pose(Episode, Surface, Start, SPose)
    )).

conj_goals((A, B), Gs) :- !, conj_goals(A, GA), conj_goals(B, GB), append(GA, GB, Gs).
conj_goals(G, [G]).

%   filters_ready(+Goals): every filter goal has all its variables bound by
%   the goals before it.
filters_ready(Goals) :- filters_ready(Goals, []).
filters_ready([], _).
filters_ready([G|Gs], Before) :-
    (   is_filter(G)
    ->  term_variables(Before, BV),
        term_variables(G, GV),
        forall(member(V, GV), (member(W, BV), W == V))
    ;   true
    ),
    filters_ready(Gs, [G|Before]).

is_filter(time_between(_, _, _)).
is_filter(time_between(_, _)).
is_filter(_ \== _).
is_filter(_ == _).
is_filter(_ < _).
is_filter(_ > _).
is_filter(_ =< _).
is_filter(_ >= _).

:- begin_tests(kb_plan).
:- use_module(plan).
:- use_module(kb).

test(oll_reordered, true(Planned == Expected)) :-
    oll(V, G), oll_planned(V, Expected),
    kb_plan(G, Planned).
test(oll_same_goals, true(PS == GS)) :-
    oll(_, G), kb_plan(G, P),
    conj_goals(G, GL), conj_goals(P, PL),
    msort(GL, GS), msort(PL, PS).
test(oll_filters_ready) :-
    oll(_, G), kb_plan(G, P),
    conj_goals(P, PL),
    filters_ready(PL).
test(oll_same_solutions, true(Planned == Original)) :-
    oll(V, G), kb_plan(G, P),
    setof(V, kb:G, Original),
    setof(V, kb:P, Planned).
%   The answers of the query on mini.pl, by hand: Bowl_a1 grasped at 2.0 on
%   Table_a1 (TouchingSituation_a1, 0.0-2.5); Bowl_b1 grasped at 3.0 on
%   Table_b1 (TouchingSituation_b1, 1.0-3.0: inclusive end).
test(oll_answers, true(Rows == [ 'http://knowrob.org/kb/unreal_log.owl#Bowl_a1'-2.0-
                                  'http://knowrob.org/kb/unreal_log.owl#Table_a1'-
                                  [1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8]-
                                  [1.0, 0.4, 0.4, 0.0, 0.0, 0.0, 1.0],
                                 'http://knowrob.org/kb/unreal_log.owl#Bowl_b1'-3.0-
                                  'http://knowrob.org/kb/unreal_log.owl#Table_b1'-
                                  [2.1, -1.0, 0.9, 0.0, 0.0, 0.6, 0.8]-
                                  [2.0, -1.0, 0.45, 0.0, 0.0, 0.0, 1.0]
                               ])) :-
    oll(v(O, _, _, S, _, _, _, _, Sf, OP, SP), G), kb_plan(G, P),
    findall(O-S-Sf-OP-SP, kb:P, Rows0),
    sort(Rows0, Rows).
test(oll_fewer_inferences, true(PI < OI)) :-
    oll(V, G), kb_plan(G, P),
    statistics(inferences, I0), findall(V, kb:G, _),
    statistics(inferences, I1), findall(V, kb:P, _),
    statistics(inferences, I2),
    OI is I1 - I0, PI is I2 - I1.
test(cut_left_alone, true(P == G)) :-
    G = (occurs(E, Ev, _, _), !, episode(E), type(Ev, 'GraspingSomething')),
    kb_plan(G, P).
test(filter_before_bindings_stays, true(P == G)) :-
    G = (time_between(S, 0.0, 3.0), episode(E), occurs(E, _, S, _)),
    kb_plan(G, P).
test(filter_bound_later_is_barrier, true(P == G)) :-
    G = (episode(E), Ev \== x, occurs(E, Ev, _, _)),
    kb_plan(G, P).
test(filter_follows_its_generator, true(P == (episode(E), occurs(E, Ev, S, En), S > 1.0))) :-
    G = (occurs(E, Ev, S, En), S > 1.0, episode(E)),
    kb_plan(G, P).
test(filter_after_generator_solutions, true(A == B)) :-
    G = (occurs(E, Ev, S, _), S > 1.0, episode(E)),
    kb_plan(G, P),
    findall(Ev, kb:G, A0), msort(A0, A),
    findall(Ev, kb:P, B0), msort(B0, B).
test(unbound_reorders, true(P == (episode(E), occurs(E, Ev, S, En)))) :-
    kb_plan((occurs(E, Ev, S, En), episode(E)), P).
test(bound_vars_keep_order, true(P == G)) :-
    G = (occurs(E, Ev, _, _), episode(E)),
    kb_plan(G, [Ev], P).
test(non_memory_goal_is_barrier, true(P == G)) :-
    G = (occurs(E, _, _, _), writeln(x), episode(E)),
    kb_plan(G, P).
test(inside_findall, true(P == findall(Ev, (episode(E), occurs(E, Ev, S, En)), L))) :-
    kb_plan(findall(Ev, (occurs(E, Ev, S, En), episode(E)), L), P).
test(single_goal_unchanged, true(P == episode(E))) :-
    kb_plan(episode(E), P).
test(variable_goal_unchanged, true(P == G)) :-
    kb_plan(G, P).

:- end_tests(kb_plan).
