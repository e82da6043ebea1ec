/** <test> Tests of robot_knowledge.pl over tests/data/facts/kitchen.pl */

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(robot_knowledge).
:- use_module(robot_knowledge).

test(robot_bodies, true(Rs == [boxy, pr2])) :-
    findall(R, robot_body(R, _), Rs0), msort(Rs0, Rs).
test(pr2_arm_reach, true(W == arm_reach(0.64, 0.70))) :-
    W = arm_reach(_, _), robot_property(pr2, W).
test(boxy_footprint, true(F == footprint(0.42, 0.32))) :-
    F = footprint(_, _), robot_property(boxy, F).
test(unknown_robot, [error(existence_error(robot, r2d2))]) :-
    robot_property(r2d2, _).
test(grasps_of_the_cup, true(memberchk(handle, Gs))) :-
    object_grasps('Cup', Gs).
test(kr, true(I == 'http://knowrob.org/kb/knowrob.owl#Bowl')) :-
    kr('Bowl', I).
test(type_iri_by_name, true(I == 'http://knowrob.org/kb/knowrob.owl#Cup')) :-
    type_iri(cup, I).
test(type_iri_unknown, [error(existence_error(class, teapot))]) :-
    type_iri(teapot, _).
test(type_model_of_the_bowl, true(Size-Force == [0.16, 0.16, 0.07]-40)) :-
    kr('Bowl', T), type_model(T, Size, _, Force).
test(type_model_unknown, [error(existence_error(object_knowledge, T))]) :-
    kr('DiningTable', T), type_model(T, _, _, _).
test(cup_handle, true(F == 'right-side')) :-
    kr('Cup', C), handle_face(C, F).

:- end_tests(robot_knowledge).
