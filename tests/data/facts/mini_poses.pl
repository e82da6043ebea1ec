%!  mini_poses.pl -- HAND-MADE pose samples and pose-lookup stubs for the plunit tests
%
%   queries/engine.py registers user:kb_pose_at/4 and user:kb_pose_range/5
%   as foreign predicates over the memory's pose tables. Under plain swipl
%   they are defined here over the hand-made samples mini_pose/4, with the
%   same semantics: kb_pose_at/4 is the latest sample at or before T (the
%   later of two samples at the same time wins), kb_pose_range/5 the flat
%   list T,X,Y,Z,QX,QY,QZ,QW,... of the samples with T0 =< T =< T1, oldest
%   first. Tracks and episodes are those of mini.pl.

:- module(mini_poses, [mini_pose/4]).

%!  mini_pose(?Tag, ?Track, ?Time, ?Pose) is nondet.
%
%   Pose samples, chronological per track. Pose = [X,Y,Z,QX,QY,QZ,QW].
%   Multifile: kitchen.pl adds the samples of its episode.
:- multifile mini_pose/4.
mini_pose(mA, 'Bowl_a1',      0.0, [1.0, 0.5, 0.8,  0.0, 0.0, 0.0, 1.0]).
mini_pose(mA, 'Bowl_a1',      1.5, [1.1, 0.5, 0.8,  0.0, 0.0, 0.0, 1.0]).
mini_pose(mA, 'Bowl_a1',      2.0, [1.2, 0.6, 0.85, 0.0, 0.0, 0.6, 0.8]).
mini_pose(mA, 'Bowl_a1',      3.5, [1.5, 0.7, 1.0,  0.0, 0.0, 0.6, 0.8]).
mini_pose(mA, 'Table_a1',     0.0, [1.0, 0.4, 0.4,  0.0, 0.0, 0.0, 1.0]).
mini_pose(mA, 'Hand_a1',      0.5, [0.9, 0.3, 1.1,  0.5, 0.5, 0.5, 0.5]).
mini_pose(mA, 'Hand_a1',      2.0, [1.2, 0.6, 0.9,  0.5, 0.5, 0.5, 0.5]).
mini_pose(mA, 'Hand_a1/palm', 0.5, [0.95, 0.3, 1.1, 0.5, 0.5, 0.5, 0.5]).
mini_pose(mB, 'Bowl_b1',      1.0, [2.0, -1.0, 0.9, 0.0, 0.0, 0.0, 1.0]).
mini_pose(mB, 'Bowl_b1',      3.0, [2.1, -1.0, 0.9, 0.0, 0.0, 0.6, 0.8]).
mini_pose(mB, 'Table_b1',     0.0, [2.0, -1.0, 0.45, 0.0, 0.0, 0.0, 1.0]).

%!  user:kb_pose_at(+Tag, +Track, +Time, -Pose) is semidet.
user:kb_pose_at(Tag, Track, T, Pose) :-
    must_be(number, T),
    findall(P, (mini_pose(Tag, Track, Ti, P), Ti =< T), Ps),
    last(Ps, Pose).

%!  user:kb_pose_range(+Tag, +Track, +T0, +T1, -Flat) is det.
user:kb_pose_range(Tag, Track, T0, T1, Flat) :-
    must_be(number, T0),
    must_be(number, T1),
    findall([Ti|P], (mini_pose(Tag, Track, Ti, P), T0 =< Ti, Ti =< T1), Rows),
    append(Rows, Flat).
