/** <test> Tests of the params.pl facade over tests/data/facts/kitchen.pl

The parameters over a kitchen made with the VR demonstrator are tested
in tests/queries/test_params.py; the rules have their tests beside their
modules in params/. Here: the facade's checks and one answer of each
parameter over the hand-made kitchen, worked out by hand in
params/vr_transfer.plt and params/placements.plt.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(kb_params).
:- use_module(params).

near(Xs, Ys) :- maplist([X, Y]>>(abs(X - Y) < 1.0e-9), Xs, Ys).
best(P, Opts, V) :- motion_parameter(P, bowl, [environment(rk)|Opts], [candidate(V, 1, _)|_]).

test(likely_location, true(near(P, [0.65, 1.3, 0.935, 0.0, 0.0, 0.0, 1.0]))) :-
    best(object_likely_location, [], P).
test(base_for_perceiving, true(near([X, Y], [1.7, 1.3]))) :-
    best(base_location_for_perceiving, [], [X, Y|_]).
test(base_for_grasping, true(near([X, Y], [1.35, 1.3]))) :-
    best(base_location_for_grasping, [], [X, Y|_]).
test(grasp, true(Cs == [candidate(top, 1, demonstrations(1))])) :-
    grasp(bowl, rk, Cs).
test(arm, true(Cs == [candidate(right, 1, demonstrations(1))])) :-
    arm(bowl, rk, Cs).
test(placement, true(near(P, [2.8, 1.06, 0.785, 0.0, 0.0, 0.0, 1.0]))) :-
    best(object_placement_location, [], P).
%   The head at release, [2.2, 0.1, 1.5] facing +x, is [-0.3, 0.1, 0.78]
%   in the VR table's -x side frame; in the robot table's ([2.6, 1.0,
%   0.75]) that is [2.3, 1.1, 1.53], the base 0.2 m back [2.1, 1.1]. It is
%   sqrt(0.7^2 + 0.04^2) = 0.70114 m from the placement [2.8, 1.06]:
%   moved to 0.70 m along the line, [2.8 - 0.7 * 0.7/0.70114,
%   1.06 + 0.04 * 0.7/0.70114] = [2.10114, 1.09994].
test(base_for_placing, true((abs(X - 2.10114) < 1.0e-5, abs(Y - 1.09994) < 1.0e-5))) :-
    best(base_location_for_placing, [], [X, Y|_]).
test(unknown_parameter, [error(existence_error(parameter, juggle))]) :-
    motion_parameter(juggle, bowl, [environment(rk)], _).
test(no_environment, [error(existence_error(option, environment))]) :-
    motion_parameter(grasp, bowl, [], _).
test(unknown_robot, [error(existence_error(robot, r2d2))]) :-
    motion_parameter(grasp, bowl, [environment(rk), robot(r2d2)], _).
test(unknown_source, [error(type_error(_, magic))]) :-
    motion_parameter(grasp, bowl, [environment(rk), source(magic)], _).
test(no_model, [error(existence_error(model, grasp-_))]) :-
    motion_parameter(grasp, bowl, [environment(rk), source(learned)], _).
test(kb_parameter_rows, true(PIs == [motion_parameter/4, object_likely_location/3,
                                     base_location_for_perceiving/4, base_location_for_grasping/4,
                                     grasp/3, arm/3, object_placement_location/3,
                                     base_location_for_placing/4, environment/1,
                                     environment_object/4, vr_demonstration/3])) :-
    findall(PI, kb_parameter(PI, _, _), PIs).
test(kb_parameter_modes, true(M == "base_location_for_placing(+ObjectType, +Environment, +Robot, -Candidates)")) :-
    kb_parameter(base_location_for_placing/4, M, _).
%   The engine sets the lookback through the facade.
test(default_lookback_through_the_facade, [cleanup(( retractall(kb_params:default_lookback(_)),
                                                     assertz(kb_params:default_lookback(0.1)) )),
                                           true(L == 0.25)]) :-
    retractall(kb_params:default_lookback(_)),
    assertz(kb_params:default_lookback(0.25)),
    demonstrations:default_lookback(L).

test(fit_checked, [error(type_error(oneof([robot, none]), tight))]) :-
    best(grasp, [fit(tight)], _).
%   Unfitted: the head's base 1.0 m from the bowl (params/vr_transfer.plt).
test(base_for_grasping_unfitted, true(near([X, Y], [1.65, 1.3]))) :-
    best(base_location_for_grasping, [fit(none)], [X, Y|_]).

:- end_tests(kb_params).
