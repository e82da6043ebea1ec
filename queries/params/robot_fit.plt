/** <test> Tests of robot_fit.pl over tests/data/facts/kitchen.pl

The expected numbers are worked out by hand from the fixture's robot
kitchen rk (room x 0..4, y 0..2.5; counter x 0.2..0.8, y 0.4..1.6;
dining table x 2.6..3.4, y 0.4..1.6, top 0.75). The PR2 has
grasp_distance(0.64, 0.70), arm_shift(0.10), footprint(0.66, 0.66); Boxy
grasp_distance(0.68, 0.76), footprint(0.84, 0.64).
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(robot_fit).
:- use_module(robot_fit).

rk('http://knowrob.org/kb/u_map.owl#SemanticMap_rk').

%   near(+Xs, +Ys): equal lists of numbers up to 1e-9.
near(Xs, Ys) :- maplist([X, Y]>>(abs(X - Y) < 1.0e-9), Xs, Ys).

%   yaw pi: yaw_quaternion(pi) = [0, 0, sin(pi/2), cos(pi/2)]
facing_minus_x([0.0, 0.0, 1.0, W]) :- W is cos(pi/2).

test(fit_default_robot, true(F == robot)) :-
    query_fit([], F).
test(fit_none, true(F == none)) :-
    query_fit([fit(none)], F).
test(fit_unknown, [error(type_error(oneof([robot, none]), loose))]) :-
    query_fit([fit(loose)], _).

%   Fitting to the reach. A base 0.9 m from the target [1.5, 2.0] along +x
%   moves along that line to 0.70 m (the window's far end): [2.2, 2.0],
%   turned to face the target (yaw pi). Its footprint x 1.87..2.53,
%   y 1.67..2.33 is free.
test(base_moved_into_the_window, true((near([X, Y, Z], [2.2, 2.0, 0.0]), Free == true))) :-
    rk(Map),
    fit_to_reach(pr2, Map, [], [1.5, 2.0, 0.9], [2.4, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0], [X, Y, Z|Q], Free),
    facing_minus_x(Q0), near(Q, Q0).
%   0.2 m away is too near: out to 0.64 m, [2.14, 2.0].
test(base_moved_out_to_the_window, true(near([X, Y], [2.14, 2.0]))) :-
    rk(Map),
    fit_to_reach(pr2, Map, [], [1.5, 2.0], [1.7, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0], [X, Y|_], true).
%   The arm shift: the base stands 0.1 m aside along its own y (which
%   points to map -y when it faces -x): arm(right) y 2.0 + 0.1 cos(pi) =
%   1.9, arm(left) 2.1; x stays 2.2.
test(arm_shift_right, true(near([X, Y], [2.2, 1.9]))) :-
    rk(Map),
    fit_to_reach(pr2, Map, [arm(right)], [1.5, 2.0], [2.4, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0], [X, Y|_], true).
test(arm_shift_left, true(near([X, Y], [2.2, 2.1]))) :-
    rk(Map),
    fit_to_reach(pr2, Map, [arm(left)], [1.5, 2.0], [2.4, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0], [X, Y|_], true).
%   Target [2.3, 1.9], base 0.9 m along +x: [3.0, 1.9], footprint
%   y 1.57..2.23 over the table (y up to 1.6) by 3 cm. Shifted +0.1 m
%   (y 1.8) it is worse; shifted -0.1 m (y 2.0, footprint 1.67..2.33) it
%   is free.
test(blocked_base_shifted_aside, true((near([X, Y], [3.0, 2.0]), Free == true))) :-
    rk(Map),
    fit_to_reach(pr2, Map, [], [2.3, 1.9], [3.2, 1.9, 0.0, 0.0, 0.0, 0.0, 1.0], [X, Y|_], Free).
%   A base over the middle of the table stays blocked at every shift: the
%   pose in the window is kept, Free is false.
test(blocked_base_kept, true((near([X, Y], [3.0, 1.0]), Free == false))) :-
    rk(Map),
    fit_to_reach(pr2, Map, [], [2.3, 1.0], [3.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], [X, Y|_], Free).

test(arm_shift_pr2, true(Ss == [0.1, -0.1, 0.0])) :-
    findall(S, ( member(O, [[arm(right)], [arm(left)], []]), arm_shift(pr2, O, S) ), Ss).
test(arm_shift_boxy_none, true(S == 0.0)) :-
    arm_shift(boxy, [arm(right)], S).

%   Reach into the table: from the robot table's -x edge (x 2.6) the PR2
%   reaches 0.70 - 0.33 - 0.03 = 0.34 m in, so a pose 0.5 m in moves to
%   x 2.94; one 0.2 m in stays.
test(side_reach_depth, true((near(SF, [2.6, 1.0, 0.75, 0.0, 0.0, 0.0, 1.0]), abs(D - 0.34) < 1.0e-9))) :-
    rk(Map),
    side_reach(pr2, Map, [side('-x')], reach(SF, D)).
test(side_reach_without_side, true(R == none)) :-
    rk(Map),
    side_reach(pr2, Map, [], R).
test(within_reach_moves_deep_pose, true(near(P, [2.94, 1.2, 0.785, 0.0, 0.0, 0.0, 1.0]))) :-
    rk(Map),
    side_reach(pr2, Map, [side('-x')], R),
    within_reach(R, [3.1, 1.2, 0.785, 0.0, 0.0, 0.0, 1.0], P).
test(within_reach_keeps_near_pose, true(near(P, [2.8, 1.06, 0.785, 0.0, 0.0, 0.0, 1.0]))) :-
    rk(Map),
    side_reach(pr2, Map, [side('-x')], R),
    within_reach(R, [2.8, 1.06, 0.785, 0.0, 0.0, 0.0, 1.0], P).


%   fit(none) keeps the base; a base over the middle of the table is
%   not free, one beside it (x 1.17..1.83) is.
test(unfitted_base_kept_blocked, true((B == [3.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], Free == false))) :-
    rk(Map),
    fit_base(none, pr2, Map, [], [2.3, 1.0], [3.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], B, Free).
test(unfitted_base_kept_free, true((B == [1.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], Free == true))) :-
    rk(Map),
    fit_base(none, pr2, Map, [], [0.5, 1.0], [1.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], B, Free).
test(fitted_base_is_fit_to_reach, true(near([X, Y], [1.2, 1.0]))) :-
    rk(Map),
    fit_base(robot, pr2, Map, [], [0.5, 1.0], [1.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], [X, Y|_], true).

%   Reachable placements without a side: the table sides with at least
%   the footprint's length of floor in front. Clearances (0.1 m steps,
%   side_clearances/4): +x 0.5 (the wall at x 4), -x 1.5, +y 0.8 (the
%   wall at y 2.5), -y 0.3. The PR2 (0.66 m) stands at -x and +y and
%   reaches 0.70 - 0.33 - 0.03 = 0.34 m in; Boxy (0.84 m) only at -x,
%   0.76 - 0.42 - 0.03 = 0.31 m in.
test(no_reach_unfitted, true(R == none)) :-
    rk(Map),
    placement_reach(none, pr2, Map, [side('-x')], R).
test(free_sides_pr2, true((length(SFs, 2), abs(D - 0.34) < 1.0e-9))) :-
    rk(Map),
    placement_reach(robot, pr2, Map, [], sides(SFs, D)).
test(free_sides_boxy, true((near(SF, [2.6, 1.0, 0.75, 0.0, 0.0, 0.0, 1.0]), abs(D - 0.31) < 1.0e-9))) :-
    rk(Map),
    placement_reach(robot, boxy, Map, [], sides([SF], D)).
%   The table's centre [3.0, 1.0] is 0.4 m in from -x, 0.6 m from +y: to
%   0.34 m from -x, x 2.94.
test(centre_to_the_nearest_free_side, true(near(P, [2.94, 1.0, 0.785, 0.0, 0.0, 0.0, 1.0]))) :-
    rk(Map),
    placement_reach(robot, pr2, Map, [], R),
    within_reach(R, [3.0, 1.0, 0.785, 0.0, 0.0, 0.0, 1.0], P).
%   [3.3, 1.0] is 0.7 m from -x, 0.6 m from +y (0.1 m from +x, where no
%   robot fits): to 0.34 m from +y, y 1.6 - 0.34 = 1.26.
test(to_the_free_side_not_the_walled_one, true(near(P, [3.3, 1.26, 0.785, 0.0, 0.0, 0.0, 1.0]))) :-
    rk(Map),
    placement_reach(robot, pr2, Map, [], R),
    within_reach(R, [3.3, 1.0, 0.785, 0.0, 0.0, 0.0, 1.0], P).
%   [3.3, 1.5] is 0.1 m from +y: kept.
test(near_a_free_side_kept, true(P == [3.3, 1.5, 0.785, 0.0, 0.0, 0.0, 1.0])) :-
    rk(Map),
    placement_reach(robot, pr2, Map, [], R),
    within_reach(R, [3.3, 1.5, 0.785, 0.0, 0.0, 0.0, 1.0], P).

:- end_tests(robot_fit).
