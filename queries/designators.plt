/** <test> Tests of designators.pl that need no memory

The plan-level questions are tested over a hand-made kitchen in
tests/queries/test_params.py.
*/

:- begin_tests(kb_designators).
:- use_module(designators).
:- use_module(transform).

%   The gripper looks against the face it grasps: its x axis is minus the face's normal.
test(gripper_faces_the_face, true) :-
    forall(kb_designators:face_gripper(_, [NX,NY,NZ], Q),
           ( quaternion_rotate(Q, [1.0, 0.0, 0.0], [X,Y,Z]),
             abs(X + NX) < 1.0e-9, abs(Y + NY) < 1.0e-9, abs(Z + NZ) < 1.0e-9 )).
test(transporting_asks_all_seven, true(N == 7)) :-
    kb_designators:action_parameters(transporting, Ps), length(Ps, N).
test(unknown_action, [error(domain_error(action_designator, _))]) :-
    action_grounding([an, action, [type, juggling]], _).
test(bad_location, [error(domain_error(location_designator, _))]) :-
    kb_designators:location_parameter([a, location, [near, me]], _, _, _).

:- end_tests(kb_designators).
