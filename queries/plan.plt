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
%   Score = branching × the cheapest branching it enables next (look-ahead);
%   ties go to the goal written first. Names come back resolved.
oll_planned(v(Object, Episode, Event, Start, End, Touch, TStart, TEnd, Surface, OPose, SPose),
    ( subclass_of(Object, KR:'Bowl'),                % 2 bowls + 1 = 3, next property 3/3 = 1: 3
                                                     % (type(Event, Grasping) 3 × 1 ties; written later)
      property(Event, KR:objectActedOn, Object),     % 3/3 objects = 1, next occurs 1: 1
      occurs(Episode, Event, Start, End),            % 1 (Event bound)
      episode(Episode),                              % 1 (ties type, written first)
      type(Event, KR:'GraspingSomething'),           % 1
      property(Touch, KR:inContact, Object),         % 10/6 objects ≈ 1.67 < occurs(+Ep) 8/2 = 4
      occurs(Episode, Touch, TStart, TEnd),          % 1
      type(Touch, KR:'TouchingSituation'),           % 1 × filter 0.5 ties the filter's 0.5 × 1
      time_between(Start, TStart, TEnd),             % 0.5
      property(Touch, KR:inContact, Surface),        % 10/5 subjects = 2
      Surface \== Object,                            % 0.5
      actor_pose(Episode, Object, Start, OPose),     % 1 (ready since Start bound, written first)
      actor_pose(Episode, Surface, Start, SPose)
    )) :-
    KR = 'http://knowrob.org/kb/knowrob.owl#'.

%   expand_prefixed(+Goal, -Expanded): NS:Local atoms written with a full
%   namespace (as in oll_planned/2) joined into one IRI atom.
expand_prefixed(V, V) :- var(V), !.
expand_prefixed(NS:L, IRI) :- atom(NS), atom(L), sub_atom(NS, 0, _, _, 'http'), !, atom_concat(NS, L, IRI).
expand_prefixed(T, E) :- compound(T), !, T =.. [F|As], maplist(expand_prefixed, As, Es), E =.. [F|Es].
expand_prefixed(T, T).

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
    oll(V, G), oll_planned(V, Expected0),
    expand_prefixed(Expected0, Expected),
    kb_plan(G, Planned).
test(oll_same_goals, true(PS == GS)) :-
    oll(V, G), oll_planned(V, E0), expand_prefixed(E0, E), kb_plan(G, P),
    conj_goals(E, GL), conj_goals(P, PL),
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
%   occurs 8 × filter 0.5 = 4 beats episode 2 × occurs(+Ep) 4 = 8: the filter
%   runs right after the goal that binds S.
test(filter_follows_its_generator, true(P == (occurs(E, Ev, S, En), S > 1.0, episode(E)))) :-
    G = (occurs(E, Ev, S, En), S > 1.0, episode(E)),
    kb_plan(G, P).
test(filter_after_generator_solutions, true(A == B)) :-
    G = (occurs(E, Ev, S, _), S > 1.0, episode(E)),
    kb_plan(G, P),
    findall(Ev, kb:G, A0), msort(A0, A),
    findall(Ev, kb:P, B0), msort(B0, B).
%   episode_tag(E, mA) binds E from a tag (1, then occurs(+Ep) 4: score 4)
%   and beats occurs(-,-) (8, then episode_tag(+E) 1: score 8).
test(unbound_reorders, true(P == (episode_tag(E, mA), occurs(E, Ev, S, En)))) :-
    kb_plan((occurs(E, Ev, S, En), episode_tag(E, mA)), P).
test(bound_vars_keep_order, true(P == G)) :-
    G = (occurs(E, Ev, _, _), episode(E)),
    kb_plan(G, [Ev], P).
test(non_memory_goal_is_barrier, true(P == G)) :-
    G = (occurs(E, _, _, _), writeln(x), episode(E)),
    kb_plan(G, P).
test(inside_findall, true(P == findall(Ev, (episode_tag(E, mA), occurs(E, Ev, S, En)), L))) :-
    kb_plan(findall(Ev, (occurs(E, Ev, S, En), episode_tag(E, mA)), L), P).
test(single_goal_unchanged, true(P == episode(E))) :-
    kb_plan(episode(E), P).
test(variable_goal_unchanged, true(P == G)) :-
    kb_plan(G, P).

:- end_tests(kb_plan).
