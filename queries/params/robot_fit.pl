:- module(robot_fit,
          [ query_fit/2,                        % +Opts, -Fit
            fit_base/8,                         % +Fit, +Robot, +Map, +Opts, +Target, +Base0, -Base, -Free
            fit_to_reach/7,                     % +Robot, +Map, +Opts, +Target, +Base0, -Base, -Free
            arm_shift/3,                        % +Robot, +Opts, -Shift
            footprint_free/3,                   % +Robot, +Map, +Base
            placement_reach/5,                  % +Fit, +Robot, +Map, +Opts, -Reach
            side_reach/4,                       % +Robot, +Map, +Opts, -Reach
            within_reach/3                      % +Reach, +Pose0, -Pose
          ]).
/** <module> The robot fit: what the robot's body allows, applied to the candidates of any source

Every source (heuristics, VR, learned) proposes base poses and
placements; this module is the one place where the robot's body is
applied to them, switched per query by the option fit(Fit):

  * `robot` (the default): a base for grasping or placing is moved along
    the line to its target into the robot's measured grasp_distance
    window (bench/bench_reach.py), turned to face the target, stood
    aside by the arm_shift of the arm in use, and shifted sideways when
    its footprint collides (fit_to_reach/7); a placement on the
    destination table is moved towards the table side the robot stands
    at until the arm reaches it from that edge (within_reach/3);
  * `none`: the proposals as the source makes them, only checked for
    footprint collisions (the literature's plain heuristics; `vr_raw`,
    the human's bases and placements re-anchored but not fitted).

Lengths are metres, poses `[X,Y,Z,QX,QY,QZ,QW]` in the map.
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module(library(option)).
:- use_module('../transform', [pose_relative/3, pose_multiply/3, yaw_quaternion/2, side_frame/4]).
:- use_module(robot_knowledge, [type_iri/2, robot_property/2]).
:- use_module(environments, [env_surface/5]).
:- use_module(footprints, [base_pose_free/3, side_clearances/4]).

%!  query_fit(+Opts, -Fit) is det.
%
%   The fit(Fit) option, `robot` or `none`; default `robot`.
%
%   @error domain_error(oneof([robot, none]), Fit) for another value.
query_fit(Opts, Fit) :-
    option(fit(Fit), Opts, robot),
    must_be(oneof([robot, none]), Fit).

%!  fit_base(+Fit, +Robot, +Map, +Opts, +Target, +Base0, -Base, -Free) is det.
%
%   A base for grasping or placing at Target, fitted as Fit says:
%   fit_to_reach/7 for `robot`; for `none` Base0 itself, Free telling
%   whether its footprint is free.
fit_base(robot, Robot, Map, Opts, Target, B0, B, Free) :-
    fit_to_reach(Robot, Map, Opts, Target, B0, B, Free).
fit_base(none, Robot, Map, _, _, B0, B0, Free) :-
    (   footprint_free(Robot, Map, B0) -> Free = true ; Free = false ).

%!  footprint_free(+Robot, +Map, +Base) is semidet.
%
%   The robot's footprint at Base stays in the room and off the
%   furniture (the check both fits make).
footprint_free(Robot, Map, Base) :-
    robot_property(Robot, footprint(L, W)),
    base_pose_free(Map, footprint(L, W), Base).

%!  arm_shift(+Robot, +Opts, -Shift) is det.
%
%   With the arm given, the base stands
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

%!  fit_to_reach(+Robot, +Map, +Opts, +Target, +Base0, -Base, -Free) is det.
%
%   Base0 moved along the line from Target through it so that its horizontal distance to
%   Target lies in the robot's grasp_distance window, and turned to face Target.
%   A person reaches across a counter from farther away than a robot's arm
%   does; where they stood still gives the side and direction. If the
%   robot's footprint there overlaps furniture or leaves the room, the
%   first free pose shifted sideways (along the base's y) by 10 or 20 cm
%   is taken instead (next to a wall, a person stands where a wider robot
%   does not fit); if none is free, the blocked pose is kept (Free is
%   false; such poses are ranked last).
fit_to_reach(Robot, Map, Opts, [TX,TY|_], [X0,Y0|_], Base, Free) :-
    robot_property(Robot, grasp_distance(RMin, RMax)),
    DX is X0 - TX, DY is Y0 - TY,
    D is sqrt(DX*DX + DY*DY),
    (   D < 1.0e-9
    ->  X = X0, Y = Y0
    ;   R is min(RMax, max(RMin, D)),
        X is TX + DX / D * R, Y is TY + DY / D * R
    ),
    Yaw is atan2(TY - Y, TX - X),
    yaw_quaternion(Yaw, Q),
    arm_shift(Robot, Opts, S0),
    (   member(S1, [0.0, 0.1, -0.1, 0.2, -0.2]),
        S is S0 + S1,
        SX is X - S * sin(Yaw), SY is Y + S * cos(Yaw),
        footprint_free(Robot, Map, [SX,SY,0.0|Q])
    ->  Base = [SX,SY,0.0|Q], Free = true
    ;   Base = [X,Y,0.0|Q], Free = false
    ).

%!  placement_reach(+Fit, +Robot, +Map, +Opts, -Reach) is det.
%
%   What within_reach/3 needs, once per query: `none` for fit(none);
%   for fit(robot) side_reach/4 of the query's table side (the side
%   option), else `sides(Frames, MaxDepth)`: the side frames of the
%   destination table with at least the footprint's length of free floor
%   in front (side_clearances/4), where a robot can stand; `none` if no
%   side is free.
placement_reach(none, _, _, _, none).
placement_reach(robot, Robot, Map, Opts, Reach) :-
    (   option(side(_), Opts)
    ->  side_reach(Robot, Map, Opts, Reach)
    ;   free_sides_reach(Robot, Map, Opts, Reach)
    ).

free_sides_reach(Robot, Map, Opts, Reach) :-
    destination_table(Map, Opts, TP, Dims), !,
    robot_property(Robot, footprint(L, _)),
    side_clearances(Map, TP, Dims, Clearances),
    findall(SF, ( member(C-Side, Clearances), C >= L, side_frame(TP, Dims, Side, SF) ), SFs),
    max_depth(Robot, MaxDepth),
    (   SFs == [] -> Reach = none ; Reach = sides(SFs, MaxDepth) ).
free_sides_reach(_, _, _, none).

destination_table(Map, Opts, TP, Dims) :-
    option(destination(DstName), Opts, 'DiningTable'),
    type_iri(DstName, DstClass),
    env_surface(Map, DstClass, _, TP, Dims), !.

%   max_depth(+Robot, -MaxDepth): how far beyond a table edge the arm
%   reaches with the base at the edge: grasp_distance max - half the
%   footprint's length - 0.03 m.
max_depth(Robot, MaxDepth) :-
    robot_property(Robot, grasp_distance(_, RMax)),
    robot_property(Robot, footprint(L, _)),
    MaxDepth is RMax - L / 2 - 0.03.

%!  side_reach(+Robot, +Map, +Opts, -Reach) is det.
%
%   reach(SideFrame, MaxDepth) of the side(S) option's side of the
%   destination table, or `none` without a side.
side_reach(Robot, Map, Opts, reach(SF, MaxDepth)) :-
    option(side(Side), Opts),
    destination_table(Map, Opts, TP, Dims), !,
    side_frame(TP, Dims, Side, SF),
    max_depth(Robot, MaxDepth).
side_reach(_, _, _, none).

%!  within_reach(+Reach, +Pose0, -Pose) is det.
%
%   Pose0 moved
%   straight towards the table side until it is at most MaxDepth beyond
%   that edge, where the robot standing at the edge still reaches it
%   (people put a cup up to 0.4 m in; a PR2 reaches 0.34 m). The side is
%   the query's (reach(SF, MaxDepth)) or the free side Pose0 is nearest
%   to (sides(Frames, MaxDepth)); with `none` the pose is kept.
within_reach(none, P, P).
within_reach(reach(SF, MaxDepth), P0, P) :-
    clip_depth(SF, MaxDepth, P0, P).
within_reach(sides(SFs, MaxDepth), P0, P) :-
    findall(X-SF, ( member(SF, SFs), pose_relative(SF, P0, [X|_]) ), Depths),
    keysort(Depths, [_-Nearest|_]),
    clip_depth(Nearest, MaxDepth, P0, P).

clip_depth(SF, MaxDepth, P0, P) :-
    pose_relative(SF, P0, [X,Y,Z|Q]),
    (   X =< MaxDepth
    ->  P = P0
    ;   pose_multiply(SF, [MaxDepth,Y,Z|Q], P)
    ).
