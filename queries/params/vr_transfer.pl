:- module(vr_transfer,
          [ vr_answer/6,                        % +Param, +TypeIRI, +Map, +Robot, +Opts, -Candidates
            with_reference/6,                   % +Source, +Param, +TypeIRI, +Map, +Opts0, -Opts
            transfer_at_source/7,               % +Ep, +Obj, +T, +Src, +Map, +Actor, -Pose
            grasp_name/3,                       % +Obj, +Face, -Grasp
            hand_arm/2                          % +Hand, -Arm
          ]).
/** <module> The VR transfer rules: from a person's demonstration to the robot

The answers of source(vr): a pose is taken relative to the supporting
surface (the other party of a contact at grasp start) and re-anchored on
the robot environment's surface of the same class, scaled with the
surfaces' bounding boxes (reanchor/6); a base location is the head
(camera) pose projected to the floor, levelled and moved back by the
robot's base offset (base_from_head/3); bases for grasping and placing
and the placements then go through the robot fit (robot_fit.pl: into
the arm's reach with fit(robot), the default; as transferred with
fit(none), the `vr_raw` ablation); the grasp is the face of the object the wrist was at,
in the object's frame, at grasp start (grasp_name/3); the arm is the
hand that performed the grasp (hand_arm/2).
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module(library(option)).
:- use_module('../kb', [actor_pose/4]).
:- use_module('../transform').
:- use_module(robot_knowledge, [kr/2, type_iri/2, robot_property/2, handle_face/2]).
:- use_module(environments, [env_surface/5, object_dims/2, direct_class/2, surface_below/5]).
:- use_module(robot_fit, [query_fit/2, fit_base/8, placement_reach/5, within_reach/3]).
:- use_module(demonstrations, [vr_demo/3, head_actor/2, surface_pose/4]).
:- use_module(placements, [placement/4, placement_frame/5, placement_in_frames/6, target_vr_frame/2,
                           with_robot_frames/4, reference_type/2, pose_option/1]).
:- use_module(ranking, [rank_poses/2, rank_bases/4, rank_checked_bases/2, rank_names/2]).

:- multifile kb_facts:inst/2, kb_facts:sub/2.

%!  vr_answer(+Param, +TypeIRI, +Map, +Robot, +Opts, -Candidates) is det.
%
%   The ranked candidates of one parameter from the VR demonstrations
%   (motion_parameter/4 with source(vr)).
vr_answer(object_likely_location, TypeIRI, Map, _, Opts, Cs) :-
    findall(P-Tag,
            ( vr_demo(TypeIRI, Opts, demo(Ep, Tag, Obj, _, S, _, Src, _)),
              transfer_at_source(Ep, Obj, S, Src, Map, Obj, P)
            ), Pairs),
    rank_poses(Pairs, Cs).
vr_answer(base_location_for_perceiving, TypeIRI, Map, Robot, Opts, Cs) :-
    robot_property(Robot, vr_base_offset(Off)),
    findall(B-Tag,
            ( vr_demo(TypeIRI, Opts, demo(Ep, Tag, Obj, _, S, _, Src, _)),
              head_actor(Ep, Head),
              transfer_at_source(Ep, Obj, S, Src, Map, Head, H),
              base_from_head(H, Off, B)
            ), Pairs),
    rank_bases(Pairs, Map, Robot, Cs).
vr_answer(base_location_for_grasping, TypeIRI, Map, Robot, Opts, Cs) :-
    robot_property(Robot, vr_base_offset(Off)),
    findall(D, vr_demo(TypeIRI, Opts, D), Demos),
    object_surface_turns(Demos, Map, Opts, Turns),
    query_fit(Opts, Fit),
    findall((B-Tag)-Free,
            ( member(demo(Ep, Tag, Obj, _, S, _, Src, _), Demos),
              head_actor(Ep, Head),
              head_near_object(Ep, Obj, Head, S, Src, Map, Opts-Turns, H, Target),
              base_from_head(H, Off, B0),
              fit_base(Fit, Robot, Map, Opts, Target, B0, B, Free)
            ), Pairs),
    rank_checked_bases(Pairs, Cs).
vr_answer(grasp, TypeIRI, _, _, Opts, Cs) :-
    findall(G,
            ( vr_demo(TypeIRI, Opts, demo(Ep, _, Obj, Hand, S, _, _, _)),
              Hand \== none,
              actor_pose(Ep, Obj, S, OP),
              actor_pose(Ep, Hand, S, HP),
              pose_relative(OP, HP, [X,Y,Z|_]),
              face_of_vector([X,Y,Z], Face),
              grasp_name(Obj, Face, G)
            ), Gs),
    rank_names(Gs, Cs).
vr_answer(arm, TypeIRI, _, _, Opts, Cs) :-
    findall(A,
            ( vr_demo(TypeIRI, Opts, demo(_, _, _, Hand, _, _, _, _)),
              hand_arm(Hand, A)
            ), As),
    rank_names(As, Cs).
vr_answer(object_placement_location, TypeIRI, Map, Robot, Opts0, Cs) :-
    findall(Demo, vr_demo(TypeIRI, Opts0, Demo), Demos),
    with_robot_frames(Demos, Map, Opts0, Opts),
    query_fit(Opts, Fit),
    placement_reach(Fit, Robot, Map, Opts, Reach),
    findall(P-Tag,
            ( member(Demo, Demos),
              Demo = demo(_, Tag, _, _, _, _, _, _),
              placement(Demo, Map, Opts, P0),
              within_reach(Reach, P0, P)
            ), Pairs),
    rank_poses(Pairs, Cs).
vr_answer(base_location_for_placing, TypeIRI, Map, Robot, Opts0, Cs) :-
    robot_property(Robot, vr_base_offset(Off)),
    findall(Demo, vr_demo(TypeIRI, Opts0, Demo), Demos),
    with_robot_frames(Demos, Map, Opts0, Opts),
    query_fit(Opts, Fit),
    placement_reach(Fit, Robot, Map, Opts, Reach),
    findall((B-Tag)-Free,
            ( member(Demo, Demos),
              Demo = demo(Ep, Tag, _, _, _, E, _, _),
              head_actor(Ep, Head),
              (   option(target_frame(RobotFrame), Opts)
              ->  target_vr_frame(Demo, VrFrame),
                  option(target_pose(Target), Opts)
              ;   placement_frame(Demo, Map, Opts, VrFrame, RobotFrame),
                  placement_in_frames(Demo, Map, Opts, VrFrame, RobotFrame, Target0),
                  within_reach(Reach, Target0, Target)
              ),
              head_in_frame(Ep, Head, E, VrFrame, HRel),
              pose_multiply(RobotFrame, HRel, H),
              base_from_head(H, Off, B0),
              fit_base(Fit, Robot, Map, Opts, Target, B0, B, Free)
            ), Pairs),
    rank_checked_bases(Pairs, Cs).

%   head_in_frame(+Ep, +Head, +E, +VrFrame, -HRel): the head at E in a
%   frame of the VR episode (the same for every query: tabled).
:- table head_in_frame/5 as shared.
head_in_frame(Ep, Head, E, VrFrame, HRel) :-
    actor_pose(Ep, Head, E, H0),
    pose_relative(VrFrame, H0, HRel).

%!  with_reference(+Source, +Param, +TypeIRI, +Map, +Opts0, -Opts) is det.
%
%   Placements of objects other than the reference object (the bowl) are
%   relative to where the reference goes: the reference_pose option, else
%   the best VR placement of the reference, computed once per query.
with_reference(vr, Param, TypeIRI, Map, Opts, Opts1) :-
    ( Param == object_placement_location ; Param == base_location_for_placing ),
    \+ option(reference_pose(_), Opts),
    \+ option(target_pose(_), Opts),
    reference_type(Opts, RefIRI),
    \+ kb_facts:sub(TypeIRI, RefIRI), !,
    exclude(pose_option, Opts, Key),
    (   best_reference_placement(RefIRI, Map, Key, P)
    ->  Opts1 = [reference_pose(P)|Opts]
    ;   Opts1 = Opts
    ).

with_reference(_, _, _, _, Opts, Opts).

:- table best_reference_placement/4 as shared.
best_reference_placement(RefIRI, Map, Opts, P) :-
    vr_answer(object_placement_location, RefIRI, Map, pr2, Opts, [candidate(P, _, _)|_]).

		 /*******************************
		 *            RULES             *
		 *******************************/

%!  transfer_at_source(+Ep, +Obj, +T, +Src, +Map, +Actor, -Pose) is semidet.
%
%   Actor's pose at T re-anchored from the VR surface Src onto the map's surface
%   of the same class. The same for every query: tabled.
:- table transfer_at_source/7 as shared.
transfer_at_source(Ep, _Obj, T, Src, Map, Actor, Pose) :-
    direct_class(Src, Class),
    env_surface(Map, Class, _, RPose, RDims),
    surface_pose(Ep, Src, T, SPose),
    object_dims(Src, SDims),
    actor_pose(Ep, Actor, T, A),
    reanchor(SPose, SDims, RPose, RDims, A, Pose).

%   head_near_object: the head at grasp start placed relative to the
%   object, in the orientation of the supporting surface: onto the given
%   object_pose if any, else onto the object's re-anchored pose (Target,
%   the robot-side object position [X,Y,Z]). Turns: Class-Rotation of the
%   robot's surface under the object_pose per source class (computed once
%   per query by object_surface_turns/4).
head_near_object(Ep, Obj, Head, S, Src, Map, Opts-Turns, H, [RX,RY,RZ]) :-
    head_from_object(Ep, Obj, Head, S, Src, Class, HRel),
    (   option(object_pose([RX,RY,RZ|_]), Opts)
    ->  memberchk(Class-RSQ, Turns)
    ;   transfer_at_source(Ep, Obj, S, Src, Map, Obj, [RX,RY,RZ|_]),
        env_surface(Map, Class, _, [_,_,_|RSQ], _)
    ),
    pose_multiply([RX,RY,RZ|RSQ], HRel, H).

%   head_from_object(+Ep, +Obj, +Head, +S, +Src, -Class, -HRel): the head
%   at S relative to the object in the orientation of the surface Src (of
%   class Class) under it; the same for every query, so tabled.
:- table head_from_object/7 as shared.
head_from_object(Ep, Obj, Head, S, Src, Class, HRel) :-
    surface_pose(Ep, Src, S, [_,_,_|SQ]),
    actor_pose(Ep, Obj, S, [OX,OY,OZ|_]),
    actor_pose(Ep, Head, S, H0),
    direct_class(Src, Class),
    pose_relative([OX,OY,OZ|SQ], H0, HRel).

object_surface_turns(Demos, Map, Opts, Turns) :-
    (   option(object_pose(RObj), Opts)
    ->  must_be(list(number), RObj),
        findall(C, ( member(demo(_, _, _, _, _, _, Src, _), Demos), direct_class(Src, C) ), Cs0),
        sort(Cs0, Classes),
        findall(C-RSQ, ( member(C, Classes), surface_below(Map, RObj, C, [_,_,_|RSQ], _) ), Turns)
    ;   Turns = []
    ).

%!  grasp_name(+Obj, +Face, -Grasp) is det.
%
%   The grasp of Obj from Face: `handle` if its class has its handle
%   there (handle_face/2), else the face.
grasp_name(Obj, Face, G) :-
    (   direct_class(Obj, C0), handle_face(C, Face), kb_facts:sub(C0, C)
    ->  G = handle
    ;   G = Face
    ).

%!  hand_arm(+Hand, -Arm) is semidet.
%
%   The arm (`left`, `right`) of the hand that performed a grasp: from
%   its class (LeftHand, RightHand), else from its name; fails for
%   `none`.
hand_arm(Hand, Arm) :-
    Hand \== none,
    (   kr('LeftHand', L), kb_facts:inst(Hand, C), kb_facts:sub(C, L)
    ->  Arm = left
    ;   kr('RightHand', R), kb_facts:inst(Hand, C), kb_facts:sub(C, R)
    ->  Arm = right
    ;   downcase_atom(Hand, Lower),
        (   sub_atom(Lower, _, _, _, left) -> Arm = left
        ;   sub_atom(Lower, _, _, _, right) -> Arm = right
        )
    ).
