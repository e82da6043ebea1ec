/** <test> Tests of footprints.pl over tests/data/facts/kitchen.pl */

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(footprints).
:- use_module(footprints).

rk('http://knowrob.org/kb/u_map.owl#SemanticMap_rk').

test(rectangles_apart, fail) :-
    rectangle(0.0, 0.0, 0.0, 0.5, 0.5, A),
    rectangle(1.2, 0.0, 0.0, 0.5, 0.5, B),
    rectangles_overlap(A, 0.0, B, 0.0).
test(rectangles_crossing, true) :-
    % a long thin box across a turned square: no corner of either lies in the other
    rectangle(0.0, 0.0, 0.0, 1.0, 0.1, A),
    Yaw is pi/2,
    rectangle(0.0, 0.0, Yaw, 1.0, 0.1, B),
    rectangles_overlap(A, 0.0, B, Yaw).
test(rectangles_turned_apart, fail) :-
    % a square turned by 45 degrees next to another: its corner stops 0.09 m short
    Yaw is pi/4, R is 0.5*sqrt(2),
    X is 0.5 + R + 0.09,
    rectangle(0.0, 0.0, 0.0, 0.5, 0.5, A),
    rectangle(X, 0.0, Yaw, 0.5, 0.5, B),
    rectangles_overlap(A, 0.0, B, Yaw).
%   A PR2 (0.66 x 0.66 m) between the counter (x up to 0.8)
%   and the table (x from 2.6).
test(free_between_counter_and_table, true) :-
    rk(Map), base_pose_free(Map, footprint(0.66, 0.66), [1.7, 1.3, 0.0, 0.0, 0.0, 0.0, 1.0]).
test(blocked_by_the_table, fail) :-
    rk(Map), base_pose_free(Map, footprint(0.66, 0.66), [2.4, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]).
test(outside_the_room, fail) :-
    rk(Map), base_pose_free(Map, footprint(0.66, 0.66), [1.7, 2.3, 0.0, 0.0, 0.0, 0.0, 1.0]).
%   Turned by 90 degrees, Boxy (0.84 x 0.64 m) fits where its length would
%   not: at y 2.1 its half length 0.42 would leave the room, its half
%   width 0.32 does not.
test(yaw_counts, true) :-
    rk(Map), Q = [0.0, 0.0, 0.0, 1.0], S is sin(pi/4), C is cos(pi/4),
    \+ base_pose_free(Map, footprint(0.84, 0.64), [1.7, 2.1, 0.0, 0.0, 0.0, S, C]),
    base_pose_free(Map, footprint(0.84, 0.64), [1.7, 2.1, 0.0|Q]).
%   Free floor in front of each side of the robot table (x 2.6..3.4,
%   y 0.4..1.6) in a room x 0..4, y 0..2.5, in 0.1 m steps: +x 0.5 m to
%   the wall, -x the full 1.5 m (the counter ends at x 0.8), +y 0.8 m,
%   -y 0.3 m.
test(side_clearances, true(Ss-Cs == ['+x', '-x', '+y', '-y']-ok)) :-
    rk(Map),
    side_clearances(Map, [3.0, 1.0, 0.375, 0.0, 0.0, 0.0, 1.0], [0.8, 1.2, 0.75], Pairs),
    pairs_keys_values(Pairs, Ms, Ss),
    ( maplist([M, E]>>(abs(M - E) < 1.0e-9), Ms, [0.5, 1.5, 0.8, 0.3]) -> Cs = ok ; Cs = Ms ).

:- end_tests(footprints).
