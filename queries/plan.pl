:- module(kb_plan,
          [ kb_plan/2,                  % +Goal, -Planned
            kb_plan/3                   % +Goal, +BoundVars, -Planned
          ]).
/** <module> Join planner for conjunctions of memory predicates

Users write conjunctions in the order they think of them (the literature's
object-likely-location query starts with `subclass_of(Object, bowl),
episode(Episode), occurs(Episode, Event, ...)`), which as written enumerates
every event of every episode for every bowl. kb_plan/2 reorders the pure
memory goals of a conjunction greedily by an estimated branching factor taken
from statistics of the mirrored facts, so the same query runs as a selective
join. The set of solutions is unchanged: only pure generators and pure
filters move, filters only to places where all their variables are bound,
and nothing moves across any other goal (a barrier). A conjunction that
contains a cut is left as written.
*/

:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(kb, [kb_resolve/2]).

%!  kb_plan(+Goal, -Planned) is det.
%
%   Planned is Goal with the memory goals of each conjunction reordered.
kb_plan(Goal, Planned) :-
    kb_plan(Goal, [], Planned).

%!  kb_plan(+Goal, +Bound, -Planned) is det.
%
%   As kb_plan/2 where the variables in Bound are bound when Goal runs.
kb_plan(Goal, Bound, Planned) :-
    catch(plan(Goal, Bound, Planned, _), _, Planned = Goal).

plan(G, B, G, B) :-
    var(G), !.
plan(G, B0, P, B) :-
    G = (_,_), !,
    conj_list(G, L),
    (   memberchk(!, L)
    ->  P = G, bind(G, B0, B)
    ;   plan_list(L, B0, PL, B),
        list_conj(PL, P)
    ).
plan(findall(T, G, L), B0, findall(T, P, L), B) :- !,
    plan(G, B0, P, _), bind(L, B0, B).
plan(findall(T, G, L, R), B0, findall(T, P, L, R), B) :- !,
    plan(G, B0, P, _), bind(L-R, B0, B).
plan(aggregate_all(S, G, R), B0, aggregate_all(S, P, R), B) :- !,
    plan(G, B0, P, _), bind(R, B0, B).
plan(forall(C, A), B0, forall(PC, PA), B0) :- !,
    plan(C, B0, PC, B1), plan(A, B1, PA, _).
plan(\+ G, B0, \+ P, B0) :- !,
    plan(G, B0, P, _).
plan(once(G), B0, once(P), B) :- !,
    plan(G, B0, P, B).
plan(G, B0, G, B) :-
    bind(G, B0, B).

conj_list(G, [G]) :- var(G), !.
conj_list((A,B), L) :- !, conj_list(A, LA), conj_list(B, LB), append(LA, LB, L).
conj_list(G, [G]).

list_conj([G], G) :- !.
list_conj([G|Gs], (G,C)) :- list_conj(Gs, C).

bind(T, B0, B) :-
    term_variables(T, Vs),
    foldl(add_var, Vs, B0, B).

add_var(V, B0, B) :- ( var_in(V, B0) -> B = B0 ; B = [V|B0] ).

var_in(V, [X|Xs]) :- ( X == V -> true ; var_in(V, Xs) ).

bound(T, B) :- term_variables(T, Vs), forall(member(V, Vs), var_in(V, B)).

%   plan_list(+Goals, +Bound, -Planned, -BoundAfter)
%   Maximal runs of movable goals are ordered; other goals stay in place.
plan_list([], B, [], B).
plan_list([G|Gs], B0, P, B) :-
    (   movable(G, B0, [])
    ->  segment([G|Gs], B0, [], Seg, Rest),
        order(Seg, B0, Ordered, B1),
        append(Ordered, P1, P),
        plan_list(Rest, B1, P1, B)
    ;   plan(G, B0, PG, B1),
        P = [PG|P1],
        plan_list(Gs, B1, P1, B)
    ).

%   segment(+Goals, +Bound, +Before, -Segment, -Rest): the longest prefix
%   of movable goals. Before holds the goals already taken (their
%   variables count as bound for a filter's static check).
segment([G|Gs], B, Before, [G|Seg], Rest) :-
    movable(G, B, Before), !,
    segment(Gs, B, [G|Before], Seg, Rest).
segment(Rest, _, _, [], Rest).

movable(G, _, _) :- var(G), !, fail.
movable(G, _, _) :- generator(G), !.
movable(G, B, Before) :-
    filter(G),
    bind(Before, B, BB),
    bound(G, BB).

generator(episode(_)).
generator(episode_tag(_,_)).
generator(occurs(_,_,_,_)).
generator(type(_,_)).
generator(subclass_of(_,_)).
generator(property(_,_,_)).
generator(object_dimensions(_,_)).
generator(actor_pose(_,_,_,_)).
generator(bone_pose(_,_,_,_,_)).
generator(actor_trajectory(_,_,_,_,_)).

filter(time_between(_,_,_)).
filter(time_between(_,_)).
filter(_ == _).
filter(_ \== _).
filter(not(G)) :- nonvar(G), filter(G).
filter(\+ G) :- nonvar(G), filter(G).
filter(_ < _).
filter(_ > _).
filter(_ =< _).
filter(_ >= _).
filter(_ =:= _).
filter(_ =\= _).

order([], B, [], B) :- !.
order(Gs, B0, [G|Os], B) :-
    best(Gs, B0, G, Rest),
    bind(G, B0, B1),
    order(Rest, B1, Os, B).

%   best(+Goals, +Bound, -Goal, -Rest): the cheapest ready goal (first on
%   ties); if none is ready, the first goal.
best(Gs, B, G, Rest) :-
    findall(C-I, (nth0(I, Gs, G0), cost(G0, B, C)), CIs),
    (   CIs == []
    ->  Gs = [G|Rest]
    ;   keysort(CIs, [_-I|_]),
        nth0(I, Gs, G, Rest)
    ).

		 /*******************************
		 *         COST MODEL           *
		 *******************************/

%   cost(+Goal, +Bound, -Cost) is semidet: estimated solutions per call;
%   fails if Goal is not ready (would raise an instantiation error).
cost(G, B, 0.5) :- filter(G), !, bound(G, B).
cost(episode(E), B, C) :- !, ( bound(E, B) -> C = 1 ; n_episodes(C) ).
cost(episode_tag(E, T), B, C) :- !, ( (bound(E, B) ; bound(T, B)) -> C = 1 ; n_episodes(C) ).
cost(occurs(Ep, Ev, _, _), B, C) :- !,
    (   bound(Ev, B) -> C = 1
    ;   n_events(N),
        (   bound(Ep, B) -> n_episodes(NE), C is N / max(1, NE)
        ;   C = N
        )
    ).
cost(type(I, Cl), B, C) :- !,
    (   bound(I, B) -> C = 1
    ;   ground(Cl) -> class_count(Cl, C)
    ;   n_instances(N), ( bound(Cl, B) -> C is N / 20 ; C = N )
    ).
cost(subclass_of(X, Cl), B, C) :- !,
    (   bound(X, B) -> C = 1
    ;   ground(Cl) -> class_count(Cl, C0), C is C0 + 1
    ;   n_instances(C)
    ).
cost(property(S, P, O), B, C) :- !,
    (   bound(S, B), bound(O, B) -> C = 1
    ;   ground(P) -> prop_stats(P, N, NS, NO),
        (   bound(S, B) -> C is N / max(1, NS)
        ;   bound(O, B) -> C is N / max(1, NO)
        ;   C = N
        )
    ;   bound(S, B) -> C = 20
    ;   bound(O, B) -> C = 20
    ;   n_triples(C)
    ).
cost(object_dimensions(O, _), B, C) :- !,
    ( bound(O, B) -> C = 1 ; aggregate_all(count, kb_facts:dims(_,_,_,_), C) ).
cost(actor_pose(E, A, T, _), B, 1) :- !, bound(E-A-T, B).
cost(bone_pose(E, A, Bo, T, _), B, 1) :- !, bound(E-A-Bo-T, B).
cost(actor_trajectory(E, A, S, T, _), B, 1) :- !, bound(E-A-S-T, B).

n_episodes(N) :- aggregate_all(count, kb_facts:episode(_, _), N).
n_events(N) :- aggregate_all(sum(X), kb_facts:stat_events(_, X), N).
n_instances(N) :- aggregate_all(sum(X), kb_facts:stat_inst(_, _, X), N).
n_triples(N) :- aggregate_all(sum(X), kb_facts:stat_prop(_, _, X, _, _), N).

class_count(Cl, N) :-
    kb_resolve(Cl, C),
    aggregate_all(sum(X), (kb_facts:sub(D, C), kb_facts:stat_inst(_, D, X)), N0),
    N is max(N0, 0.1).

prop_stats(P, N, NS, NO) :-
    kb_resolve(P, PI),
    aggregate_all(r(sum(X), sum(S), sum(O)),
                  (kb_facts:subprop(P0, PI), kb_facts:stat_prop(_, P0, X, S, O)),
                  r(N, NS, NO)).
