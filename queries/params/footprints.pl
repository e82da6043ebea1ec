:- module(footprints,
          [ base_pose_free/3,                   % +Map, +Footprint, +Pose
            rectangle/6,                        % +X, +Y, +Yaw, +HalfLength, +HalfWidth, -Corners
            rectangles_overlap/4,               % +CornersA, +YawA, +CornersB, +YawB
            side_clearances/4                   % +Map, +Table, +Dims, -Clearances
          ]).
/** <module> Footprints: where a robot base fits

A robot base is a rectangle on the floor plan (`footprint(Length,
Width)`, full sizes in metres as robot_body/2 has them, centred on the
base pose, length along its heading); it must stay inside the room and
overlap no furniture's box.
*/

:- use_module(library(lists)).
:- use_module('../transform', [pose_multiply/3, quaternion_yaw/2, side_frame/4]).
:- use_module(environments, [room/5, obstacle/4]).

%!  base_pose_free(+Map, +Footprint, +Pose) is semidet.
%
%   A robot base whose rectangle Footprint = `footprint(Length, Width)`
%   (full sizes, metres) stands at Pose (its yaw counts) inside the room
%   and overlaps no obstacle's box (separating-axis test on the floor
%   plan).
base_pose_free(Map, footprint(L, W), [X,Y,_|Q]) :-
    HL is L / 2, HW is W / 2,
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

%!  rectangle(+X, +Y, +Yaw, +HalfLength, +HalfWidth, -Corners) is det.
%
%   The four corners `X-Y` of a rectangle centred at X, Y (metres) whose
%   length runs along Yaw (radians).
rectangle(X, Y, Yaw, HL, HW, [X1-Y1, X2-Y2, X3-Y3, X4-Y4]) :-
    C is cos(Yaw), S is sin(Yaw),
    AX is C*HL, AY is S*HL,        % half length along the heading
    BX is -S*HW, BY is C*HW,       % half width across it
    X1 is X + AX + BX, Y1 is Y + AY + BY,
    X2 is X - AX + BX, Y2 is Y - AY + BY,
    X3 is X - AX - BX, Y3 is Y - AY - BY,
    X4 is X + AX - BX, Y4 is Y + AY - BY.

%!  rectangles_overlap(+CornersA, +YawA, +CornersB, +YawB) is semidet.
%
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

table_side('+x'). table_side('-x'). table_side('+y'). table_side('-y').

%!  side_clearances(+Map, +Table, +Dims, -Clearances) is det.
%
%   Clearances is `Metres-Side` for every side of the table (pose Table,
%   box Dims), in the order '+x', '-x', '+y', '-y' (side_clearance/5).
side_clearances(Map, Table, Dims, Clearances) :-
    findall(C-S, ( table_side(S), side_clearance(Map, Table, Dims, S, C) ), Clearances).

%   side_clearance(+Map, +Table, +Dims, +Side, -Metres): free floor in
%   front of the middle of a table side, up to 1.5 m, in steps of 0.1 m.
side_clearance(Map, Table, Dims, Side, C) :-
    side_frame(Table, Dims, Side, Frame),
    (   between(1, 15, K),
        D is -0.1 * K,
        pose_multiply(Frame, [D, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], [X,Y|_]),
        \+ base_pose_free(Map, footprint(0.02, 0.02), [X,Y,0.0,0.0,0.0,0.0,1.0])
    ->  C is 0.1 * (K - 1)
    ;   C = 1.5
    ).
