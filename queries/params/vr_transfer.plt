/** <test> Tests of the VR transfer rules over tests/data/facts/kitchen.pl

The expected numbers are worked out by hand from the fixture (its header
lists the maps, the demonstration and the pose samples). The PR2 has
grasp_distance(0.64, 0.70), arm_shift(0.10), footprint(0.66, 0.66); the
robot fit itself is tested in robot_fit.plt.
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

%   Unfitted (fit(none), the vr_raw ablation): the base stays where the
%   head puts it, [1.5, 1.0] 1.0 m from the object (footprint x
%   1.17..1.83, y 0.67..1.33: free).
test(vr_base_for_grasping_unfitted, true(near([X, Y], [1.5, 1.0]))) :-
    k('Bowl', T), rk(Map),
    vr_answer(base_location_for_grasping, T, Map, pr2,
              [fit(none), object_pose([0.5, 1.0, 0.935, 0.0, 0.0, 0.0, 1.0])], [candidate([X, Y|_], 1, b_1)]).

:- end_tests(vr_transfer).
