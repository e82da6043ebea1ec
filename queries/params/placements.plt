/** <test> Tests of placements.pl over tests/data/facts/kitchen.pl

The bowl is put 1 s after its release at [2.7, 0.05, 0.755] on the VR
table ([3.0, 0.0, 0.36], box 1.0 x 1.0 x 0.72); the person's head is
then at [2.2, 0.1, 1.5], on the table's -x side. Expected numbers are
worked out by hand in the comments.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(placements).
:- use_module(placements).
:- use_module(demonstrations, [vr_demonstration/3]).

rk('http://knowrob.org/kb/u_map.owl#SemanticMap_rk').
near(Xs, Ys) :- maplist([X, Y]>>(abs(X - Y) < 1.0e-9), Xs, Ys).
the_demo(D) :- vr_demonstration(bowl, [], D).

test(demonstrated_side_when_free, true(S == '-y')) :-
    mapped_side('-y', [0.4-'+x', 1.5-'-x', 0.2-'+y', 0.9-'-y'], S).
test(freest_side_otherwise, true(S == '-x')) :-
    mapped_side('+y', [0.4-'+x', 1.5-'-x', 0.2-'+y', 0.9-'-y'], S).
%   The head is 0.8 m before the table's centre along -x and 0.1 m along
%   y: relative to the half extents (0.5, 0.5) that is the -x side.
test(demo_side, true(S == '-x')) :-
    the_demo(D), demo_side(D, S).
%   The -x side frame of the VR table is at its edge on the top face,
%   [2.5, 0.0, 0.72], x into the table: the bowl is 0.2 m in, 0.05 m to
%   the left, 0.035 m up.
test(placement_in_side_frame, true(near(P, [0.2, 0.05, 0.035, 0.0, 0.0, 0.0, 1.0]))) :-
    the_demo(D), placement_in_side_frame(D, [], P).
%   On the robot's table ([3.0, 1.0, 0.375], box 0.8 x 1.2 x 0.75) the -x
%   side frame is [2.6, 1.0, 0.75]. The lateral offset scales with the
%   edge (0.05 * 0.6/0.5 = 0.06), depth and height are kept:
%   [2.8, 1.06, 0.785].
test(placement_on_the_robot_table, true(near(P, [2.8, 1.06, 0.785, 0.0, 0.0, 0.0, 1.0]))) :-
    the_demo(D), rk(Map), placement(D, Map, [side('-x')], P).
%   The free floor in front of the robot table's sides is 0.5, 1.5, 0.8
%   and 0.3 m (footprints.plt): the demonstrated -x side is free, so the
%   query's side is -x.
test(with_side_for_placements, true(Opts == [side('-x'), environment(rk)])) :-
    rk(Map), with_side(vr, object_placement_location, Map, [environment(rk)], Opts).
test(with_side_given, true(Opts == [side('+y')])) :-
    rk(Map), with_side(vr, object_placement_location, Map, [side('+y')], Opts).
test(with_side_other_parameter, true(Opts == [])) :-
    rk(Map), with_side(vr, grasp, Map, [], Opts).
test(reference_is_the_bowl, true(R == 'http://knowrob.org/kb/knowrob.owl#Bowl')) :-
    reference_type([], R).
test(pose_options, true(Os =@= [object_pose(_), target_pose(_), reference_pose(_)])) :-
    findall(O, pose_option(O), Os).

:- end_tests(placements).
