:- module(kb_params,
          [ environment/1,                      % ?Environment
            environment_object/4,               % ?Environment, ?Object, ?Class, ?Pose
            robot_body/2,                       % ?Robot, ?Properties
            vr_demonstration/3,                 % +ObjectType, +Options, -Demonstration
            motion_parameter/4,                 % +Parameter, +ObjectType, +Options, -Candidates
            object_likely_location/3,           % +ObjectType, +Environment, -Candidates
            object_likely_location/4,           % +ObjectType, +Environment, +Options, -Candidates
            base_location_for_perceiving/4,     % +ObjectType, +Environment, +Robot, -Candidates
            base_location_for_perceiving/5,     % ... +Options
            base_location_for_grasping/4,       % +ObjectType, +Environment, +Robot, -Candidates
            base_location_for_grasping/5,
            grasp/3,                            % +ObjectType, +Environment, -Candidates
            grasp/4,
            arm/3,                              % +ObjectType, +Environment, -Candidates
            arm/4,
            object_placement_location/3,        % +ObjectType, +Environment, -Candidates
            object_placement_location/4,
            base_location_for_placing/4,        % +ObjectType, +Environment, +Robot, -Candidates
            base_location_for_placing/5,
            object_grasps/2,                    % ?ObjectClass, ?Grasps
            object_model/4,                     % ?ObjectClass, ?Size, ?Grasps, ?Force
            type_model/4,                       % +TypeIRI, -Size, -Grasps, -Force
            handle_face/2,                      % ?ClassIRI, ?Face
            kb_parameter/3,                     % ?Parameter, ?Modes, ?Summary
            placement_in_side_frame/3           % +Demonstration, +Options, -Pose2Side
          ]).
/** <module> The seven motion parameters of mobile pick and place

A transporting action (search, fetch, deliver an object) leaves seven
parameters open: where the object likely is, where to stand to see it,
where to stand to grasp it, which grasp and which arm, where to put it
and where to stand to put it there. Each predicate here answers one of
them for an object type (subclasses included) in a robot's environment
(a semantic map in the memory), as a ranked list of candidates

    candidate(Value, Score, Evidence)

best first, so that the robot can retry the next one after a failure.
Value is a pose `[X,Y,Z,QX,QY,QZ,QW]` in the environment's map (metres,
quaternion x-y-z-w) or a name (`top`, `left`); Score is in (0,1];
Evidence is the episode tag a candidate comes from, `demonstrations(N)`
for counts over N demonstrations, or `heuristic`.

Options (all optional):

  * source(S): `vr` (default: from the VR demonstrations in the memory),
    `heuristics` (hand-written rules over the environment), or `learned`
    (answered by a model registered through learned:learned_answer/4,
    params/learned.pl).
  * fit(F): `robot` (default) or `none`: whether the robot fit
    (params/robot_fit.pl) applies the robot's body to the candidates:
    bases for grasping and placing moved into the arm's measured reach
    window, stood aside for the arm, shifted off furniture; placements
    moved to where the arm reaches from the table edge. It applies alike
    to the heuristics and the VR answers; `none` gives the literature's
    plain heuristics and the VR transfer unfitted (`vr_raw`). The
    learned models' bases are only checked for collisions with either
    fit: they are learned from fitted runs (fitting them again would
    stand them aside twice).
  * batch(B): only VR episodes whose tag starts with `B_` (LikeReal, 3Var, ...).
  * object_pose(P): the object's actual pose (fetching), for base
    locations relative to it.
  * target_pose(P): the pose the object is to be put at (delivering).
  * reference_pose(P): where the reference object (the bowl) was put;
    placements of other objects are relative to it.
  * reference(Type): the reference object's type (default `Bowl`).
  * base_pose(P): where the robot stands now; arm(A), grasp(G): the arm
    and grasp it will use or holds the object with. The learned models
    condition on them; the other sources ignore them.
  * side(S): the table side the person sits at (`'+x'`, `'-x'`, `'+y'`,
    `'-y'` in the table's frame); default as demonstrated when that side
    is free, else the freest side.
  * destination(Class): the class of the destination surface (default
    `DiningTable`): the table-setting context keeps only demonstrations
    that put the object on such a surface.
  * seed(N): seed of the heuristics' sampling (default 0); samples(N):
    how many heuristic candidates (default 10).
  * lookback(Seconds): how long a contact may end before a grasp starts
    and still give the supporting surface (default: the KB_CONTACT_LOOKBACK
    setting, 0.1 s).

The rules (from VR, following the literature):

  * a pose is taken relative to the supporting surface (the other party
    of a contact at grasp start) and re-anchored on the robot
    environment's surface of the same class, scaled with the surfaces'
    bounding boxes (reanchor/6);
  * a base location is the head (camera) pose projected to the floor,
    levelled and moved back by the robot's one constant offset
    (base_from_head/3);
  * the grasp is the face of the object the wrist was at, in the object's
    frame, at grasp start; the arm is the hand that performed the grasp;
  * a placement is relative to the destination surface's edge where the
    person stood (the reference object) or to the reference object
    (everything else).

The predicates live in params/, one concern per module: robot_knowledge
(robot bodies, object models, handle faces), environments (maps,
surfaces), footprints (free base poses), robot_fit (the robot's body
applied to any source's candidates), demonstrations (VR grasps and
their contact surfaces), vr_transfer (the rules above), placements
(table sides and frames), ranking, heuristics and learned; parameters
reads the list of the seven from params/parameters.json. This module is
the facade the rest of the code calls.
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module(library(option)).
:- use_module(params/parameters, [parameter/1, parameter/4]).
:- use_module(params/robot_knowledge, [type_iri/2, robot_body/2, robot_property/2, object_model/4,
                                       object_grasps/2, type_model/4, handle_face/2]).
:- use_module(params/environments, [environment/1, environment_object/4, env_map/2]).
:- use_module(params/footprints, [base_pose_free/3]).       % for callers: kb_params:base_pose_free/3
:- use_module(params/demonstrations, [vr_demonstration/3, default_lookback/1]).
:- use_module(params/placements, [with_side/5, placement_in_side_frame/3]).
:- use_module(params/vr_transfer, [vr_answer/6, with_reference/6]).
:- use_module(params/heuristics, [heuristic_answer/6]).
:- use_module(params/learned, [learned_answer/4]).
:- use_module(params/robot_fit, [query_fit/2]).

		 /*******************************
		 *      THE SEVEN PARAMETERS    *
		 *******************************/

%!  motion_parameter(+Parameter, +ObjectType, +Options, -Candidates) is det.
%
%   The ranked candidates of one of the seven parameters:
%   `object_likely_location`, `base_location_for_perceiving`,
%   `base_location_for_grasping`, `grasp`, `arm`,
%   `object_placement_location`, `base_location_for_placing`. Options
%   must give environment(Env) and, for base locations, robot(Robot)
%   (default `pr2`); the others are described in the module doc.
%
%   @error existence_error(parameter, P) for an unknown parameter.
%   @error existence_error(environment, E), existence_error(robot, R),
%          existence_error(class, T) for unknown names.
motion_parameter(Param, Type, Opts, Candidates) :-
    must_be(list, Opts),
    (   parameter(Param)
    ->  true
    ;   existence_error(parameter, Param)
    ),
    type_iri(Type, TypeIRI),
    (   option(environment(EnvName), Opts)
    ->  env_map(EnvName, Map)
    ;   throw(error(existence_error(option, environment), motion_parameter/4))
    ),
    option(robot(Robot), Opts, pr2),
    robot_property(Robot, vr_base_offset(_)),
    option(source(Source), Opts, vr),
    must_be(oneof([vr, heuristics, learned, auto]), Source),
    query_fit(Opts, _),
    with_side(Source, Param, Map, Opts, Opts1),
    with_reference(Source, Param, TypeIRI, Map, Opts1, Opts2),
    answer(Source, Param, TypeIRI, Map, Robot, Opts2, Candidates).

answer(learned, Param, TypeIRI, Map, Robot, Opts, Cs) :- !,
    (   learned_answer(Param, TypeIRI, [map(Map), robot(Robot)|Opts], Cs0)
    ->  Cs = Cs0
    ;   throw(error(existence_error(model, Param-TypeIRI), motion_parameter/4))
    ).
answer(auto, Param, TypeIRI, Map, Robot, Opts, Cs) :- !,
    (   learned_answer(Param, TypeIRI, [map(Map), robot(Robot)|Opts], Cs0)
    ->  Cs = Cs0
    ;   answer(heuristics, Param, TypeIRI, Map, Robot, Opts, Cs)
    ).
answer(vr, Param, TypeIRI, Map, Robot, Opts, Cs) :-
    vr_answer(Param, TypeIRI, Map, Robot, Opts, Cs).
answer(heuristics, Param, TypeIRI, Map, Robot, Opts, Cs) :-
    heuristic_answer(Param, TypeIRI, Map, Robot, Opts, Cs).

%   The user-level forms: environment (and robot) as arguments.
object_likely_location(T, Env, Cs) :- object_likely_location(T, Env, [], Cs).
object_likely_location(T, Env, Opts, Cs) :-
    motion_parameter(object_likely_location, T, [environment(Env)|Opts], Cs).
base_location_for_perceiving(T, Env, R, Cs) :- base_location_for_perceiving(T, Env, R, [], Cs).
base_location_for_perceiving(T, Env, R, Opts, Cs) :-
    motion_parameter(base_location_for_perceiving, T, [environment(Env), robot(R)|Opts], Cs).
base_location_for_grasping(T, Env, R, Cs) :- base_location_for_grasping(T, Env, R, [], Cs).
base_location_for_grasping(T, Env, R, Opts, Cs) :-
    motion_parameter(base_location_for_grasping, T, [environment(Env), robot(R)|Opts], Cs).
grasp(T, Env, Cs) :- grasp(T, Env, [], Cs).
grasp(T, Env, Opts, Cs) :-
    motion_parameter(grasp, T, [environment(Env)|Opts], Cs).
arm(T, Env, Cs) :- arm(T, Env, [], Cs).
arm(T, Env, Opts, Cs) :-
    motion_parameter(arm, T, [environment(Env)|Opts], Cs).
object_placement_location(T, Env, Cs) :- object_placement_location(T, Env, [], Cs).
object_placement_location(T, Env, Opts, Cs) :-
    motion_parameter(object_placement_location, T, [environment(Env)|Opts], Cs).
base_location_for_placing(T, Env, R, Cs) :- base_location_for_placing(T, Env, R, [], Cs).
base_location_for_placing(T, Env, R, Opts, Cs) :-
    motion_parameter(base_location_for_placing, T, [environment(Env), robot(R)|Opts], Cs).

		 /*******************************
		 *        DOCUMENTATION         *
		 *******************************/

%   The seven per-parameter rows of kb_parameter/3 come from
%   params/parameters.json (parameter/4), between motion_parameter/4 and
%   the environment predicates.
term_expansion(parameter_predicates, Clauses) :-
    findall(kb_parameter(Name/Arity, Modes, Summary),
            ( parameter(Name, _, Robot, Summary),
              (   Robot == true
              ->  Arity = 4, RobotArg = "+Robot, "
              ;   Arity = 3, RobotArg = ""
              ),
              format(string(Modes), "~w(+ObjectType, +Environment, ~w-Candidates)", [Name, RobotArg]) ),
            Clauses).

%!  kb_parameter(?PI, ?Modes, ?Summary) is nondet.
%
%   The motion-parameter predicates with their modes and a one-line summary.
kb_parameter(motion_parameter/4, "motion_parameter(+Parameter, +ObjectType, +Options, -Candidates)", "Ranked candidates of one of the seven parameters (Options: environment, robot, source, fit, batch, ...).").
parameter_predicates.
kb_parameter(environment/1, "environment(?Environment)", "A semantic map in the memory (robot kitchens, VR kitchens).").
kb_parameter(environment_object/4, "environment_object(?Environment, ?Object, ?Class, ?Pose)", "An object of a map with its class and pose.").
kb_parameter(vr_demonstration/3, "vr_demonstration(+ObjectType, +Options, -Demo)", "A VR grasp with its source and destination surfaces.").
