/** <test> Tests of parameters.pl: the table read from parameters.json */

:- begin_tests(parameters).
:- use_module(parameters).

test(seven_in_order, true(Ps == [object_likely_location, base_location_for_perceiving,
                                 base_location_for_grasping, grasp, arm,
                                 object_placement_location, base_location_for_placing])) :-
    findall(P, parameter(P), Ps).
test(phases, true(Ph == [search, search, fetch, fetch, fetch, deliver, deliver])) :-
    findall(X, parameter(_, X, _, _), Ph).
test(robot_for_base_locations, true(Rs == [base_location_for_perceiving, base_location_for_grasping,
                                           base_location_for_placing])) :-
    findall(P, parameter(P, _, true, _), Rs).
test(summaries_are_strings, true) :-
    forall(parameter(_, _, _, S), string(S)).
test(unknown, fail) :-
    parameter(juggle).

:- end_tests(parameters).
