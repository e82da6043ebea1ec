:- module(heuristics,
          [ heuristic_answer/6                  % +Param, +TypeIRI, +Map, +Robot, +Opts, -Candidates
          ]).
/** <module> Heuristics: hand-written rules over the environment

The answers of source(heuristics): poses sampled on the tops of
supporting surfaces, base poses on the robot's reach ring around a
target (facing it, collision-free), and the known grasps and arms in a
random order. With fit(robot) (the default) the robot fit of
robot_fit.pl applies to them as to the other sources: bases for
grasping and placing are fitted into the arm's reach window (and kept
if then free), placements are moved to where the arm reaches from the
nearest free table side; fit(none) gives the literature's plain
heuristics. The sampling is seeded by the seed(N) option (and by the
arm(A) and grasp(G) options when given), so that answers repeat.
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module(library(option)).
:- use_module(library(random)).
:- use_module('../transform', [pose_multiply/3, yaw_quaternion/2]).
:- use_module(robot_knowledge, [kr/2, type_iri/2, robot_property/2, type_model/4]).
:- use_module(environments, [env_surface/5]).
:- use_module(footprints, [base_pose_free/3]).
:- use_module(robot_fit, [query_fit/2, fit_base/8, placement_reach/5, within_reach/3]).
:- use_module(ranking, [first_n/3]).

seed_random(Param, TypeIRI, Map, Opts) :-
    option(seed(Seed), Opts, 0),
    must_be(integer, Seed),
    (   ( option(arm(A), Opts) ; option(grasp(_), Opts) )
    ->  option(arm(A), Opts, none),  % another arm or grasp: other samples
        option(grasp(G), Opts, none),
        term_hash(h(Param, TypeIRI, Map, Seed, A, G), H)
    ;   term_hash(h(Param, TypeIRI, Map, Seed), H)
    ),
    set_random(seed(H)).

%!  heuristic_answer(+Param, +TypeIRI, +Map, +Robot, +Opts, -Candidates) is det.
%
%   The ranked candidates of one parameter from the heuristics
%   (motion_parameter/4 with source(heuristics)); every candidate of one
%   answer has the same score.
heuristic_answer(object_likely_location, TypeIRI, Map, _, Opts, Cs) :-
    kr('HorizontalSupportingSurface', HSS),
    sample_on_surfaces(object_likely_location, TypeIRI, Map, HSS, 0.08, Opts, Cs).
heuristic_answer(object_placement_location, TypeIRI, Map, Robot, Opts, Cs) :-
    option(destination(DstName), Opts, 'DiningTable'),
    type_iri(DstName, DstClass),
    sample_on_surfaces(object_placement_location, TypeIRI, Map, DstClass, 0.10, Opts, Cs0),
    query_fit(Opts, Fit),
    placement_reach(Fit, Robot, Map, Opts, Reach),
    findall(candidate(P, S, E), ( member(candidate(P0, S, E), Cs0), within_reach(Reach, P0, P) ), Cs).
heuristic_answer(Param, TypeIRI, Map, Robot, Opts, Cs) :-
    base_target(Param, TargetParam, TargetOpt), !,
    (   option(TargetOpt, Opts)
    ->  arg(1, TargetOpt, T), must_be(list(number), T), Targets = [T]
    ;   heuristic_answer(TargetParam, TypeIRI, Map, Robot, Opts, TCs),
        findall(T, member(candidate(T, _, _), TCs), Targets)
    ),
    seed_random(Param, TypeIRI, Map, Opts),
    robot_property(Robot, reach(RMin, RMax)),
    robot_property(Robot, footprint(L, W)),
    option(samples(N), Opts, 10),
    Tries is 20 * N,
    base_fit(Param, Opts, Fit),
    findall(B, ( between(1, Tries, _),
                 random_member(T, Targets),
                 ring_pose(T, RMin, RMax, B0),
                 (   Fit == robot
                 ->  fit_base(robot, Robot, Map, Opts, T, B0, B, true)
                 ;   B = B0,
                     base_pose_free(Map, footprint(L, W), B)
                 ) ), Bs0),
    first_n(N, Bs0, Bs),
    length(Bs, K),
    findall(candidate(B, Score, heuristic), ( member(B, Bs), Score is 1 / max(K, 1) ), Cs).
heuristic_answer(grasp, TypeIRI, Map, _, Opts, Cs) :-
    seed_random(grasp, TypeIRI, Map, Opts),
    type_model(TypeIRI, _, Gs, _),
    random_permutation(Gs, Ps),
    length(Ps, N),
    findall(candidate(G, Score, heuristic), ( member(G, Ps), Score is 1 / N ), Cs).
heuristic_answer(arm, TypeIRI, Map, _, Opts, Cs) :-
    seed_random(arm, TypeIRI, Map, Opts),
    random_permutation([left, right], Ps),
    findall(candidate(A, 0.5, heuristic), member(A, Ps), Cs).

%   sample_on_surfaces(+Param, +TypeIRI, +Map, +Class, +Margin, +Opts, -Cs):
%   poses standing on the tops of random surfaces of Class, Margin metres
%   in from their edges.
sample_on_surfaces(Param, TypeIRI, Map, Class, Margin, Opts, Cs) :-
    seed_random(Param, TypeIRI, Map, Opts),
    type_model(TypeIRI, [_,_,OH], _, _),
    findall(S-P-D, env_surface(Map, Class, S, P, D), Surfaces),
    (   Surfaces == [] -> existence_error(supporting_surface, Class) ; true ),
    option(samples(N), Opts, 10),
    findall(candidate(Pose, Score, heuristic),
            ( between(1, N, _),
              random_member(_-SP-SD, Surfaces),
              point_on_top(SP, SD, Margin, OH, Pose),
              Score is 1 / N
            ), Cs).

%   base_fit(+Param, +Opts, -Fit): the fit of a base parameter's
%   samples: the query's for grasping and placing, `none` for perceiving
%   (the reach window is the arms').
base_fit(base_location_for_perceiving, _, none) :- !.
base_fit(_, Opts, Fit) :- query_fit(Opts, Fit).

%   Which targets a base location is sampled around: the given pose, or
%   the heuristic candidates of the parameter it serves.
base_target(base_location_for_perceiving, object_likely_location, object_pose(_)).
base_target(base_location_for_grasping, object_likely_location, object_pose(_)).
base_target(base_location_for_placing, object_placement_location, target_pose(_)).

point_on_top(SP, [D,W,H], Margin, OH, Pose) :-
    MX is max(D/2 - Margin, 0.0), MY is max(W/2 - Margin, 0.0),
    random_float_between(-MX, MX, X),
    random_float_between(-MY, MY, Y),
    Z is H/2 + OH/2,
    pose_multiply(SP, [X,Y,Z,0.0,0.0,0.0,1.0], Pose).

random_float_between(L, H, X) :-
    random(R),
    X is L + (H - L) * R.

%   A base pose on the reach ring around a target, facing it.
ring_pose([TX,TY|_], RMin, RMax, [X,Y,0.0|Q]) :-
    random_float_between(RMin, RMax, R),
    random_float_between(-pi, pi, A),
    X is TX + R*cos(A), Y is TY + R*sin(A),
    Yaw is atan2(TY - Y, TX - X),
    yaw_quaternion(Yaw, Q).
