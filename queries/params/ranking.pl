:- module(ranking,
          [ rank_poses/2,                       % +Pairs, -Candidates
            rank_bases/4,                       % +Pairs, +Map, +Robot, -Candidates
            rank_checked_bases/2,               % +Pairs, -Candidates
            rank_names/2,                       % +Names, -Candidates
            first_n/3                           % +N, +List, -Prefix
          ]).
/** <module> Ranking: candidates from the demonstrated values, best first

Each parameter answers a list of `candidate(Value, Score, Evidence)`,
best first, Score in (0,1]. Poses are ranked by their density on the
floor plan, names by their frequency.
*/

:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(pairs)).
:- use_module(library(assoc)).
:- use_module(library(aggregate)).
:- use_module(robot_knowledge, [robot_property/2]).
:- use_module(footprints, [base_pose_free/3]).

%!  rank_poses(+Pairs, -Candidates) is det.
%
%   Pose-Tag pairs ranked by how many candidates
%   lie in the same 0.1 m floor cell or the eight around it (a density
%   over the floor plan), best first; ties keep the episodes' order.
rank_poses([], []) :- !.
rank_poses(Pairs, Cs) :-
    length(Pairs, N),
    findall(Cell, ( member([X,Y|_]-_, Pairs), cell(X, Y, Cell) ), Cells0),
    msort(Cells0, Cells),
    clumped(Cells, Counts),
    list_to_assoc(Counts, Assoc),
    findall(NegS-I-candidate(P, Score, Tag),
            ( nth1(I, Pairs, P-Tag),
              P = [X,Y|_],
              cell(X, Y, CX-CY),
              aggregate_all(sum(K), ( between(-1, 1, DX), between(-1, 1, DY),
                                      NX is CX + DX, NY is CY + DY,
                                      get_assoc(NX-NY, Assoc, K) ), Sum),
              Score is Sum / N,
              NegS is -Score
            ), Scored),
    msort(Scored, Sorted),
    findall(C, member(_-_-C, Sorted), Cs).

cell(X, Y, CX-CY) :-
    CX is floor(X / 0.1),
    CY is floor(Y / 0.1).

%!  rank_bases(+Pairs, +Map, +Robot, -Candidates) is det.
%
%   Base poses: ranked as poses; those whose footprint collides with the
%   furniture or leaves the room go last (kept, so that a robot still
%   has something to try).
rank_bases(Pairs, Map, Robot, Cs) :-
    robot_property(Robot, footprint(L, W)),
    partition(free_pair(Map, footprint(L, W)), Pairs, Free, Blocked),
    rank_poses(Free, C1),
    rank_poses(Blocked, C2),
    maplist(halve_score, C2, C2h),
    append(C1, C2h, Cs).

free_pair(Map, R, P-_) :- base_pose_free(Map, R, P).

%!  rank_checked_bases(+Pairs, -Candidates) is det.
%
%   As rank_bases/4 for pairs
%   `(Base-Tag)-Free` whose collision check is done (fit_to_reach/7).
rank_checked_bases(Pairs, Cs) :-
    findall(B-T, member((B-T)-true, Pairs), Free),
    findall(B-T, member((B-T)-false, Pairs), Blocked),
    rank_poses(Free, C1),
    rank_poses(Blocked, C2),
    maplist(halve_score, C2, C2h),
    append(C1, C2h, Cs).

halve_score(candidate(P, S, T), candidate(P, S2, T)) :- S2 is S / 2.

%!  rank_names(+Names, -Candidates) is det.
%
%   Names ranked by frequency, then name; the evidence is
%   `demonstrations(N)` for N names.
rank_names([], []) :- !.
rank_names(Names, Cs) :-
    length(Names, N),
    msort(Names, Sorted),
    clumped(Sorted, Counts),
    findall(Neg-Name, ( member(Name-K, Counts), Neg is -K ), Ps),
    msort(Ps, Ranked),
    findall(candidate(Name, Score, demonstrations(N)),
            ( member(Neg-Name, Ranked), Score is -Neg / N ), Cs).

%!  first_n(+N, +List, -Prefix) is det.
%
%   Prefix is the first N elements of List, or all of them if it is shorter.
first_n(N, Xs, Ys) :-
    length(Xs, L),
    (   L =< N -> Ys = Xs ; length(Ys, N), append(Ys, _, Xs) ).
