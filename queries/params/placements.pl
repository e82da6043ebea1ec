:- module(placements,
          [ placement/4,                        % +Demo, +Map, +Opts, -Pose
            placement_in_frames/6,              % +Demo, +Map, +Opts, +VrFrame, +RobotFrame, -Pose
            placement_in_side_frame/3,          % +Demonstration, +Options, -Pose2Side
            placement_frame/5,                  % +Demo, +Map, +Opts, -VrFrame, -RobotFrame
            target_vr_frame/2,                  % +Demo, -VrFrame
            with_robot_frames/4,                % +Demos, +Map, +Opts0, -Opts
            with_side/5,                        % +Source, +Param, +Map, +Opts0, -Opts
            pose_option/1,                      % ?Option
            reference_type/2,                   % +Opts, -RefIRI
            is_reference/2,                     % +Obj, +RefIRI
            demo_side/2,                        % +Demo, -Side
            mapped_side/3                       % +VrSide, +Clearances, -Side
          ]).
/** <module> Placements: table sides and the frames objects are put in

A placement from VR is relative to the destination table's edge where
the person stood (the reference object, the bowl) or to the reference
object (everything else). Table sides are `'+x'`, `'-x'`, `'+y'`, `'-y'`
in the table's frame; a side frame (side_frame/4) has x into the table
and y to the person's left.
*/

:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(error)).
:- use_module(library(option)).
:- use_module(library(pairs)).
:- use_module('../kb', [actor_pose/4]).
:- use_module('../transform').
:- use_module(robot_knowledge, [kr/2, type_iri/2]).
:- use_module(environments, [env_surface/5, object_dims/2, direct_class/2, surface_below/5]).
:- use_module(footprints, [side_clearances/4]).
:- use_module(demonstrations, [vr_demo/3, head_actor/2, surface_pose/4]).

:- multifile kb_facts:event/4, kb_facts:inst/2, kb_facts:triple/3, kb_facts:sub/2, kb_facts:subprop/2.

		 /*******************************
		 *          TABLE SIDES         *
		 *******************************/

%!  with_side(+Source, +Param, +Map, +Opts0, -Opts) is det.
%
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

%!  pose_option(?Option) is nondet.
%
%   The options that give a pose (left out of the tabled keys).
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

%!  mapped_side(+VrSide, +Clearances, -Side) is det.
%
%   The demonstrated side if at least 0.6 m in front of it is free, else
%   the freest side (the first of them in the order of Clearances,
%   side_clearances/4).
mapped_side(VrSide, Clearances, Side) :-
    (   memberchk(C-VrSide, Clearances), C >= 0.6
    ->  Side = VrSide
    ;   foldl(freer, Clearances, -1.0-none, _-Side)
    ).

freer(C-S, C0-S0, C1-S1) :-
    (   C > C0 -> C1-S1 = C-S ; C1-S1 = C0-S0 ).


		 /*******************************
		 *            FRAMES            *
		 *******************************/

%!  with_robot_frames(+Demos, +Map, +Opts0, -Opts) is det.
%
%   The robot-side frames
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

%!  placement(+Demo, +Map, +Opts, -Pose) is semidet.
%
%   Where the demonstrated object goes on the robot's destination surface.
placement(Demo, Map, Opts, Pose) :-
    placement_frame(Demo, Map, Opts, VrFrame, RobotFrame),
    placement_in_frames(Demo, Map, Opts, VrFrame, RobotFrame, Pose).

%!  placement_in_frames(+Demo, +Map, +Opts, +VrFrame, +RobotFrame, -Pose) is semidet.
%
%   The object's pose 1 s after its release, moved from VrFrame to
%   RobotFrame (the lateral offset of the reference object scaled with
%   the table edge, frame_scaling/5).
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

%!  placement_frame(+Demo, +Map, +Opts, -VrFrame, -RobotFrame) is semidet.
%
%   Matching frames in VR and in the robot's map. For the reference object: the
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

%!  target_vr_frame(+Demo, -VrFrame) is semidet.
%
%   The frame at the demonstrated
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

%!  reference_type(+Opts, -RefIRI) is det.
%
%   The class of the reference object: the reference(Type) option, else
%   `Bowl`.
reference_type(Opts, RefIRI) :-
    option(reference(Ref), Opts, 'Bowl'),
    type_iri(Ref, RefIRI).

%!  is_reference(+Obj, +RefIRI) is semidet.
%
%   Obj is an instance of the reference class.
is_reference(Obj, RefIRI) :-
    once(( kb_facts:inst(Obj, C), kb_facts:sub(C, RefIRI) )).

%!  demo_side(+Demo, -Side) is semidet.
%
%   The side of the destination table where the person stood when the
%   object was released: from the head pose at End, in the table's frame.
%   Tabled: the answers depend only on the loaded facts.
:- table demo_side/2 as shared.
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
