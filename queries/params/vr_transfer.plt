/** <test> Tests of the VR transfer rules over tests/data/facts/kitchen.pl

The expected numbers are worked out by hand from the fixture (its header
lists the maps, the demonstration and the pose samples). The PR2 has
grasp_distance(0.64, 0.70), arm_shift(0.10), footprint(0.66, 0.66).
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(vr_transfer).
:- use_module(vr_transfer).

k(L, I) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', L, I).
v(L, I) :- atom_concat('http://knowrob.org/kb/unreal_log.owl#', L, I).
rk('http://knowrob.org/kb/u_map.owl#SemanticMap_rk').

%   near(+Xs, +Ys): equal lists of numbers up to 1e-9.
near(Xs, Ys) :- maplist([X, Y]>>(abs(X - Y) < 1.0e-9), Xs, Ys).

%   yaw pi: yaw_quaternion(pi) = [0, 0, sin(pi/2), cos(pi/2)]
facing_minus_x([0.0, 0.0, 1.0, W]) :- W is cos(pi/2).

%   Re-anchoring. The bowl at grasp start (2.0 s) stands at [1.1, 0.2,
%   0.935] on the VR counter ([1.0, 0.0, 0.45], box 0.4 x 0.8 x 0.9), i.e.
%   [0.1, 0.2, 0.485] from its centre. On the robot's counter ([0.5, 1.0,
%   0.45], box 0.6 x 1.2 x 0.9) inside coordinates scale with the box:
%   x 0.1 * 0.3/0.2 = 0.15, y 0.2 * 0.6/0.4 = 0.3; the height above the top
%   is kept: z 0.485 - 0.45 + 0.45 = 0.485. So [0.65, 1.3, 0.935].
test(reanchor_object_on_a_larger_counter, true(near(P, [0.65, 1.3, 0.935, 0.0, 0.0, 0.0, 1.0]))) :-
    v('UnrealExperiment_b_1', Ep), v('Bowl_v', Bowl), v('Counter_v', Counter), rk(Map),
    transfer_at_source(Ep, Bowl, 2.0, Counter, Map, Bowl, P).
%   The head at 2.0 s, [1.9, 0.2, 1.6], is 0.9 m from the counter's centre
%   along x, 0.7 m outside its edge: outside the box the distance from the
%   edge is kept, x = 0.3 + 0.7 = 1.0; y scales as above (0.3); z 1.15 is
%   kept; the orientation too. So [1.5, 1.3, 1.6], facing -x.
test(reanchor_head_keeps_distance_from_the_edge, true(near(P, [1.5, 1.3, 1.6, 0.0, 0.0, 1.0, 0.0]))) :-
    v('UnrealExperiment_b_1', Ep), v('Bowl_v', Bowl), v('Counter_v', Counter), v('Head_v', Head), rk(Map),
    transfer_at_source(Ep, Bowl, 2.0, Counter, Map, Head, P).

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

%   Grasp names: the cup's handle is its right side; other faces keep
%   their names.
test(grasp_name_handle, true(G == handle)) :-
    v('Cup_v', Cup), grasp_name(Cup, 'right-side', G).
test(grasp_name_cup_top, true(G == top)) :-
    v('Cup_v', Cup), grasp_name(Cup, top, G).
test(grasp_name_bowl_side, true(G == 'right-side')) :-
    v('Bowl_v', Bowl), grasp_name(Bowl, 'right-side', G).

test(hand_arm_from_class, true(A == right)) :-
    v('RightHand_v', H), hand_arm(H, A).
test(hand_arm_from_name, true(A == left)) :-
    v('LeftHand_9', H), hand_arm(H, A).
test(hand_arm_none, fail) :-
    hand_arm(none, _).
test(hand_arm_unknown, fail) :-
    v('Gripper_1', H), hand_arm(H, _).

%   The VR answers over the one demonstration. Grasp: the hand at
%   [1.1, 0.2, 1.1] is 0.165 m above the bowl: its top.
test(vr_grasp, true(Cs == [candidate(top, 1, demonstrations(1))])) :-
    k('Bowl', T), rk(Map),
    vr_answer(grasp, T, Map, pr2, [], Cs).
test(vr_arm, true(Cs == [candidate(right, 1, demonstrations(1))])) :-
    k('Bowl', T), rk(Map),
    vr_answer(arm, T, Map, pr2, [], Cs).
%   Perceiving: the re-anchored head [1.5, 1.3, 1.6] facing -x, on the
%   floor and 0.2 m back (the PR2's vr_base_offset): [1.7, 1.3, 0].
test(vr_base_for_perceiving, true((near([X, Y, Z], [1.7, 1.3, 0.0]), Tag == b_1))) :-
    k('Bowl', T), rk(Map),
    vr_answer(base_location_for_perceiving, T, Map, pr2, [], [candidate([X, Y, Z|_], 1, Tag)]).
%   Grasping: the head relative to the bowl ([0.8, 0, 0.665]) put at the
%   re-anchored bowl [0.65, 1.3, 0.935] gives [1.45, 1.3, 1.6], the base
%   [1.65, 1.3, 0]; that is 1.0 m from the bowl, moved to 0.70 m: [1.35, 1.3].
test(vr_base_for_grasping, true(near([X, Y, Z], [1.35, 1.3, 0.0]))) :-
    k('Bowl', T), rk(Map),
    vr_answer(base_location_for_grasping, T, Map, pr2, [], [candidate([X, Y, Z|_], 1, b_1)]).
%   With the perceived object_pose [0.5, 1.0, 0.935]: head [1.3, 1.0, 1.6],
%   base [1.5, 1.0], 1.0 m away, moved to 0.70 m: [1.2, 1.0].
test(vr_base_for_grasping_at_object_pose, true(near([X, Y], [1.2, 1.0]))) :-
    k('Bowl', T), rk(Map),
    vr_answer(base_location_for_grasping, T, Map, pr2, [object_pose([0.5, 1.0, 0.935, 0.0, 0.0, 0.0, 1.0])],
              [candidate([X, Y|_], 1, b_1)]).

:- end_tests(vr_transfer).
