/** <test> Tests of params.pl helpers that need no memory

The parameters themselves are tested over a hand-made kitchen in
tests/queries/test_params.py (they need ingested episodes and poses).
*/

:- begin_tests(kb_params).
:- use_module(params).

test(robot_bodies, true(Rs == [boxy, pr2])) :-
    findall(R, robot_body(R, _), Rs0), msort(Rs0, Rs).
test(rank_names_by_frequency, true(Cs == [candidate(top, 0.75, demonstrations(4)),
                                          candidate(front, 0.25, demonstrations(4))])) :-
    kb_params:rank_names([top, front, top, top], Cs).
test(rank_names_empty, true(Cs == [])) :-
    kb_params:rank_names([], Cs).
test(demonstrated_side_when_free, true(S == '-y')) :-
    kb_params:mapped_side('-y', [0.4-'+x', 1.5-'-x', 0.2-'+y', 0.9-'-y'], S).
test(freest_side_otherwise, true(S == '-x')) :-
    kb_params:mapped_side('+y', [0.4-'+x', 1.5-'-x', 0.2-'+y', 0.9-'-y'], S).
test(rectangles_apart, fail) :-
    kb_params:rectangle(0.0, 0.0, 0.0, 0.5, 0.5, A),
    kb_params:rectangle(1.2, 0.0, 0.0, 0.5, 0.5, B),
    kb_params:rectangles_overlap(A, 0.0, B, 0.0).
test(rectangles_crossing, true) :-
    % a long thin box across a turned square: no corner of either lies in the other
    kb_params:rectangle(0.0, 0.0, 0.0, 1.0, 0.1, A),
    Yaw is pi/2,
    kb_params:rectangle(0.0, 0.0, Yaw, 1.0, 0.1, B),
    kb_params:rectangles_overlap(A, 0.0, B, Yaw).
test(rectangles_turned_apart, fail) :-
    % a square turned by 45 degrees next to another: its corner stops 0.09 m short
    Yaw is pi/4, R is 0.5*sqrt(2),
    X is 0.5 + R + 0.09,
    kb_params:rectangle(0.0, 0.0, 0.0, 0.5, 0.5, A),
    kb_params:rectangle(X, 0.0, Yaw, 0.5, 0.5, B),
    kb_params:rectangles_overlap(A, 0.0, B, Yaw).
test(grasps_of_the_cup, true(memberchk(handle, Gs))) :-
    object_grasps('Cup', Gs).

:- end_tests(kb_params).
