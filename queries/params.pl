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
    (answered by a model registered through kb_params:learned_answer/4).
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
*/

:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(option)).
:- use_module(library(pairs)).
:- use_module(library(random)).
:- use_module(library(assoc)).
:- use_module(library(aggregate)).
:- use_module(library(http/json)).
:- use_module(kb, [kb_resolve/2, actor_pose/4]).
:- use_module(transform).

:- multifile kb_facts:episode/2, kb_facts:environment/2, kb_facts:map_object/4, kb_facts:event/4,
    kb_facts:inst/2, kb_facts:triple/3, kb_facts:track/3, kb_facts:dims/4, kb_facts:sub/2,
    kb_facts:subprop/2.

%!  learned_answer(+Parameter, +TypeIRI, +Options, -Candidates) is semidet.
%
%   Hook for models trained on the robot's experience (learners/): fails
%   when no model answers.
:- multifile learned_answer/4.
:- dynamic learned_answer/4.

%   The models of `kb learn` answer through the engine's handler
%   (queries/_learned.py, user:kb_learned_call/2, a JSON question and
%   answer): grasps ranked by the grasp model; base locations drawn from
%   the success distribution, the ones whose footprint collides dropped.
learned_answer(Param, TypeIRI, Opts, Cs) :-
    memberchk(Param, [grasp, base_location_for_grasping, base_location_for_placing]),
    current_predicate(user:kb_learned_call/2),
    option(map(Map), Opts),
    option(robot(Robot), Opts),
    learned_request(Param, TypeIRI, Robot, Opts, Request),
    user:kb_learned_call(Request, Answer),
    atom_json_dict(Answer, Json, [value_string_as(atom)]),
    (   is_dict(Json), get_dict(error, Json, Message)
    ->  throw(error(model_error(Message), learned_answer/4))
    ;   true
    ),
    learned_candidates(Param, Map, Robot, Opts, Json, Cs),
    Cs \== [].

learned_request(Param, TypeIRI, Robot, Opts, Text) :-
    atom_concat('http://knowrob.org/kb/knowrob.owl#', Local, TypeIRI),
    downcase_atom(Local, Type),
    robot_property(Robot, reach(RMin, RMax)),
    type_model(TypeIRI, _, Grasps, _),
    option(seed(Seed), Opts, 0),
    option(samples(N), Opts, 10),
    findall(K-V, ( member(K, [object_pose, target_pose, base_pose, arm, grasp]),
                   O =.. [K, V], option(O, Opts) ), Given),
    dict_pairs(Request, json, [parameter-Param, type-Type, robot-Robot, reach-[RMin, RMax],
                               grasps-Grasps, seed-Seed, samples-N|Given]),
    with_output_to(string(Text), json_write_dict(current_output, Request, [width(0)])).

learned_candidates(grasp, _, _, _, Json, Cs) :- !,
    findall(candidate(G, S, E), ( member(D, Json), learned_item(D, G, S, E) ), Cs).
learned_candidates(_, Map, Robot, Opts, Json, Cs) :-
    robot_property(Robot, footprint(HL, HW)),
    option(samples(N), Opts, 10),
    findall(candidate(P, S, E), ( member(D, Json), learned_item(D, P, S, E),
                                  base_pose_free(Map, footprint(HL, HW), P) ), Free),
    first_n(N, Free, Cs).

learned_item(D, Value, Score, Evidence) :-
    get_dict(value, D, Value),
    get_dict(score, D, Score),
    get_dict(evidence, D, Evidence).

%!  contact_lookback(-Seconds) is det.
%
%   The default lookback; the engine sets it from the settings.
:- dynamic default_lookback/1.
default_lookback(0.1).

kr(Local, IRI) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', Local, IRI).

		 /*******************************
		 *            ROBOTS            *
		 *******************************/

%!  robot_body(?Robot, ?Properties) is nondet.
%
%   The robot bodies the parameters know. Properties:
%   `base_offset(M)` (how far the base stands back from a person's
%   projected head, the one per-robot constant of the VR rules),
%   `reach(Min, Max)` (the heuristics' ring of base-to-target distances),
%   `arm_reach(Min, Max)` (the base-to-target distances, metres, at which
%   the arms grasp and place over a counter: bases for grasping and placing
%   transferred from VR are moved along the line to the target into this
%   window; bench/bench_reach.py measures it),
%   `arm_shift(M)` (how far aside of the target a base for grasping or
%   placing with a given arm stands, so that the target is in front of
%   that arm: bench/bench_reach.py finds it helps the PR2, not Boxy),
%   `footprint(HalfLength, HalfWidth)` (the base's rectangle, for collision
%   checks of base poses). sim/robots.py has the same offsets, rings and
%   footprints; arm_reach is measured on its bodies, not declared there.
robot_body(pr2,  [base_offset(0.20), reach(0.45, 0.85), arm_reach(0.64, 0.70), arm_shift(0.10),
                  footprint(0.33, 0.33)]).
robot_body(boxy, [base_offset(0.30), reach(0.50, 0.75), arm_reach(0.68, 0.76), arm_shift(0.0),
                  footprint(0.42, 0.32)]).

robot_property(Robot, Prop) :-
    (   robot_body(Robot, Props)
    ->  memberchk(Prop, Props)
    ;   existence_error(robot, Robot)
    ).

		 /*******************************
		 *         ENVIRONMENTS         *
		 *******************************/

%!  environment(?Environment) is nondet.
%
%   Environment is a semantic map in the memory: the maps ingested on
%   their own (the robot's kitchens) and the maps of the VR episodes.
%   Each is returned once, as its map IRI.
environment(Env) :-
    (   nonvar(Env)
    ->  env_map(Env, Map), Env0 = Map
    ;   true
    ),
    distinct(Env0, kb_facts:map_object(_, Env0, _, _)),
    Env = Env0.

%!  environment_object(?Environment, ?Object, ?Class, ?Pose) is nondet.
%
%   Object of direct Class stands at Pose in the map of Environment.
environment_object(Env, Obj, Class, Pose) :-
    (   nonvar(Env) -> env_map(Env, Map) ; true ),
    distinct(Map-Obj, kb_facts:map_object(_, Map, Obj, _)),
    once(kb_facts:map_object(_, Map, Obj, Pose)),
    once(kb_facts:inst(Obj, Class)),
    ( var(Env) -> Env = Map ; true ).

%   env_map(+Name, -MapIRI): a map IRI, an environment's tag, or a VR
%   episode (its map).
env_map(Name, Map) :-
    must_be(nonvar, Name),
    kb_resolve(Name, I),
    (   kb_facts:map_object(_, I, _, _)
    ->  Map = I
    ;   kb_facts:episode(I, _), kb_facts:map_object(I, M, _, _)
    ->  Map = M
    ;   existence_error(environment, Name)
    ).

%   env_surface(+Map, +Class, -Surface, -Pose, -Dims): a supporting
%   surface of Class or a subclass of it in the map.
env_surface(Map, Class, S, Pose, Dims) :-
    env_surfaces(Map, Class, Surfaces),
    member(s(S, Pose, Dims), Surfaces).

:- table env_surfaces/3 as shared.
env_surfaces(Map, Class, Surfaces) :-
    findall(s(S, Pose, Dims),
            ( distinct(S, kb_facts:map_object(_, Map, S, _)),
              once(( kb_facts:inst(S, C), kb_facts:sub(C, Class) )),
              once(kb_facts:map_object(_, Map, S, Pose)),
              object_dims(S, Dims) ), Surfaces).

object_dims(O, [D,W,H]) :- once(kb_facts:dims(O, D, W, H)).

%   The boxes a robot base must not overlap: all furniture but the floor.
obstacle(Map, O, Pose, Dims) :-
    kr('Floor', Floor),
    distinct(O, kb_facts:map_object(_, Map, O, _)),
    \+ ( kb_facts:inst(O, C), kb_facts:sub(C, Floor) ),
    once(kb_facts:map_object(_, Map, O, Pose)),
    object_dims(O, Dims).

%   room(+Map, -Xmin, -Ymin, -Xmax, -Ymax): the floor's rectangle, if the
%   map has a floor.
room(Map, X0, Y0, X1, Y1) :-
    kr('Floor', Floor),
    kb_facts:map_object(_, Map, F, [X,Y|_]),
    kb_facts:inst(F, C), kb_facts:sub(C, Floor), !,
    object_dims(F, [D,W,_]),
    X0 is X - D/2, X1 is X + D/2, Y0 is Y - W/2, Y1 is Y + W/2.

%!  base_pose_free(+Map, +Footprint, +Pose) is semidet.
%
%   A robot base whose rectangle Footprint = `footprint(HalfLength,
%   HalfWidth)` stands at Pose (its yaw counts) inside the room and
%   overlaps no obstacle's box (separating-axis test on the floor plan).
base_pose_free(Map, footprint(HL, HW), [X,Y,_|Q]) :-
    map_obstacles(Map, Room, Boxes),
    quaternion_yaw(Q, Yaw),
    rectangle(X, Y, Yaw, HL, HW, Robot),
    (   Room = room(X0, Y0, X1, Y1)
    ->  forall(member(CX-CY, Robot), ( CX >= X0, CX =< X1, CY >= Y0, CY =< Y1 ))
    ;   true
    ),
    R is sqrt(HL*HL + HW*HW),
    \+ ( member(box(Box, OYaw, BX, BY, BR), Boxes),
         % circles around both rectangles first: most obstacles are far away
         (X - BX)**2 + (Y - BY)**2 < (R + BR)**2,
         rectangles_overlap(Robot, Yaw, Box, OYaw) ).

%   map_obstacles(+Map, -Room, -Boxes): the floor rectangle (or `none`)
%   and the obstacles' floor-plan rectangles `box(Corners, Yaw, X, Y,
%   Radius)`; tabled, so computed once per map and fact load.
:- table map_obstacles/3 as shared.
map_obstacles(Map, Room, Boxes) :-
    (   room(Map, X0, Y0, X1, Y1) -> Room = room(X0, Y0, X1, Y1) ; Room = none ),
    findall(box(Box, OYaw, OX, OY, BR),
            ( obstacle(Map, _, [OX,OY,_|OQ], [D,W,_]),
              quaternion_yaw(OQ, OYaw),
              HD is D/2, HWo is W/2,
              BR is sqrt(HD*HD + HWo*HWo),
              rectangle(OX, OY, OYaw, HD, HWo, Box) ), Boxes).

%   rectangle(+X, +Y, +Yaw, +HalfLength, +HalfWidth, -Corners)
rectangle(X, Y, Yaw, HL, HW, [X1-Y1, X2-Y2, X3-Y3, X4-Y4]) :-
    C is cos(Yaw), S is sin(Yaw),
    AX is C*HL, AY is S*HL,        % half length along the heading
    BX is -S*HW, BY is C*HW,       % half width across it
    X1 is X + AX + BX, Y1 is Y + AY + BY,
    X2 is X - AX + BX, Y2 is Y - AY + BY,
    X3 is X - AX - BX, Y3 is Y - AY - BY,
    X4 is X + AX - BX, Y4 is Y + AY - BY.

%   Two rectangles overlap unless their projections on one of the four
%   edge normals are apart.
rectangles_overlap(A, YawA, B, YawB) :-
    YawA2 is YawA + pi/2, YawB2 is YawB + pi/2,
    \+ ( member(Axis, [YawA, YawA2, YawB, YawB2]),
         projection(A, Axis, MinA, MaxA),
         projection(B, Axis, MinB, MaxB),
         ( MaxA =< MinB ; MaxB =< MinA ) ).

projection([X1-Y1, X2-Y2, X3-Y3, X4-Y4], Axis, Min, Max) :-
    C is cos(Axis), S is sin(Axis),
    P1 is X1*C + Y1*S, P2 is X2*C + Y2*S, P3 is X3*C + Y3*S, P4 is X4*C + Y4*S,
    Min is min(min(P1, P2), min(P3, P4)),
    Max is max(max(P1, P2), max(P3, P4)).

		 /*******************************
		 *        DEMONSTRATIONS        *
		 *******************************/

%!  vr_demonstration(+ObjectType, +Options, -Demonstration) is nondet.
%
%   A VR grasp of an object of ObjectType (or a subclass) in the
%   table-setting context:
%
%       demo(Episode, Tag, Object, Hand, Start, End, Source, Destination)
%
%   Source is the supporting surface in contact with the object at the
%   grasp's Start (a contact that ended up to the lookback before Start
%   counts), Destination the one in contact at End + 1 s (the person may
%   drop the object); Destination must be of the destination class.
%   Hand is the performing hand or `none`. Options as in the module doc.
vr_demonstration(Type, Opts, Demo) :-
    type_iri(Type, TypeIRI),
    vr_demo(TypeIRI, Opts, Demo).

vr_demo(TypeIRI, Opts, Demo) :-
    option(destination(DstName), Opts, 'DiningTable'),
    type_iri(DstName, DstClass),
    lookback(Opts, L),
    batch_prefix(Opts, Prefix),
    vr_demos(TypeIRI, DstClass, L, Prefix, Demos),
    member(Demo, Demos).

%   vr_demos(+TypeIRI, +DstClass, +Lookback, +Prefix, -Demos): all of
%   them, in the order found. They change only with the VR episodes and
%   maps (the engine abolishes the tables then, not when a robot episode
%   comes, whose objects and actions would otherwise be searched through
%   on every question): tabled.
:- table vr_demos/5 as shared.
vr_demos(TypeIRI, DstClass, L, Prefix, Demos) :-
    findall(D, vr_demo_(TypeIRI, DstClass, L, Prefix, D), Demos).

vr_demo_(TypeIRI, DstClass, L, Prefix, demo(Ep, Tag, Obj, Hand, S, E, Src, Dst)) :-
    kr('GraspingSomething', Grasp),
    kr('objectActedOn', ActedOn),
    kr('HorizontalSupportingSurface', Surface),
    distinct(Obj, ( kb_facts:sub(D, TypeIRI), kb_facts:inst(Obj, D) )),
    kb_facts:subprop(P0, ActedOn),
    kb_facts:triple(Ev, P0, Obj),
    kb_facts:event(Ep, Ev, S, E),
    kb_facts:episode(Ep, Tag),
    tag_in_batch(Prefix, Tag),
    once(( kb_facts:inst(Ev, EC), kb_facts:sub(EC, Grasp) )),
    contact_surface(Ep, Obj, Surface, S, L, 0.0, Src),
    TD is E + 1.0,
    contact_surface(Ep, Obj, Surface, TD, 0.0, 0.0, Dst),
    once(( kb_facts:inst(Dst, DC), kb_facts:sub(DC, DstClass) )),
    performer(Ev, Hand).

%   contact_surface(+Ep, +Obj, +Class, +T, +Before, +After, -Surface): the
%   surface of Class in contact with Obj at T, where the contact may have
%   ended up to Before seconds earlier; of several, the one whose contact
%   lasts longest past T.
contact_surface(Ep, Obj, Class, T, Before, _After, Surface) :-
    kr(inContact, InContact),
    findall(TE-Sf,
            ( kb_facts:subprop(P0, InContact),
              kb_facts:triple(Touch, P0, Obj),
              kb_facts:event(Ep, Touch, TS, TE),
              TS =< T, T =< TE + Before,
              kb_facts:subprop(P1, InContact),
              kb_facts:triple(Touch, P1, Sf),
              Sf \== Obj,
              once(( kb_facts:inst(Sf, SC), kb_facts:sub(SC, Class) ))
            ), Pairs),
    Pairs \== [],
    max_member(_-Surface, Pairs).

performer(Ev, Hand) :-
    kr(performedBy, By),
    (   kb_facts:subprop(P0, By), kb_facts:triple(Ev, P0, H)
    ->  Hand = H
    ;   Hand = none
    ).

lookback(Opts, L) :-
    (   option(lookback(L0), Opts)
    ->  must_be(number, L0),
        ( L0 >= 0 -> L = L0 ; domain_error(non_negative, L0) )
    ;   default_lookback(L)
    ).

batch_prefix(Opts, Prefix) :-
    (   option(batch(B), Opts)
    ->  must_be(atomic, B), atomic_list_concat([B, '_'], Prefix)
    ;   Prefix = ''
    ).

tag_in_batch('', _) :- !.
tag_in_batch(Prefix, Tag) :- sub_atom(Tag, 0, _, _, Prefix).

type_iri(Type, IRI) :-
    must_be(nonvar, Type),
    kb_resolve(Type, IRI),
    (   kb_facts:sub(IRI, _)
    ->  true
    ;   existence_error(class, Type)
    ).

%   The head (camera) of an episode: the tracked CharacterCamera. Tabled,
%   as demo_side/2: the answers depend only on the loaded facts, and the
%   engine abolishes all tables when it loads other facts.
:- table (head_actor/2, demo_side/2) as shared.
head_actor(Ep, Head) :-
    kr('CharacterCamera', Camera),
    kb_facts:track(Ep, Head, _),
    once(( kb_facts:inst(Head, C), kb_facts:sub(C, Camera) )), !.

surface_pose(Ep, Surface, T, Pose) :-
    (   actor_pose(Ep, Surface, T, Pose0)
    ->  Pose = Pose0
    ;   once(kb_facts:map_object(Ep, _, Surface, Pose))
    ).

direct_class(I, C) :- once(kb_facts:inst(I, C)).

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
    robot_property(Robot, base_offset(_)),
    option(source(Source), Opts, vr),
    must_be(oneof([vr, heuristics, learned, auto]), Source),
    with_side(Source, Param, Map, Opts, Opts1),
    with_reference(Source, Param, TypeIRI, Map, Opts1, Opts2),
    answer(Source, Param, TypeIRI, Map, Robot, Opts2, Candidates).

%   Placements from VR go to one side of the robot's table per query, so
%   that the bowl, the spoon and the places to stand agree: the side most
%   demonstrations of the reference object map to (robot_side/6 per
%   demonstration), unless the side option gives it.
with_side(vr, Param, Map, Opts, [side(Side)|Opts]) :-
    ( Param == object_placement_location ; Param == base_location_for_placing ),
    \+ option(side(_), Opts),
    exclude(pose_option, Opts, Key),
    query_side(Map, Key, Side), !.
with_side(_, _, _, Opts, Opts).

pose_option(object_pose(_)).
pose_option(target_pose(_)).
pose_option(reference_pose(_)).

%   Tabled: a robot asks for the bowl's, the cup's and the spoon's
%   placements and places to stand, all on the same side.
:- table query_side/3 as shared.
query_side(Map, Opts, Side) :-
    reference_type(Opts, RefIRI),
    option(destination(DstName), Opts, 'DiningTable'),
    type_iri(DstName, DstClass),
    env_surface(Map, DstClass, _, RTable, RDims), !,
    side_clearances(Map, RTable, RDims, Clearances),
    findall(Sd, ( vr_demo(RefIRI, Opts, D), demo_side(D, VS), mapped_side(VS, Clearances, Sd) ), Sides),
    Sides \== [],
    msort(Sides, Sorted),
    clumped(Sorted, Counts),
    findall(Neg-S, ( member(S-K, Counts), Neg is -K ), Ranked0),
    msort(Ranked0, [_-Side|_]).

table_side('+x'). table_side('-x'). table_side('+y'). table_side('-y').

%   The demonstrated side if at least 0.6 m in front of it is free, else
%   the freest side (the first of them in table_side/1 order).
mapped_side(VrSide, Clearances, Side) :-
    (   memberchk(C-VrSide, Clearances), C >= 0.6
    ->  Side = VrSide
    ;   foldl(freer, Clearances, -1.0-none, _-Side)
    ).

freer(C-S, C0-S0, C1-S1) :-
    (   C > C0 -> C1-S1 = C-S ; C1-S1 = C0-S0 ).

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

parameter(object_likely_location).
parameter(base_location_for_perceiving).
parameter(base_location_for_grasping).
parameter(grasp).
parameter(arm).
parameter(object_placement_location).
parameter(base_location_for_placing).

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
		 *          FROM VR DATA        *
		 *******************************/

vr_answer(object_likely_location, TypeIRI, Map, _, Opts, Cs) :-
    findall(P-Tag,
            ( vr_demo(TypeIRI, Opts, demo(Ep, Tag, Obj, _, S, _, Src, _)),
              transfer_at_source(Ep, Obj, S, Src, Map, Obj, P)
            ), Pairs),
    rank_poses(Pairs, Cs).
vr_answer(base_location_for_perceiving, TypeIRI, Map, Robot, Opts, Cs) :-
    robot_property(Robot, base_offset(Off)),
    findall(B-Tag,
            ( vr_demo(TypeIRI, Opts, demo(Ep, Tag, Obj, _, S, _, Src, _)),
              head_actor(Ep, Head),
              transfer_at_source(Ep, Obj, S, Src, Map, Head, H),
              base_from_head(H, Off, B)
            ), Pairs),
    rank_bases(Pairs, Map, Robot, Cs).
vr_answer(base_location_for_grasping, TypeIRI, Map, Robot, Opts, Cs) :-
    robot_property(Robot, base_offset(Off)),
    findall(D, vr_demo(TypeIRI, Opts, D), Demos),
    object_surface_turns(Demos, Map, Opts, Turns),
    findall((B-Tag)-Free,
            ( member(demo(Ep, Tag, Obj, _, S, _, Src, _), Demos),
              head_actor(Ep, Head),
              head_near_object(Ep, Obj, Head, S, Src, Map, Opts-Turns, H, Target),
              base_from_head(H, Off, B0),
              fit_to_reach(Robot, Map, Opts, Target, B0, B, Free)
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
    side_reach(Robot, Map, Opts, Reach),
    findall(P-Tag,
            ( member(Demo, Demos),
              Demo = demo(_, Tag, _, _, _, _, _, _),
              placement(Demo, Map, Opts, P0),
              within_reach(Reach, P0, P)
            ), Pairs),
    rank_poses(Pairs, Cs).
vr_answer(base_location_for_placing, TypeIRI, Map, Robot, Opts0, Cs) :-
    robot_property(Robot, base_offset(Off)),
    findall(Demo, vr_demo(TypeIRI, Opts0, Demo), Demos),
    with_robot_frames(Demos, Map, Opts0, Opts),
    side_reach(Robot, Map, Opts, Reach),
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
              fit_to_reach(Robot, Map, Opts, Target, B0, B, Free)
            ), Pairs),
    rank_checked_bases(Pairs, Cs).

%   head_in_frame(+Ep, +Head, +E, +VrFrame, -HRel): the head at E in a
%   frame of the VR episode (the same for every query: tabled).
:- table head_in_frame/5 as shared.
head_in_frame(Ep, Head, E, VrFrame, HRel) :-
    actor_pose(Ep, Head, E, H0),
    pose_relative(VrFrame, H0, HRel).

%   with_robot_frames(+Demos, +Map, +Opts0, -Opts): the robot-side frames
%   that are the same for every demonstration, computed once per query:
%   reference_frame(F) at the reference_pose (when a demonstrated object
%   is not the reference itself) and target_frame(F) at the target_pose,
%   oriented as the side frame of the table side nearest to the reference
%   (the bowl is where it was put) and of the query's table side (the side
%   option; else the nearest) at the target.
with_robot_frames([], _, Opts, Opts) :- !.
with_robot_frames(Demos, Map, Opts0, Opts) :-
    reference_type(Opts0, RefIRI),
    (   option(reference_pose(RP), Opts0),
        member(demo(_, _, Obj, _, _, _, _, _), Demos), \+ is_reference(Obj, RefIRI)
    ->  must_be(list(number), RP),
        frame_at_table_side(Map, RP, [], RF),
        Opts1 = [reference_frame(RF)|Opts0]
    ;   Opts1 = Opts0
    ),
    (   option(target_pose(T), Opts0)
    ->  must_be(list(number), T),
        frame_at_table_side(Map, T, Opts0, TF),
        Opts = [target_frame(TF)|Opts1]
    ;   Opts = Opts1
    ).

%   transfer_at_source(+Ep, +Obj, +T, +Src, +Map, +Actor, -Pose): Actor's
%   pose at T re-anchored from the VR surface Src onto the map's surface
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

%   side_reach(+Robot, +Map, +Opts, -Reach): what within_reach/3 needs,
%   once per query: reach(SideFrame, MaxDepth), or none without a side.
side_reach(Robot, Map, Opts, reach(SF, MaxDepth)) :-
    option(side(Side), Opts),
    option(destination(DstName), Opts, 'DiningTable'),
    type_iri(DstName, DstClass),
    env_surface(Map, DstClass, _, TP, Dims), !,
    side_frame(TP, Dims, Side, SF),
    robot_property(Robot, arm_reach(_, RMax)),
    robot_property(Robot, footprint(HL, _)),
    MaxDepth is RMax - HL - 0.03.
side_reach(_, _, _, none).

%   within_reach(+Reach, +Pose0, -Pose): Pose0 moved
%   straight towards the query's table side (the side option) until it is
%   at most MaxDepth = arm_reach max - footprint half length - 0.03 m
%   beyond that edge, where the robot standing at the edge still reaches
%   it (people put a cup up to 0.4 m in; a PR2 reaches 0.34 m). Without a
%   side option the pose is kept.
within_reach(none, P, P).
within_reach(reach(SF, MaxDepth), P0, P) :-
    pose_relative(SF, P0, [X,Y,Z|Q]),
    (   X =< MaxDepth
    ->  P = P0
    ;   pose_multiply(SF, [MaxDepth,Y,Z|Q], P)
    ).

%   arm_shift(+Robot, +Opts, -Shift): with the arm given, the base stands
%   the robot's arm_shift to the other side (along its y), so the target
%   is in front of that arm's shoulder rather than between the arms
%   (bench/bench_reach.py: a PR2 top grasp of the bowl from 0.65 m works
%   7 times in 7 at 0.1 m aside, once in 4 straight ahead).
arm_shift(Robot, Opts, S) :-
    robot_property(Robot, arm_shift(M)),
    (   option(arm(right), Opts) -> S = M
    ;   option(arm(left), Opts) -> S is -M
    ;   S = 0.0
    ).

%   fit_to_reach(+Robot, +Map, +Opts, +Target, +Base0, -Base, -Free): Base0 moved along
%   the line from Target through it so that its horizontal distance to
%   Target lies in the robot's arm_reach window, and turned to face Target.
%   A person reaches across a counter from farther away than a robot's arm
%   does; where they stood still gives the side and direction. If the
%   robot's footprint there overlaps furniture or leaves the room, the
%   first free pose shifted sideways (along the base's y) by 10 or 20 cm
%   is taken instead (next to a wall, a person stands where a wider robot
%   does not fit); if none is free, the blocked pose is kept (Free is
%   false; such poses are ranked last).
fit_to_reach(Robot, Map, Opts, [TX,TY|_], [X0,Y0|_], Base, Free) :-
    robot_property(Robot, arm_reach(RMin, RMax)),
    DX is X0 - TX, DY is Y0 - TY,
    D is sqrt(DX*DX + DY*DY),
    (   D < 1.0e-9
    ->  X = X0, Y = Y0
    ;   R is min(RMax, max(RMin, D)),
        X is TX + DX / D * R, Y is TY + DY / D * R
    ),
    Yaw is atan2(TY - Y, TX - X),
    yaw_quaternion(Yaw, Q),
    robot_property(Robot, footprint(HL, HW)),
    arm_shift(Robot, Opts, S0),
    (   member(S1, [0.0, 0.1, -0.1, 0.2, -0.2]),
        S is S0 + S1,
        SX is X - S * sin(Yaw), SY is Y + S * cos(Yaw),
        base_pose_free(Map, footprint(HL, HW), [SX,SY,0.0|Q])
    ->  Base = [SX,SY,0.0|Q], Free = true
    ;   Base = [X,Y,0.0|Q], Free = false
    ).

%   surface_below(+Map, +Pose, +Class, -SurfacePose, -Dims): the
%   supporting surface whose top Pose stands over (5 cm of slack), the
%   first one of Class if several.
%
%   @error existence_error(supporting_surface, [X,Y,Z]) if there is none.
surface_below(Map, [X,Y,Z|_], Class, SP, Dims) :-
    kr('HorizontalSupportingSurface', HSS),
    (   env_surface(Map, HSS, S, SP, Dims),
        over_top(SP, Dims, X, Y, Z),
        kb_facts:inst(S, C), kb_facts:sub(C, Class)
    ->  true
    ;   env_surface(Map, HSS, _, SP, Dims),
        over_top(SP, Dims, X, Y, Z)
    ->  true
    ;   existence_error(supporting_surface, [X,Y,Z])
    ).

over_top(SP, [D,W,H], X, Y, Z) :-
    pose_relative(SP, [X,Y,Z,0.0,0.0,0.0,1.0], [LX,LY,LZ|_]),
    abs(LX) =< D/2 + 0.05, abs(LY) =< W/2 + 0.05, LZ >= H/2 - 0.1.

grasp_name(Obj, Face, G) :-
    (   direct_class(Obj, C0), handle_face(C, Face), kb_facts:sub(C0, C)
    ->  G = handle
    ;   G = Face
    ).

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

		 /*******************************
		 *          PLACEMENTS          *
		 *******************************/

%   placement(+Demo, +Map, +Opts, -Pose): where the demonstrated object
%   goes on the robot's destination surface.
placement(Demo, Map, Opts, Pose) :-
    placement_frame(Demo, Map, Opts, VrFrame, RobotFrame),
    placement_in_frames(Demo, Map, Opts, VrFrame, RobotFrame, Pose).

placement_in_frames(Demo, Map, Opts, VrFrame, RobotFrame, Pose) :-
    Demo = demo(Ep, _, Obj, _, _, E, _, _),
    TE is E + 1.0,
    actor_pose(Ep, Obj, TE, P0),
    pose_relative(VrFrame, P0, Rel0),
    frame_scaling(Demo, Map, Opts, Rel0, Rel),
    pose_multiply(RobotFrame, Rel, Pose).

%!  placement_in_side_frame(+Demonstration, +Options, -Pose2Side) is semidet.
%
%   The demonstrated object's pose after it was put down (End + 1 s), in
%   the frame of the person at the destination table (side_frame/4: x
%   into the table, y to the person's left), relative to where the
%   reference object (the bowl) of the same episode was put, or relative
%   to the table edge if the object is the reference. This is what the
%   spoon-placement plot shows.
placement_in_side_frame(Demo, Opts, Rel) :-
    Demo = demo(Ep, _, Obj, _, _, E, _, _),
    vr_frame(Demo, Opts, Frame),
    TE is E + 1.0,
    actor_pose(Ep, Obj, TE, P0),
    pose_relative(Frame, P0, Rel).

%   placement_frame(+Demo, +Map, +Opts, -VrFrame, -RobotFrame): matching
%   frames in VR and in the robot's map. For the reference object: the
%   side frames of the tables. For other objects: frames at the reference
%   object, oriented as the side frames.
placement_frame(Demo, Map, Opts, VrFrame, RobotFrame) :-
    Demo = demo(_, _, Obj, _, _, _, _, Dst),
    vr_frame(Demo, Opts, VrFrame),
    reference_type(Opts, RefIRI),
    (   is_reference(Obj, RefIRI)
    ->  direct_class(Dst, Class),
        env_surface(Map, Class, _, RTable, RDims),
        demo_side(Demo, Side),
        robot_side(Map, RTable, RDims, Side, Opts, RSide),
        side_frame(RTable, RDims, RSide, RobotFrame)
    ;   option(reference_frame(RobotFrame), Opts)
    ).

%   target_vr_frame(+Demo, -VrFrame): the frame at the demonstrated
%   object's final pose, oriented as the side frame where the person
%   stood (its robot twin is the target_frame of with_robot_frames/4).
target_vr_frame(Demo, [X,Y,Z|VQ]) :-
    Demo = demo(Ep, _, Obj, _, _, E, _, Dst),
    TE is E + 1.0,
    actor_pose(Ep, Obj, TE, [X,Y,Z|_]),
    side_frame_at(Ep, Dst, Demo, [_,_,_|VQ]).

%   frame_at_table_side(+Map, +Pose, +Opts, -Frame): at Pose's position,
%   oriented as the side frame of the side(S) option of the supporting
%   surface below Pose, or without one of the side Pose is nearest to. (A
%   cup 0.2 m from the table's long edge still belongs to the side the
%   bowl was put at.)
frame_at_table_side(Map, [X,Y,Z|_], Opts, [X,Y,Z|Q]) :-
    kr('HorizontalSupportingSurface', HSS),
    surface_below(Map, [X,Y,Z], HSS, SP, Dims),
    (   option(side(Side), Opts)
    ->  true
    ;   pose_relative(SP, [X,Y,Z,0.0,0.0,0.0,1.0], Rel),
        box_side(Rel, Dims, Side)
    ),
    side_frame(SP, Dims, Side, [_,_,_|Q]).

%   vr_frame(+Demo, +Opts, -Frame): the VR side of placement_frame/5.
vr_frame(Demo, Opts, Frame) :-
    reference_type(Opts, RefIRI),
    vr_frame_to(Demo, RefIRI, Frame).

:- table vr_frame_to/3 as shared.
vr_frame_to(Demo, RefIRI, Frame) :-
    Demo = demo(Ep, _, Obj, _, _, _, _, Dst),
    side_frame_at(Ep, Dst, Demo, VSide),
    (   is_reference(Obj, RefIRI)
    ->  Frame = VSide
    ;   reference_end_pose(Demo, RefIRI, [BX,BY,BZ|_]),
        VSide = [_,_,_|VQ],
        Frame = [BX,BY,BZ|VQ]
    ).

reference_type(Opts, RefIRI) :-
    option(reference(Ref), Opts, 'Bowl'),
    type_iri(Ref, RefIRI).

is_reference(Obj, RefIRI) :-
    once(( kb_facts:inst(Obj, C), kb_facts:sub(C, RefIRI) )).

%   The side of the destination table where the person stood when the
%   object was released: from the head pose at End, in the table's frame.
demo_side(demo(Ep, _, _, _, _, E, _, Dst), Side) :-
    head_actor(Ep, Head),
    actor_pose(Ep, Head, E, H),
    surface_pose(Ep, Dst, E, TP),
    object_dims(Dst, Dims),
    pose_relative(TP, H, HRel),
    box_side(HRel, Dims, Side).

side_frame_at(Ep, Dst, Demo, Frame) :-
    Demo = demo(_, _, _, _, _, E, _, _),
    demo_side(Demo, Side),
    surface_pose(Ep, Dst, E, TP),
    object_dims(Dst, Dims),
    side_frame(TP, Dims, Side, Frame).

%   The reference object grasped in the same episode: its pose 1 s after
%   its release.
reference_end_pose(demo(Ep, _, _, _, _, _, _, _), RefIRI, Pose) :-
    kr('GraspingSomething', Grasp),
    kr(objectActedOn, ActedOn),
    kb_facts:event(Ep, Ev, _, RE),
    once(( kb_facts:inst(Ev, EC), kb_facts:sub(EC, Grasp) )),
    kb_facts:subprop(P0, ActedOn),
    kb_facts:triple(Ev, P0, Ref),
    is_reference(Ref, RefIRI), !,
    T is RE + 1.0,
    actor_pose(Ep, Ref, T, Pose).

%   The lateral offset along the table edge scales with the edge; the
%   distance from the edge and the height are kept.
frame_scaling(Demo, Map, Opts, [X,Y|Rest], [X,Y2|Rest]) :-
    Demo = demo(_, _, Obj, _, _, _, _, Dst),
    reference_type(Opts, RefIRI),
    is_reference(Obj, RefIRI), !,
    demo_side(Demo, Side),
    object_dims(Dst, VDims),
    direct_class(Dst, Class),
    env_surface(Map, Class, _, RTable, RDims),
    robot_side(Map, RTable, RDims, Side, Opts, RSide),
    half_edge(Side, VDims, HV),
    half_edge(RSide, RDims, HR),
    scale_in_box(Y, HV, HR, Y2).
frame_scaling(_, _, _, Rel, Rel).

half_edge(Side, [D,W|_], H) :-
    (   ( Side == '+x' ; Side == '-x' )
    ->  H is W/2
    ;   H is D/2
    ).

%   robot_side(+Map, +Table, +Dims, +VrSide, +Opts, -Side): the side the
%   robot sets the table at: the side option (with_side/5 sets it for
%   the whole query), else mapped_side/3 of the demonstrated side.
robot_side(_, _, _, _, Opts, Side) :-
    option(side(Side0), Opts), !,
    must_be(oneof(['+x', '-x', '+y', '-y']), Side0),
    Side = Side0.
robot_side(Map, Table, Dims, VrSide, _, Side) :-
    side_clearances(Map, Table, Dims, Clearances),
    mapped_side(VrSide, Clearances, Side).

%   side_clearances(+Map, +Table, +Dims, -Clearances): Metres-Side of
%   every side, in table_side/1 order.
side_clearances(Map, Table, Dims, Clearances) :-
    findall(C-S, ( table_side(S), side_clearance(Map, Table, Dims, S, C) ), Clearances).

%   side_clearance(+Map, +Table, +Dims, +Side, -Metres): free floor in
%   front of the middle of a table side, up to 1.5 m, in steps of 0.1 m.
side_clearance(Map, Table, Dims, Side, C) :-
    side_frame(Table, Dims, Side, Frame),
    (   between(1, 15, K),
        D is -0.1 * K,
        pose_multiply(Frame, [D, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], [X,Y|_]),
        \+ base_pose_free(Map, footprint(0.01, 0.01), [X,Y,0.0,0.0,0.0,0.0,1.0])
    ->  C is 0.1 * (K - 1)
    ;   C = 1.5
    ).

		 /*******************************
		 *            RANKING           *
		 *******************************/

%   rank_poses(+Pose-Tag pairs, -Candidates): by how many candidates
%   lie in the same 0.1 m floor cell or the eight around it (a density
%   over the floor plan), best first; ties keep the episodes' order.
rank_poses([], []) :- !.
rank_poses(Pairs, Cs) :-
    length(Pairs, N),
    findall(Cell, ( member([X,Y|_]-_, Pairs), cell(X, Y, Cell) ), Cells0),
    msort(Cells0, Cells),
    clumped(Cells, Counts),
    list_to_assoc(Counts, Assoc),
    findall(NegS-I-candidate(P, Score, Tag),
            ( nth1(I, Pairs, P-Tag),
              P = [X,Y|_],
              cell(X, Y, CX-CY),
              aggregate_all(sum(K), ( between(-1, 1, DX), between(-1, 1, DY),
                                      NX is CX + DX, NY is CY + DY,
                                      get_assoc(NX-NY, Assoc, K) ), Sum),
              Score is Sum / N,
              NegS is -Score
            ), Scored),
    msort(Scored, Sorted),
    findall(C, member(_-_-C, Sorted), Cs).

cell(X, Y, CX-CY) :-
    CX is floor(X / 0.1),
    CY is floor(Y / 0.1).

%   Base poses: ranked as poses; those whose footprint collides with the
%   furniture or leaves the room go last (kept, so that a robot still
%   has something to try).
rank_bases(Pairs, Map, Robot, Cs) :-
    robot_property(Robot, footprint(HL, HW)),
    partition(free_pair(Map, footprint(HL, HW)), Pairs, Free, Blocked),
    rank_poses(Free, C1),
    rank_poses(Blocked, C2),
    maplist(halve_score, C2, C2h),
    append(C1, C2h, Cs).

free_pair(Map, R, P-_) :- base_pose_free(Map, R, P).

%   rank_checked_bases(+Pairs, -Candidates): as rank_bases/4 for pairs
%   `(Base-Tag)-Free` whose collision check is done (fit_to_reach/6).
rank_checked_bases(Pairs, Cs) :-
    findall(B-T, member((B-T)-true, Pairs), Free),
    findall(B-T, member((B-T)-false, Pairs), Blocked),
    rank_poses(Free, C1),
    rank_poses(Blocked, C2),
    maplist(halve_score, C2, C2h),
    append(C1, C2h, Cs).

halve_score(candidate(P, S, T), candidate(P, S2, T)) :- S2 is S / 2.

%   rank_names(+Names, -Candidates): by frequency, then name.
rank_names([], []) :- !.
rank_names(Names, Cs) :-
    length(Names, N),
    msort(Names, Sorted),
    clumped(Sorted, Counts),
    findall(Neg-Name, ( member(Name-K, Counts), Neg is -K ), Ps),
    msort(Ps, Ranked),
    findall(candidate(Name, Score, demonstrations(N)),
            ( member(Neg-Name, Ranked), Score is -Neg / N ), Cs).

		 /*******************************
		 *          HEURISTICS          *
		 *******************************/

%!  object_model(?ObjectClass, ?Size, ?Grasps, ?GraspingForce) is nondet.
%
%   What the robot knows of an object class (a KnowRob local name): its
%   bounding box `[Depth, Width, Height]` in metres (a cup's width
%   includes its handle), the grasps it can use (in no particular order)
%   and the grasping force in newtons. The sizes and grasps are those of
%   sim/objects.py (an object stands with its back away from the robot:
%   no grasp from the back).
object_model('Bowl',  [0.16, 0.16, 0.07],   [top, front, 'left-side', 'right-side'], 40).
object_model('Cup',   [0.085, 0.115, 0.095], [handle, top, front, 'left-side'], 40).
object_model('Spoon', [0.16, 0.035, 0.02],  [top, front], 20).
object_model('Fork',  [0.18, 0.03, 0.02],   [top, front], 20).

%!  object_grasps(?ObjectClass, ?Grasps) is nondet.
object_grasps(C, Gs) :- object_model(C, _, Gs, _).

%!  type_model(+TypeIRI, -Size, -Grasps, -GraspingForce) is det.
%
%   object_model/4 of the first modelled class that TypeIRI is a
%   subclass of.
%
%   @error existence_error(object_knowledge, TypeIRI) if none is.
type_model(TypeIRI, Size, Grasps, Force) :-
    (   object_model(Local, Size0, Grasps0, Force0),
        kr(Local, C),
        kb_facts:sub(TypeIRI, C)
    ->  Size = Size0, Grasps = Grasps0, Force = Force0
    ;   existence_error(object_knowledge, TypeIRI)
    ).

%!  handle_face(?ClassIRI, ?Face) is nondet.
%
%   Objects of the class have a handle sticking out of Face.
handle_face('http://knowrob.org/kb/knowrob.owl#Cup', 'right-side').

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

heuristic_answer(object_likely_location, TypeIRI, Map, _, Opts, Cs) :-
    kr('HorizontalSupportingSurface', HSS),
    sample_on_surfaces(object_likely_location, TypeIRI, Map, HSS, 0.08, Opts, Cs).
heuristic_answer(object_placement_location, TypeIRI, Map, _, Opts, Cs) :-
    option(destination(DstName), Opts, 'DiningTable'),
    type_iri(DstName, DstClass),
    sample_on_surfaces(object_placement_location, TypeIRI, Map, DstClass, 0.10, Opts, Cs).
heuristic_answer(Param, TypeIRI, Map, Robot, Opts, Cs) :-
    base_target(Param, TargetParam, TargetOpt), !,
    (   option(TargetOpt, Opts)
    ->  arg(1, TargetOpt, T), must_be(list(number), T), Targets = [T]
    ;   heuristic_answer(TargetParam, TypeIRI, Map, Robot, Opts, TCs),
        findall(T, member(candidate(T, _, _), TCs), Targets)
    ),
    seed_random(Param, TypeIRI, Map, Opts),
    robot_property(Robot, reach(RMin, RMax)),
    robot_property(Robot, footprint(HL, HW)),
    option(samples(N), Opts, 10),
    Tries is 20 * N,
    findall(B, ( between(1, Tries, _),
                 random_member(T, Targets),
                 ring_pose(T, RMin, RMax, B),
                 base_pose_free(Map, footprint(HL, HW), B) ), Bs0),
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

first_n(N, Xs, Ys) :-
    length(Xs, L),
    (   L =< N -> Ys = Xs ; length(Ys, N), append(Ys, _, Xs) ).

		 /*******************************
		 *        DOCUMENTATION         *
		 *******************************/

%!  kb_parameter(?PI, ?Modes, ?Summary) is nondet.
%
%   The motion-parameter predicates with their modes and a one-line summary.
kb_parameter(motion_parameter/4, "motion_parameter(+Parameter, +ObjectType, +Options, -Candidates)", "Ranked candidates of one of the seven parameters (Options: environment, robot, source, batch, ...).").
kb_parameter(object_likely_location/3, "object_likely_location(+ObjectType, +Environment, -Candidates)", "Where objects of the type likely are, in the environment's map.").
kb_parameter(base_location_for_perceiving/4, "base_location_for_perceiving(+ObjectType, +Environment, +Robot, -Candidates)", "Where the robot stands to see the object.").
kb_parameter(base_location_for_grasping/4, "base_location_for_grasping(+ObjectType, +Environment, +Robot, -Candidates)", "Where the robot stands to grasp the object.").
kb_parameter(grasp/3, "grasp(+ObjectType, +Environment, -Candidates)", "Which side to grasp from (top, front, back, left-side, right-side, handle).").
kb_parameter(arm/3, "arm(+ObjectType, +Environment, -Candidates)", "Which arm to use (left, right).").
kb_parameter(object_placement_location/3, "object_placement_location(+ObjectType, +Environment, -Candidates)", "Where to put the object on the destination.").
kb_parameter(base_location_for_placing/4, "base_location_for_placing(+ObjectType, +Environment, +Robot, -Candidates)", "Where the robot stands to put the object down.").
kb_parameter(environment/1, "environment(?Environment)", "A semantic map in the memory (robot kitchens, VR kitchens).").
kb_parameter(environment_object/4, "environment_object(?Environment, ?Object, ?Class, ?Pose)", "An object of a map with its class and pose.").
kb_parameter(vr_demonstration/3, "vr_demonstration(+ObjectType, +Options, -Demo)", "A VR grasp with its source and destination surfaces.").
