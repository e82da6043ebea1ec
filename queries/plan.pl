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
    (   member(X, L), X == !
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

%   order(+Goals, +Bound, -Ordered, -BoundAfter)
%   Greedy with one step of look-ahead: the next goal is the ready one
%   whose estimated branching times the cheapest branching it enables
%   next is least (on ties a filter, then the goal written first).
%   Constant names are resolved once here.
order(Gs, B0, Ordered, B) :-
    global_stats(Stats),
    length(Gs, N),
    numlist(1, N, Is),
    maplist(prepare(Stats), Is, Gs, Items),
    order_items(Items, B0, [], Stats, Ordered, B).

%   Canon holds the variables bound by memory goals: their values are
%   canonical IRIs (or literals), so goals whose name arguments are all
%   canonical or resolved constants call the memory's internal versions,
%   which skip name resolution.
order_items([], B, _, _, [], B) :- !.
order_items(Items, B0, Canon0, Stats, [Run|Os], B) :-
    best(Items, B0, Stats, item(_, G, _), Rest),
    (   fast(G, Fast), canonical_args(G, B0, Canon0)
    ->  Run = Fast
    ;   Run = G
    ),
    bind(G, B0, B1),
    (   generator(G)
    ->  term_variables(G, Vs),
        new_vars(Vs, B0, New),                 % only what this goal binds
        append(New, Canon0, Canon1)
    ;   Canon1 = Canon0
    ),
    order_items(Rest, B1, Canon1, Stats, Os, B).

new_vars([], _, []).
new_vars([V|Vs], B, New) :-
    (   var_in(V, B) -> New = New1 ; New = [V|New1] ),
    new_vars(Vs, B, New1).

fast(episode(E), kb:episode_(E)).
fast(occurs(A, B, C, D), kb_facts:event(A, B, C, D)).
fast(type(I, C), kb:type_(I, C)).
fast(subclass_of(X, C), kb:subclass_of_(X, C)).
fast(property(S, P, O), kb:property_(S, P, O)).
fast(object_dimensions(O, D), kb:object_dimensions_(O, D)).

canonical_args(G, B, Canon) :-
    G =.. [F|As],
    length(As, N),
    name_args(F/N, Mask),
    maplist(canonical_arg(B, Canon), Mask, As).

canonical_arg(_, _, -, _) :- !.
canonical_arg(B, Canon, n, A) :-
    (   var(A)
    ->  ( \+ var_in(A, B) -> true ; var_in(A, Canon) )
    ;   atomic(A)
    ).

%   best(+Items, +Bound, +Stats, -Best, -Rest): the least score; of equal
%   scores a filter (it binds nothing and costs a comparison, where a
%   bound generator looks up clauses), then the goal written first.
best(Items, B, Stats, Best, Rest) :-
    findall((Score-Rank)-I,
            ( member(It, Items), It = item(I, G, _),
              cost(It, B, Stats, C),
              lookahead(It, Items, B, Stats, C, Score),
              ( filter(G) -> Rank = 0 ; Rank = 1 )
            ), Scored),
    (   Scored == []
    ->  Items = [Best|Rest]
    ;   keysort(Scored, [_-I|_]),
        selectchk(item(I, G, Info), Items, Rest),
        Best = item(I, G, Info)
    ).

lookahead(It, Items, B, Stats, C, Score) :-
    It = item(I, G, _),
    bind(G, B, B1),
    findall(C2, ( member(It2, Items), It2 = item(I2, _, _), I2 \== I,
                  cost(It2, B1, Stats, C2) ), Cs),
    (   Cs == []
    ->  Score = C
    ;   min_list(Cs, M),
        Score is C * M
    ).

		 /*******************************
		 *         COST MODEL           *
		 *******************************/

%   global_stats(-Stats): counts over all loaded episodes, taken once per plan.
global_stats(stats(NE, NEv, NI, NT, ND)) :-
    aggregate_all(count, kb_facts:episode(_, _), NE),
    aggregate_all(sum(X), kb_facts:stat_events(_, X), NEv),
    aggregate_all(sum(X), kb_facts:stat_inst(_, _, X), NI),
    aggregate_all(sum(X), kb_facts:stat_prop(_, _, X, _, _), NT),
    aggregate_all(count, kb_facts:dims(_, _, _, _), ND).

%   prepare(+Stats, +Index, +Goal, -item(Index, Goal1, Info)): Goal1 has
%   its constant names resolved; Info caches the statistics of its constants.
prepare(_, I, G, item(I, G1, Info)) :-
    (   generator(G)
    ->  G =.. [F|As],
        length(As, Arity),
        name_args(F/Arity, Mask),
        maplist(resolve_const, Mask, As, As1),
        G1 =.. [F|As1],
        info(G1, Info)
    ;   G1 = G,
        Info = none
    ).

%   name_args(?PI, ?Mask): which arguments of a memory goal are names
%   (resolved like the predicate itself resolves them); tags, bone names
%   and times are not.
name_args(episode/1, [n]).
name_args(episode_tag/2, [n, -]).
name_args(occurs/4, [n, n, -, -]).
name_args(type/2, [n, n]).
name_args(subclass_of/2, [n, n]).
name_args(property/3, [n, n, n]).
name_args(object_dimensions/2, [n, -]).
name_args(actor_pose/4, [n, n, -, -]).
name_args(bone_pose/5, [n, n, -, -, -]).
name_args(actor_trajectory/5, [n, n, -, -, -]).

resolve_const(-, A, A) :- !.
resolve_const(n, A, R) :-
    (   ground(A), ( atom(A) ; A = _:_ )
    ->  catch(kb_resolve(A, R), _, R = A)
    ;   R = A
    ).

info(type(_, C), class(N)) :- ground(C), !, class_count(C, N).
info(subclass_of(_, C), class(N)) :- ground(C), !, class_count(C, N).
info(property(_, P, _), prop(N, NS, NO)) :- ground(P), !, prop_stats(P, N, NS, NO).
info(_, none).

%   cost(+Item, +Bound, +Stats, -Cost) is semidet: estimated solutions per
%   call; fails if the goal is not ready (it would raise an instantiation
%   error).
cost(item(_, G, Info), B, Stats, C) :-
    cost(G, Info, B, Stats, C).

cost(G, _, B, _, 0.5) :- filter(G), !, bound(G, B).
cost(episode(E), _, B, stats(NE, _, _, _, _), C) :- !,
    ( bound(E, B) -> C = 1 ; C = NE ).
cost(episode_tag(E, T), _, B, stats(NE, _, _, _, _), C) :- !,
    ( (bound(E, B) ; bound(T, B)) -> C = 1 ; C = NE ).
cost(occurs(Ep, Ev, _, _), _, B, stats(NE, NEv, _, _, _), C) :- !,
    (   bound(Ev, B) -> C = 1
    ;   bound(Ep, B) -> C is NEv / max(1, NE)
    ;   C = NEv
    ).
cost(type(I, Cl), Info, B, stats(_, _, NI, _, _), C) :- !,
    (   bound(I, B) -> C = 1
    ;   Info = class(N) -> C = N
    ;   bound(Cl, B) -> C is NI / 20
    ;   C = NI
    ).
cost(subclass_of(X, Cl), Info, B, stats(_, _, NI, _, _), C) :- !,
    (   bound(X, B) -> C = 1
    ;   Info = class(N) -> C is N + 1
    ;   bound(Cl, B) -> C is NI / 20
    ;   C = NI
    ).
cost(property(S, _, O), Info, B, stats(_, _, _, NT, _), C) :- !,
    (   bound(S, B), bound(O, B) -> C = 1
    ;   Info = prop(N, NS, NO) ->
        (   bound(S, B) -> C is N / max(1, NS)
        ;   bound(O, B) -> C is N / max(1, NO)
        ;   C = N
        )
    ;   bound(S, B) -> C = 20
    ;   bound(O, B) -> C = 20
    ;   C = NT
    ).
cost(object_dimensions(O, _), _, B, stats(_, _, _, _, ND), C) :- !,
    ( bound(O, B) -> C = 1 ; C = ND ).
cost(actor_pose(E, A, T, _), _, B, _, 1) :- !, bound(E-A-T, B).
cost(bone_pose(E, A, Bo, T, _), _, B, _, 1) :- !, bound(E-A-Bo-T, B).
cost(actor_trajectory(E, A, S, T, _), _, B, _, 1) :- !, bound(E-A-S-T, B).

class_count(Cl, N) :-
    catch(kb_resolve(Cl, C), _, C = Cl),
    aggregate_all(sum(X), (kb_facts:sub(D, C), kb_facts:stat_inst(_, D, X)), N0),
    N is max(N0, 0.1).

prop_stats(P, N, NS, NO) :-
    catch(kb_resolve(P, PI), _, PI = P),
    aggregate_all(r(sum(X), sum(S), sum(O)),
                  (kb_facts:subprop(P0, PI), kb_facts:stat_prop(_, P0, X, S, O)),
                  r(N, NS, NO)).
