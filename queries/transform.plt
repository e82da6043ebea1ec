/** <test> Tests of transform.pl: rigid transforms computed by hand

Run by tests/queries/test_plunit.py. Angles are multiples of 90 degrees
so that the expected values can be written down exactly.
*/

:- begin_tests(kb_transform).
:- use_module(transform).

s45(S) :- S is sqrt(0.5).
near(A, B) :- maplist([X, Y]>>(abs(X - Y) < 1.0e-9), A, B).

test(rotate_yaw90, true(near(V, [-2.0, 1.0, 3.0]))) :-
    s45(S), quaternion_rotate([0.0, 0.0, S, S], [1.0, 2.0, 3.0], V).
test(multiply_then_inverse_is_identity, true(near(P, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]))) :-
    s45(S), A = [1.0, 2.0, 3.0, 0.0, S, 0.0, S],
    pose_inverse(A, AI), pose_multiply(A, AI, P).
test(compose_table_cup, true(near(Cup2Map, [1.0, 2.5, 0.8, 0.0, 0.0, S, S]))) :-
    s45(S),
    % table at (1, 2, 0.75) turned by 90 degrees; the cup 0.5 m along the table's x axis, 5 cm up
    pose_multiply([1.0, 2.0, 0.75, 0.0, 0.0, S, S], [0.5, 0.0, 0.05, 0.0, 0.0, 0.0, 1.0], Cup2Map).
test(relative_undoes_compose, true(near(Rel, [0.5, 0.0, 0.05, 0.0, 0.0, 0.0, 1.0]))) :-
    s45(S),
    pose_relative([1.0, 2.0, 0.75, 0.0, 0.0, S, S], [1.0, 2.5, 0.8, 0.0, 0.0, S, S], Rel).
test(yaw_of_pitched_camera, true(abs(Y - pi/2) < 1.0e-9)) :-
    % turned 90 degrees, looking 30 degrees down: the heading is still 90 degrees
    s45(S), A is sin(pi/12), B is cos(pi/12),
    quaternion_multiply([0.0, 0.0, S, S], [0.0, A, 0.0, B], Q),
    quaternion_yaw(Q, Y).
test(yaw_quaternion_roundtrip, true(abs(Y - 2.0) < 1.0e-9)) :-
    yaw_quaternion(2.0, Q), quaternion_yaw(Q, Y).
test(faces, true(Fs == [top, bottom, front, back, 'left-side', 'right-side'])) :-
    maplist(face_of_vector, [[0,0,1], [0,0,-1], [-1,0.2,0], [1,0,0.3], [0,1,0], [0.1,-1,0.5]], Fs).
test(face_ties_go_to_x_then_y, true(Fs == [back, front, 'right-side', back, bottom])) :-
    maplist(face_of_vector, [[1,1,1], [-0.5,0.5,-0.5], [0.0,-1,1], [1,-0.0,-1], [0,-0.0,-2]], Fs).
test(face_of_zero_vector, error(domain_error(non_zero_vector, [0.0,-0.0,0.0]))) :-
    face_of_vector([0.0,-0.0,0.0], _).
test(scale_inside_box, true(U == 0.6)) :-
    scale_in_box(0.3, 0.6, 1.2, U).
test(scale_outside_keeps_distance_from_edge, true(abs(U + 1.6) < 1.0e-9)) :-
    % 0.4 m beyond the -x face of a box of half extent 0.3, now of half extent 1.2
    scale_in_box(-0.7, 0.3, 1.2, U).
test(reanchor_scaled_and_turned, true(near(P, [-1.6, 0.6, 0.955, 0.0, 0.0, S, S]))) :-
    s45(S),
    reanchor([2.0, 0.0, 0.45, 0.0, 0.0, 0.0, 1.0], [0.6, 1.2, 0.9],
             [-1.0, 0.5, 0.46, 0.0, 0.0, S, S], [0.6, 2.4, 0.92],
             [2.1, 0.3, 0.935, 0.0, 0.0, 0.0, 1.0], P).
test(base_from_head, true(near(B, [1.0, -0.2, 0.0, 0.0, 0.0, S, S]))) :-
    % head at (1, 0, 1.7) looking along +y: 0.2 m back is y = -0.2
    s45(S), base_from_head([1.0, 0.0, 1.7, 0.0, 0.0, S, S], 0.2, B).
test(box_side, true(Ss == ['-x', '+x', '+y', '-y'])) :-
    maplist([P, Sd]>>box_side(P, [0.8, 1.2, 0.75], Sd),
            [[-0.75, 0.1, 1.0], [0.5, 0.5, 0.0], [0.1, 0.9, 0.0], [0.3, -0.7, 0.0]], Ss).
test(side_frame_minus_x, true(near(F, [-0.4, 2.0, 0.75, 0.0, 0.0, 0.0, 1.0]))) :-
    side_frame([0.0, 2.0, 0.375, 0.0, 0.0, 0.0, 1.0], [0.8, 1.2, 0.75], '-x', F).
test(side_frame_plus_y_faces_minus_y, true(near(F, [1.0, -0.7, 0.72, 0.0, 0.0, M, S]))) :-
    s45(S), M is -S,
    side_frame([1.0, -1.5, 0.36, 0.0, 0.0, 0.0, 1.0], [1.0, 1.6, 0.72], '+y', F).
test(zero_quaternion, [error(domain_error(non_zero_quaternion, _))]) :-
    pose_inverse([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], _).

:- end_tests(kb_transform).
