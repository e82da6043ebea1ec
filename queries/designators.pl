:- module(kb_designators,
          [ object_likely_location/2,   % +ObjectType, -Pose
            location_grounding/2,       % +LocationDesignator, -Pose
            arm_to_use/1,               % -Arm
            grasp_pose/2,               % +ObjectType, -Grasp
            gripper_opening/2,          % +ObjectType, -Metres
            grasping_force/2,           % +ObjectType, -Newtons
            picking_trajectory/5,       % +ObjectType, +Arm, +Grasp, +ObjectPose, -Trajectory
            placing_location/2,         % +ObjectType, -Pose
            placing_trajectory/5,       % +ObjectType, +Arm, +Grasp, +PlacePose, -Trajectory
            action_grounding/2,         % +ActionDescription, -Parameters
            default_context/2           % ?Key, ?Value
          ]).
/** <module> The query names a general plan uses

A general pick-and-place plan asks short questions whose answers it
tries one after the other on failure (the self-specialisation
literature's interface): each predicate here is nondeterministic and
gives its answers best first. They answer in the default context
(default_context/2: the robot's environment, the robot body, the
parameter source); action_grounding/2 takes the context from an action
description instead.

Object and location descriptions are lists, as CRAM designators are:

    [an, object, [type, bowl], [pose, [X,Y,Z,QX,QY,QZ,QW]]]
    [a, location, [on, [an, object, [type, dining_table]]], [for, [an, object, [type, bowl]]]]
    [a, location, [visible_for, pr2], [object, [an, object, [type, bowl]]]]
    [a, location, [reachable_for, pr2], [object, [an, object, [type, bowl]]]]
    [a, location, [reachable_for, pr2], [location, <a location on ... for ...>]]

Type names are matched case-insensitively, with `_` and `-` ignored
(`dining_table` is knowrob:DiningTable).

Gripper poses of trajectories have the gripper's x axis along the
approach direction (into the object) and are in the map frame.
*/

:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(kb, [kb_resolve/2]).
:- use_module(params, [motion_parameter/4, type_model/4, handle_face/2]).
:- use_module(params/parameters, [parameter/1, parameter/4]).
:- use_module(transform).

:- multifile kb_facts:environment/2, kb_facts:sub/2.

%!  default_context(?Key, ?Value) is nondet.
%
%   The context of the plan-level questions: `environment` (the first
%   environment ingested on its own, by IRI order, i.e. the robot's
%   kitchen), `robot` (`pr2`) and `source` (`vr`).
default_context(environment, Env) :-
    (   setof(E, T^(kb_facts:environment(E, T)), [Env|_])
    ->  true
    ;   existence_error(environment, default)
    ).
default_context(robot, pr2).
default_context(source, vr).

context_options(Opts) :-
    default_context(environment, E),
    default_context(robot, R),
    default_context(source, S),
    Opts = [environment(E), robot(R), source(S)].

candidate_value(Param, Type, Extra, Value) :-
    context_options(Ctx),
    append(Extra, Ctx, Opts),
    type_name(Type, IRI),
    motion_parameter(Param, IRI, Opts, Cs),
    member(candidate(Value, _, _), Cs).

%!  object_likely_location(+ObjectType, -Pose) is nondet.
%
%   Where an object of the type likely is, best first.
object_likely_location(Type, Pose) :-
    candidate_value(object_likely_location, Type, [], Pose).

%!  placing_location(+ObjectType, -Pose) is nondet.
%
%   Where to put an object of the type, best first.
placing_location(Type, Pose) :-
    candidate_value(object_placement_location, Type, [], Pose).

%!  grasp_pose(+ObjectType, -Grasp) is nondet.
%
%   The grasps to try for the type, best first.
grasp_pose(Type, Grasp) :-
    candidate_value(grasp, Type, [], Grasp).

%!  arm_to_use(-Arm) is nondet.
%
%   The arms to try, best first, over the demonstrations with any
%   tableware.
arm_to_use(Arm) :-
    candidate_value(arm, 'http://knowrob.org/kb/knowrob.owl#Tableware', [], Arm).

%!  location_grounding(+LocationDesignator, -Pose) is nondet.
%
%   The poses a location description stands for, best first (see the
%   module doc for the forms).
%
%   @error domain_error(location_designator, D) for another form.
location_grounding(Desc, Pose) :-
    context_options(Ctx),
    location_parameter(Desc, Param, Type, Extra),
    append(Extra, Ctx, Opts0),
    override_robot(Extra, Opts0, Opts),
    motion_parameter(Param, Type, Opts, Cs),
    member(candidate(Pose, _, _), Cs).

override_robot(Extra, Opts0, Opts) :-
    (   memberchk(robot(R), Extra)
    ->  exclude(==(robot(pr2)), Opts0, Opts1), Opts = [robot(R)|Opts1]
    ;   Opts = Opts0
    ).

location_parameter(Desc, Param, Type, Extra) :-
    (   location_form(Desc, Param, Type, Extra)
    ->  true
    ;   domain_error(location_designator, Desc)
    ).

location_form([a, location|Props], object_placement_location, Type, [destination(Surf)]) :-
    memberchk([on, SurfDesc], Props),
    memberchk([for, ObjDesc], Props), !,
    object_type(SurfDesc, Surf),
    object_type(ObjDesc, Type).
location_form([a, location|Props], base_location_for_perceiving, Type, [robot(R)]) :-
    memberchk([visible_for, R], Props),
    memberchk([object, ObjDesc], Props), !,
    object_type(ObjDesc, Type).
location_form([a, location|Props], base_location_for_grasping, Type, [robot(R)|Pose]) :-
    memberchk([reachable_for, R], Props),
    memberchk([object, ObjDesc], Props), !,
    object_type(ObjDesc, Type),
    object_pose_option(ObjDesc, object_pose, Pose).
location_form([a, location|Props], base_location_for_placing, Type, [robot(R), destination(Surf)]) :-
    memberchk([reachable_for, R], Props),
    memberchk([location, Loc], Props),
    Loc = [a, location|LProps],
    memberchk([on, SurfDesc], LProps),
    memberchk([for, ObjDesc], LProps), !,
    object_type(SurfDesc, Surf),
    object_type(ObjDesc, Type).

object_type(Desc, IRI) :-
    (   Desc = [_, object|Props], memberchk([type, T], Props)
    ->  type_name(T, IRI)
    ;   domain_error(object_designator, Desc)
    ).

object_pose_option(Desc, Key, Opts) :-
    (   Desc = [_, object|Props], memberchk([pose, P], Props)
    ->  Opt =.. [Key, P], Opts = [Opt]
    ;   Opts = []
    ).

%   type_name(+Name, -ClassIRI): `dining_table`, `DiningTable`, `knowrob:'DiningTable'`.
type_name(Name, IRI) :-
    must_be(nonvar, Name),
    (   atom(Name), \+ sub_atom(Name, _, _, _, ':'),
        atomic_list_concat(Parts, '_', Name), atomic_list_concat(Parts, '', N1),
        atomic_list_concat(Parts1, '-', N1), atomic_list_concat(Parts1, '', N2),
        N2 \== Name
    ->  kb_resolve(N2, IRI)
    ;   kb_resolve(Name, IRI)
    ),
    (   kb_facts:sub(IRI, _) -> true ; existence_error(class, Name) ).

		 /*******************************
		 *       OBJECT KNOWLEDGE       *
		 *******************************/

knowledge(Type, Size, Force) :-
    type_name(Type, IRI),
    type_model(IRI, Size, _, Force).

%!  gripper_opening(+ObjectType, -Metres) is det.
%
%   How wide to open the gripper: the object's smaller horizontal extent
%   plus 2 cm, at most 0.10 m (a bowl or cup is held by its rim or wall).
gripper_opening(Type, M) :-
    knowledge(Type, [D,W,_], _),
    M is min(0.10, min(D, W) + 0.02).

%!  grasping_force(+ObjectType, -Newtons) is det.
grasping_force(Type, F) :-
    knowledge(Type, _, F).

%!  picking_trajectory(+ObjectType, +Arm, +Grasp, +ObjectPose, -Trajectory) is det.
%
%   Gripper poses `[PreGrasp, Grasp, Lift]` to pick an object at
%   ObjectPose with Grasp: 10 cm before the grasped face, at it, and
%   10 cm above the grasp.
%
%   @error domain_error(grasp, G) for a grasp the type does not have.
picking_trajectory(Type, Arm, Grasp, ObjPose, [Pre, At, Lift]) :-
    grasp_frames(Type, Arm, Grasp, ObjPose, At, Pre, Lift).

%!  placing_trajectory(+ObjectType, +Arm, +Grasp, +PlacePose, -Trajectory) is det.
%
%   Gripper poses `[Above, Place, Retreat]` to put an object held with
%   Grasp at PlacePose: 10 cm above, at it, and 10 cm back along the
%   approach.
placing_trajectory(Type, Arm, Grasp, PlacePose, [Above, At, Retreat]) :-
    grasp_frames(Type, Arm, Grasp, PlacePose, At, Retreat, Above).

%   grasp_frames(+Type, +Arm, +Grasp, +ObjPose, -At, -Back, -Up): the
%   gripper at the grasped face of an object at ObjPose, 10 cm back from
%   it along the approach, and 10 cm above At.
grasp_frames(Type, Arm, Grasp, ObjPose, At, Back, Up) :-
    must_be(oneof([left, right]), Arm),
    must_be(list(number), ObjPose),
    gripper_in_object(Type, Grasp, 0.0, AtRel),
    gripper_in_object(Type, Grasp, 0.10, BackRel),
    pose_multiply(ObjPose, AtRel, At),
    pose_multiply(ObjPose, BackRel, Back),
    At = [X,Y,Z|Q], UZ is Z + 0.10, Up = [X,Y,UZ|Q].

%   gripper_in_object(+Type, +Grasp, +Standoff, -Gripper2Object): the
%   gripper at the grasped face, Standoff metres out along its normal.
gripper_in_object(Type, Grasp, Standoff, [X,Y,Z|Q]) :-
    type_name(Type, IRI),
    type_model(IRI, [D,W,H], Gs, _),
    (   memberchk(Grasp, Gs) -> true ; domain_error(grasp, Grasp) ),
    face_of_grasp(Type, Grasp, Face),
    face_gripper(Face, [NX,NY,NZ], Q),
    % the top grasp takes a rim or handle 2 cm below the top; side grasps the wall
    Ext is abs(NX)*D/2 + abs(NY)*W/2 + abs(NZ)*H/2,
    Dist is Ext + Standoff - 0.02,
    X is NX*Dist, Y is NY*Dist, Z is NZ*Dist.

face_of_grasp(Type, handle, Face) :- !,
    type_name(Type, IRI),
    (   handle_face(C, F), kb_facts:sub(IRI, C)
    ->  Face = F
    ;   domain_error(grasp, handle)
    ).
face_of_grasp(_, G, G).

%   face_gripper(Face, Normal, Q): outward normal of the face and the
%   gripper orientation approaching against it (gripper x = -Normal).
face_gripper(top,          [0.0, 0.0, 1.0],  [0.0, 0.7071067811865476, 0.0, 0.7071067811865476]).
face_gripper(front,        [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]).
face_gripper(back,         [1.0, 0.0, 0.0],  [0.0, 0.0, 1.0, 0.0]).
face_gripper('left-side',  [0.0, 1.0, 0.0],  [0.0, 0.0, -0.7071067811865476, 0.7071067811865476]).
face_gripper('right-side', [0.0, -1.0, 0.0], [0.0, 0.0, 0.7071067811865476, 0.7071067811865476]).

		 /*******************************
		 *       ACTION GROUNDING       *
		 *******************************/

%!  action_grounding(+ActionDescription, -Parameters) is det.
%
%   The parameters of a searching, fetching, delivering or transporting
%   action description, e.g.
%
%       [an, action, [type, searching], [object, [an, object, [type, bowl]]]]
%
%   as `[[Parameter, Candidates], ...]` (motion_parameter/4's ranked
%   candidates): searching gives object_likely_location and
%   base_location_for_perceiving; fetching base_location_for_grasping,
%   grasp and arm; delivering object_placement_location and
%   base_location_for_placing; transporting all seven. The description
%   may add `[environment, E]`, `[robot, R]`, `[source, S]`, `[batch, B]`,
%   and the object description `[pose, P]`; a delivering or transporting
%   description may give `[target, [a, location, [on, SurfaceObject]]]`.
%
%   @error domain_error(action_designator, D) for another form.
action_grounding(Desc, Params) :-
    (   Desc = [_, action|Props], memberchk([type, Kind], Props),
        action_parameters(Kind, Names)
    ->  true
    ;   domain_error(action_designator, Desc)
    ),
    (   memberchk([object, ObjDesc], Props) -> true ; domain_error(action_designator, Desc) ),
    object_type(ObjDesc, Type),
    action_options(Props, ObjDesc, Opts),
    findall([Name, Cs], ( member(Name, Names), motion_parameter(Name, Type, Opts, Cs) ), Params).

%   action_parameters(?Kind, ?Parameters): the parameters an action of
%   Kind asks for, in the order of params/parameters.json: those of its
%   phase, all seven for transporting. Static facts, made when this file
%   loads.
action_phase(searching, search).
action_phase(fetching, fetch).
action_phase(delivering, deliver).

term_expansion(action_parameter_table, Clauses) :-
    findall(action_parameters(Kind, Names),
            ( action_phase(Kind, Phase), findall(N, parameter(N, Phase, _, _), Names) ),
            Clauses0),
    findall(N, parameter(N), All),
    append(Clauses0, [action_parameters(transporting, All)], Clauses).
action_parameter_table.

action_options(Props, ObjDesc, Opts) :-
    context_options(Ctx),
    findall(O, ( member([K, V], Props), action_option(K, V, O) ), Given0),
    object_pose_option(ObjDesc, object_pose, PoseOpt),
    append(Given0, PoseOpt, Given),
    append(Given, Ctx, Opts).       % option/2 takes the first: given ones win

action_option(environment, E, environment(E)).
action_option(robot, R, robot(R)).
action_option(source, S, source(S)).
action_option(batch, B, batch(B)).
action_option(target, [a, location|LProps], destination(Surf)) :-
    memberchk([on, SurfDesc], LProps),
    object_type(SurfDesc, Surf).
