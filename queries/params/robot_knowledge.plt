/** <test> Tests of robot_knowledge.pl over tests/data/facts/kitchen.pl */

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(robot_knowledge).
:- use_module(robot_knowledge).

test(robot_bodies, true(Rs == [boxy, pr2])) :-
    findall(R, robot_body(R, _), Rs0), msort(Rs0, Rs).
test(pr2_grasp_distance, true(W == grasp_distance(0.64, 0.70))) :-
    W = grasp_distance(_, _), robot_property(pr2, W).
test(boxy_footprint, true(F == footprint(0.84, 0.64))) :-
    F = footprint(_, _), robot_property(boxy, F).
test(pr2_vr_base_offset, true(O == 0.20)) :-
    robot_property(pr2, vr_base_offset(O)).
test(boxy_field_of_view, true(H-V == 60-45)) :-
    robot_property(boxy, field_of_view(H, V)).
test(pr2_park, true(Q == [0.3, 1.25, 0.0, -2.2, 0.0, -1.0, 0.0])) :-
    robot_property(pr2, park(Q)).
test(boxy_arms, true(As == [left, right])) :-
    robot_property(boxy, arms(As)).
test(properties_in_file_order, true(Ks == [urdf, footprint, vr_base_offset, reach, grasp_distance, arm_length,
                                          arm_shift, camera_height, max_perception_distance, field_of_view,
                                          torso_default, park, rest, arms, grasps])) :-
    robot_body(pr2, Ps), findall(K, ( member(P, Ps), functor(P, K, _) ), Ks).
test(missing_key_names_file_and_key,
     [error(existence_error(key, urdf), context(robot_body/2, robot_file(File, urdf)))]) :-
    body_file_text('{"name": "pr2"}', File).
test(bad_value_names_file_and_key,
     [error(type_error(pair, [0.66]), context(robot_body/2, robot_file(File, footprint)))]) :-
    body_file_text('{"name": "pr2", "urdf": "pr2.urdf", "footprint": [0.66]}', File).

body_file_text(Text, File) :-
    tmp_file_stream(text, File, Out),
    format(Out, '~w', [Text]), close(Out),
    robot_knowledge:body_file(File, pr2, _).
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
