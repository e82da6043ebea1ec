:- module(allen,
          [ before/2,                   % ?I1, ?I2
            after/2,                    % ?I1, ?I2
            meets/2,                    % ?I1, ?I2
            met_by/2,                   % ?I1, ?I2
            overlaps/2,                 % ?I1, ?I2
            overlapped_by/2,            % ?I1, ?I2
            starts/2,                   % ?I1, ?I2
            started_by/2,               % ?I1, ?I2
            during/2,                   % ?I1, ?I2
            contains/2,                 % ?I1, ?I2
            finishes/2,                 % ?I1, ?I2
            finished_by/2,              % ?I1, ?I2
            equals/2,                   % ?I1, ?I2
            op(800, yfx, during)
          ]).
/** <module> Allen's interval relations over events and numeric intervals

The thirteen relations as KnowRob 2 computes them from quantitative
input (`interval_before/2`, … in `src/reasoner/esg/interval.pl`), named
without the `interval_` prefix. An argument is an event (an IRI or any
name kb_resolve/2 reads), whose interval is its `occurs/4` interval in
the memory, or a `[Start, End]` list of numbers (seconds). An unbound
argument enumerates the memory's events. An open end is `inf`.

KnowRob's choices, kept here:

  - during/2 is inclusive at both ends (`B2 =< B1, E1 =< E2`), so an
    interval that starts or finishes another, or equals it, is also
    during it; contains/2 is its converse.
  - before/2 is strict (`E1 < B2`): intervals that meet are not before
    each other.

`Event during [S, U]` (the operator, as in KnowRob 2's query language)
is during/2: the event lies inside [S, U]. KnowRob 2's
`occurs(E) during [S, U]` asks for an intersection instead; here that is
`\+ before(E, [S,U]), \+ after(E, [S,U])`.
*/

:- use_module(library(error)).
:- use_module(kb, [kb_resolve/2]).

:- op(800, yfx, during).

%!  before(?I1, ?I2) is nondet.
%
%   I1 ends strictly before I2 begins.
before(I1, I2) :- relation(before, I1, I2).

%!  after(?I1, ?I2) is nondet.
%
%   I1 begins strictly after I2 ends.
after(I1, I2) :- relation(after, I1, I2).

%!  meets(?I1, ?I2) is nondet.
%
%   I1 ends where I2 begins.
meets(I1, I2) :- relation(meets, I1, I2).

%!  met_by(?I1, ?I2) is nondet.
%
%   I1 begins where I2 ends.
met_by(I1, I2) :- relation(met_by, I1, I2).

%!  overlaps(?I1, ?I2) is nondet.
%
%   I1 begins first and ends inside I2: `B1 < B2 < E1 < E2`.
overlaps(I1, I2) :- relation(overlaps, I1, I2).

%!  overlapped_by(?I1, ?I2) is nondet.
%
%   I2 overlaps I1.
overlapped_by(I1, I2) :- relation(overlapped_by, I1, I2).

%!  starts(?I1, ?I2) is nondet.
%
%   Both begin together and I1 ends first.
starts(I1, I2) :- relation(starts, I1, I2).

%!  started_by(?I1, ?I2) is nondet.
%
%   I2 starts I1.
started_by(I1, I2) :- relation(started_by, I1, I2).

%!  during(?I1, ?I2) is nondet.
%
%   I1 lies inside I2, ends included: `B2 =< B1, E1 =< E2`. Also written
%   `I1 during [S, U]`.
during(I1, I2) :- relation(during, I1, I2).

%!  contains(?I1, ?I2) is nondet.
%
%   I2 is during I1.
contains(I1, I2) :- relation(contains, I1, I2).

%!  finishes(?I1, ?I2) is nondet.
%
%   Both end together and I1 begins later.
finishes(I1, I2) :- relation(finishes, I1, I2).

%!  finished_by(?I1, ?I2) is nondet.
%
%   I2 finishes I1.
finished_by(I1, I2) :- relation(finished_by, I1, I2).

%!  equals(?I1, ?I2) is nondet.
%
%   Both begin and end together.
equals(I1, I2) :- relation(equals, I1, I2).

%   relation(+Relation, ?I1, ?I2): holds/5 of Relation for the bounds
%   [B1, E1] of I1 and [B2, E2] of I2. A bound argument is read first, so
%   an unbound one enumerates the events that fit it.
relation(Rel, I1, I2) :-
    (   nonvar(I1)
    ->  interval(I1, B1, E1), interval(I2, B2, E2)
    ;   interval(I2, B2, E2), interval(I1, B1, E1)
    ),
    holds(Rel, B1, E1, B2, E2).

%   holds(+Relation, +B1, +E1, +B2, +E2): the relation on the bounds.
holds(before, _, E1, B2, _) :- E1 < B2.
holds(after, B1, _, _, E2) :- B1 > E2.
holds(meets, _, E1, B2, _) :- E1 =:= B2.
holds(met_by, B1, _, _, E2) :- B1 =:= E2.
holds(overlaps, B1, E1, B2, E2) :- B1 < B2, B2 < E1, E1 < E2.
holds(overlapped_by, B1, E1, B2, E2) :- B2 < B1, B1 < E2, E2 < E1.
holds(starts, B1, E1, B2, E2) :- B1 =:= B2, E1 < E2.
holds(started_by, B1, E1, B2, E2) :- B1 =:= B2, E2 < E1.
holds(during, B1, E1, B2, E2) :- B2 =< B1, E1 =< E2.
holds(contains, B1, E1, B2, E2) :- B1 =< B2, E2 =< E1.
holds(finishes, B1, E1, B2, E2) :- E1 =:= E2, B1 > B2.
holds(finished_by, B1, E1, B2, E2) :- E1 =:= E2, B2 > B1.
holds(equals, B1, E1, B2, E2) :- B1 =:= B2, E1 =:= E2.

%   interval(?I, -B, -E): the bounds of a [B, E] list (numbers or `inf`)
%   or of an event in the memory; an unbound I enumerates the events.
interval(I, B, E) :-
    var(I), !,
    kb_facts:event(_, I, B, E).
interval([B0, E0], B, E) :- !,
    bound(B0, B), bound(E0, E),
    (   B =< E -> true ; domain_error(interval, [B0, E0]) ).
interval(I, B, E) :-
    (   atom(I) ; I = _:_ ), !,
    kb_resolve(I, Ev),
    once(kb_facts:event(_, Ev, B, E)).
interval(I, _, _) :-
    type_error(interval, I).

bound(X, V) :- number(X), !, V = X.
bound(X, V) :- ( X == inf ; X == infinite ), !, V is inf.
bound(X, _) :- var(X), !, instantiation_error(X).
bound(X, _) :- type_error(number, X).
