/** <test> Tests of plan.pl (kb_plan/2,3) over tests/data/facts/mini.pl

Run with `swipl -g "load_test_files([]), run_tests" -t halt queries/plan.pl`.
The expected plan of the object-likely-location query is computed by hand
from the statistics in mini.pl (2 episodes, 8 events, 3 grasps, 5
touches, 2 bowls, objectActedOn 3 triples over 3 objects, inContact 10
triples over 5 subjects and 6 objects), following the cost model of
plan.pl; ties go to a filter, then to the goal written first.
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
%   ties go to a filter, then to the goal written first. Names come back resolved.
oll_planned(v(Object, Episode, Event, Start, End, Touch, TStart, TEnd, Surface, OPose, SPose),
    ( subclass_of(Object, KR:'Bowl'),                % 2 bowls + 1 = 3, next property 3/3 = 1: 3
                                                     % (type(Event, Grasping) 3 × 1 ties; written later)
      property(Event, KR:objectActedOn, Object),     % 3/3 objects = 1, next occurs 1: 1
      occurs(Episode, Event, Start, End),            % 1 (Event bound)
      episode(Episode),                              % 1 (ties type, written first)
      type(Event, KR:'GraspingSomething'),           % 1
      property(Touch, KR:inContact, Object),         % 10/6 objects ≈ 1.67 < occurs(+Ep) 8/2 = 4
      occurs(Episode, Touch, TStart, TEnd),          % 1
      time_between(Start, TStart, TEnd),             % 0.5 × 1 ties type's 1 × 0.5: the filter first
      property(Touch, KR:inContact, Surface),        % 10/5 subjects = 2, next \== 0.5: 1 < type's 1 × 2
      Surface \== Object,                            % 0.5 × 1 ties type's 1 × 0.5: the filter first
      type(Touch, KR:'TouchingSituation'),           % 1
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

%   user_level(+Planned, -Goal): Planned with the memory's internal
%   predicates (which kb_plan/2 calls when the name arguments are already
%   canonical) written as the public ones, to compare orders.
user_level(V, V) :- var(V), !.
user_level((A, B), (UA, UB)) :- !, user_level(A, UA), user_level(B, UB).
user_level(findall(T, G, L), findall(T, U, L)) :- !, user_level(G, U).
user_level(kb:episode_(E), episode(E)) :- !.
user_level(kb_facts:event(A, B, C, D), occurs(A, B, C, D)) :- !.
user_level(kb:type_(I, C), type(I, C)) :- !.
user_level(kb:subclass_of_(X, C), subclass_of(X, C)) :- !.
user_level(kb:property_(S, P, O), property(S, P, O)) :- !.
user_level(kb:object_dimensions_(O, D), object_dimensions(O, D)) :- !.
user_level(G, G).

plan_user(G, P) :- kb_plan(G, P0), user_level(P0, P).
plan_user(G, B, P) :- kb_plan(G, B, P0), user_level(P0, P).

:- begin_tests(kb_plan).
:- use_module(plan).
:- use_module(kb).

test(oll_reordered, true(Planned == Expected)) :-
    oll(V, G), oll_planned(V, Expected0),
    expand_prefixed(Expected0, Expected),
    plan_user(G, Planned).
test(oll_same_goals, true(PS == GS)) :-
    oll(V, G), oll_planned(V, E0), expand_prefixed(E0, E), plan_user(G, P),
    conj_goals(E, GL), conj_goals(P, PL),
    msort(GL, GS), msort(PL, PS).
test(oll_filters_ready) :-
    oll(_, G), plan_user(G, P),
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
    plan_user(G, P).
test(filter_before_bindings_stays, true(P == G)) :-
    G = (time_between(S, 0.0, 3.0), episode(E), occurs(E, _, S, _)),
    plan_user(G, P).
test(filter_bound_later_is_barrier, true(P == G)) :-
    G = (episode(E), Ev \== x, occurs(E, Ev, _, _)),
    plan_user(G, P).
%   occurs 8 × filter 0.5 = 4 beats episode 2 × occurs(+Ep) 4 = 8: the filter
%   runs right after the goal that binds S.
test(filter_follows_its_generator, true(P == (occurs(E, Ev, S, En), S > 1.0, episode(E)))) :-
    G = (occurs(E, Ev, S, En), S > 1.0, episode(E)),
    plan_user(G, P).
test(filter_after_generator_solutions, true(A == B)) :-
    G = (occurs(E, Ev, S, _), S > 1.0, episode(E)),
    kb_plan(G, P),
    findall(Ev, kb:G, A0), msort(A0, A),
    findall(Ev, kb:P, B0), msort(B0, B).
%   episode_tag(E, mA) binds E from a tag (1, then occurs(+Ep) 4: score 4)
%   and beats occurs(-,-) (8, then episode_tag(+E) 1: score 8).
test(unbound_reorders, true(P == (episode_tag(E, mA), occurs(E, Ev, S, En)))) :-
    plan_user((occurs(E, Ev, S, En), episode_tag(E, mA)), P).
test(bound_vars_keep_order, true(P == G)) :-
    G = (occurs(E, Ev, _, _), episode(E)),
    plan_user(G, [Ev], P).
test(non_memory_goal_is_barrier, true(P == G)) :-
    G = (occurs(E, _, _, _), writeln(x), episode(E)),
    plan_user(G, P).
test(inside_findall, true(P == findall(Ev, (episode_tag(E, mA), occurs(E, Ev, S, En)), L))) :-
    plan_user(findall(Ev, (occurs(E, Ev, S, En), episode_tag(E, mA)), L), P).
test(single_goal_unchanged, true(P == episode(E))) :-
    plan_user(episode(E), P).
test(variable_goal_unchanged, true(P == G)) :-
    plan_user(G, P).

test(fast_variants_for_canonical_args, true(P == (kb_facts:event(E, Ev, S, En), kb:episode_(E)))) :-
    kb_plan((occurs(E, Ev, S, En), episode(E)), P).
%   E bound by the caller may be a tag such as mA: the goals on it keep
%   resolving names.
test(public_version_for_user_bound_arg, true(P == (episode(E), occurs(E, Ev, S, En)))) :-
    kb_plan((episode(E), occurs(E, Ev, S, En)), [E], P).
test(user_bound_tag_still_answers, true(N == 5)) :-
    G = (episode(E), occurs(E, _, _, _)),
    E = mA,
    kb_plan(G, [E], P),
    aggregate_all(count, kb:P, N).
test(fast_version_same_answers, true(A == B)) :-
    G = (type(O, bowl), property(T, inContact, O), occurs(Ep, T, S, _)),
    kb_plan(G, P),
    findall(O-T-Ep-S, kb:G, A0), msort(A0, A),
    findall(O-T-Ep-S, kb:P, B0), msort(B0, B).

%   A goal variable in the conjunction is not mistaken for (or bound to) a cut.
test(variable_goal_is_not_a_cut, true(N == 1)) :-
    G = (member(X, [true]), X),
    kb_plan(G, P),
    aggregate_all(count, P, N).

:- end_tests(kb_plan).
