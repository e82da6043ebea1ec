:- module(kb_transform,
          [ pose_multiply/3,            % +A2B, +C2A, -C2B
            pose_inverse/2,             % +A2B, -B2A
            pose_relative/3,            % +Frame2Map, +X2Map, -X2Frame
            quaternion_multiply/3,      % +Q1, +Q2, -Q
            quaternion_rotate/3,        % +Q, +Vector, -Rotated
            quaternion_yaw/2,           % +Q, -Yaw
            yaw_quaternion/2,           % +Yaw, -Q
            face_of_vector/2,           % +Vector, -Face
            scale_in_box/4,             % +U, +HalfFrom, +HalfTo, -U2
            reanchor/6,                 % +Surf2Map1, +Dims1, +Surf2Map2, +Dims2, +X2Map1, -X2Map2
            base_from_head/3,           % +Head2Map, +BackOffset, -Base2Map
            box_side/3,                 % +Point2Box, +Dims, -Side
            side_frame/4                % +Box2Map, +Dims, +Side, -Side2Map
          ]).
/** <module> Rigid transforms for the motion-parameter queries

A pose is `[X,Y,Z,QX,QY,QZ,QW]`: metres, quaternion x-y-z-w (the project's
one convention, see kb/pose.py). A pose named `a2b` maps coordinates in
frame `a` to frame `b`, so `cup2map` is the cup's pose in the map and
`pose_multiply(table2map, cup2table, cup2map)`.

Boxes (furniture, objects) are given by their centre pose and their
dimensions `[Depth, Width, Height]` along their own x, y and z axes.
*/

:- use_module(library(lists)).
:- use_module(library(apply)).

%!  quaternion_multiply(+Q1, +Q2, -Q) is det.
%
%   Q = Q1 * Q2 (first rotate by Q2, then by Q1), all x-y-z-w.
quaternion_multiply([X1,Y1,Z1,W1], [X2,Y2,Z2,W2], [X,Y,Z,W]) :-
    X is W1*X2 + X1*W2 + Y1*Z2 - Z1*Y2,
    Y is W1*Y2 - X1*Z2 + Y1*W2 + Z1*X2,
    Z is W1*Z2 + X1*Y2 - Y1*X2 + Z1*W2,
    W is W1*W2 - X1*X2 - Y1*Y2 - Z1*Z2.

quaternion_conjugate([X,Y,Z,W], [NX,NY,NZ,W]) :-
    NX is -X, NY is -Y, NZ is -Z.

quaternion_normalise([X,Y,Z,W], [NX,NY,NZ,NW]) :-
    N is sqrt(X*X + Y*Y + Z*Z + W*W),
    (   N < 1.0e-9
    ->  domain_error(non_zero_quaternion, [X,Y,Z,W])
    ;   NX is X/N, NY is Y/N, NZ is Z/N, NW is W/N
    ).

%!  quaternion_rotate(+Q, +Vector, -Rotated) is det.
%
%   Rotated = Q applied to the 3-vector Vector.
quaternion_rotate([QX,QY,QZ,QW], [VX,VY,VZ], [RX,RY,RZ]) :-
    % v' = v + 2w (q x v) + 2 q x (q x v)
    CX is QY*VZ - QZ*VY, CY is QZ*VX - QX*VZ, CZ is QX*VY - QY*VX,
    DX is QY*CZ - QZ*CY, DY is QZ*CX - QX*CZ, DZ is QX*CY - QY*CX,
    RX is VX + 2*(QW*CX + DX),
    RY is VY + 2*(QW*CY + DY),
    RZ is VZ + 2*(QW*CZ + DZ).

%!  pose_multiply(+A2B, +C2A, -C2B) is det.
%
%   Composition: C2B maps frame C to B through A.
pose_multiply([AX,AY,AZ|AQ], [CX,CY,CZ|CQ], [X,Y,Z|Q]) :-
    quaternion_rotate(AQ, [CX,CY,CZ], [RX,RY,RZ]),
    X is AX + RX, Y is AY + RY, Z is AZ + RZ,
    quaternion_multiply(AQ, CQ, Q0),
    quaternion_normalise(Q0, Q).

%!  pose_inverse(+A2B, -B2A) is det.
pose_inverse([X,Y,Z|Q], [IX,IY,IZ|QI]) :-
    quaternion_normalise(Q, QN),
    quaternion_conjugate(QN, QI),
    quaternion_rotate(QI, [X,Y,Z], [RX,RY,RZ]),
    IX is -RX, IY is -RY, IZ is -RZ.

%!  pose_relative(+Frame2Map, +X2Map, -X2Frame) is det.
%
%   X's pose in Frame: inverse(Frame2Map) * X2Map.
pose_relative(F2M, X2M, X2F) :-
    pose_inverse(F2M, M2F),
    pose_multiply(M2F, X2M, X2F).

%!  quaternion_yaw(+Q, -Yaw) is det.
%
%   Heading (radians, about +z) of the frame's x axis projected onto
%   the floor. For a camera, the x axis is its view axis.
quaternion_yaw(Q, Yaw) :-
    quaternion_rotate(Q, [1.0, 0.0, 0.0], [VX, VY, _]),
    Yaw is atan2(VY, VX).

%!  yaw_quaternion(+Yaw, -Q) is det.
%
%   The rotation by Yaw radians about +z.
yaw_quaternion(Yaw, [0.0, 0.0, QZ, QW]) :-
    QZ is sin(Yaw/2),
    QW is cos(Yaw/2).

%!  face_of_vector(+Vector, -Face) is det.
%
%   The face of a box that Vector (in the box's frame, from its centre)
%   points through: the component largest in magnitude, on the side of
%   its sign, +z `top`, -z `bottom`, -x `front`, +x `back`, +y
%   `'left-side'`, -y `'right-side'`. An exact tie of magnitudes goes to
%   the first axis in x, y, z order. kb.pose.face_of_vector is the same
%   rule in Python (tests/queries/test_face_rule.py compares the two).
%
%   @error domain_error(non_zero_vector, Vector) if Vector is zero.
face_of_vector([X,Y,Z], Face) :-
    AX is abs(X), AY is abs(Y), AZ is abs(Z),
    (   AX >= AY, AX >= AZ
    ->  (   AX > 0
        ->  ( X > 0 -> Face = back ; Face = front )
        ;   domain_error(non_zero_vector, [X,Y,Z])
        )
    ;   AY >= AZ
    ->  ( Y > 0 -> Face = 'left-side' ; Face = 'right-side' )
    ;   ( Z > 0 -> Face = top ; Face = bottom )
    ).

%!  scale_in_box(+U, +HalfFrom, +HalfTo, -U2) is det.
%
%   Map a coordinate U along one axis of a box of half extent HalfFrom
%   onto a box of half extent HalfTo: inside the box it scales with the
%   box (U2 = U * HalfTo/HalfFrom), outside it keeps its distance from
%   the nearer face (U2 = sign(U) * (HalfTo + |U| - HalfFrom)). So an
%   object on a longer counter moves with the counter, and a person in
%   front of it stays as far from its edge.
scale_in_box(U, HalfFrom, HalfTo, U2) :-
    (   HalfFrom =< 0
    ->  U2 = U
    ;   abs(U) =< HalfFrom
    ->  U2 is U * HalfTo / HalfFrom
    ;   U2 is sign(U) * (HalfTo + abs(U) - HalfFrom)
    ).

%!  reanchor(+Surf2Map1, +Dims1, +Surf2Map2, +Dims2, +X2Map1, -X2Map2) is det.
%
%   Transfer X from a supporting surface in one map to a surface of the
%   same class in another: X2Map2 = Surf2Map2 * scaled(inverse(Surf2Map1)
%   * X2Map1). The scaling maps x and y with scale_in_box/4 over the
%   surfaces' depth and width and keeps the height above the top face
%   (z2 = z - H1/2 + H2/2); the orientation relative to the surface is
%   kept.
reanchor(S1, [D1,W1,H1], S2, [D2,W2,H2], X1, X2) :-
    pose_relative(S1, X1, [RX,RY,RZ|RQ]),
    HD1 is D1/2, HD2 is D2/2, HW1 is W1/2, HW2 is W2/2,
    scale_in_box(RX, HD1, HD2, SX),
    scale_in_box(RY, HW1, HW2, SY),
    SZ is RZ - H1/2 + H2/2,
    pose_multiply(S2, [SX,SY,SZ|RQ], X2).

%!  base_from_head(+Head2Map, +BackOffset, -Base2Map) is det.
%
%   A robot base pose from a person's head (camera) pose: projected to
%   the floor (z = 0), levelled (yaw only, from the camera's view axis
%   +x), and moved BackOffset metres back against the view direction.
base_from_head([HX,HY,_|Q], Offset, [BX,BY,0.0|BQ]) :-
    quaternion_yaw(Q, Yaw),
    BX is HX - Offset*cos(Yaw),
    BY is HY - Offset*sin(Yaw),
    yaw_quaternion(Yaw, BQ).

%!  box_side(+Point2Box, +Dims, -Side) is det.
%
%   The vertical face of a box nearest to a point given in the box's
%   frame, judged relative to the box's half extents: `'+x'`, `'-x'`,
%   `'+y'` or `'-y'`.
box_side([X,Y|_], [D,W|_], Side) :-
    NX is abs(X)/max(D/2, 1.0e-6),
    NY is abs(Y)/max(W/2, 1.0e-6),
    (   NX >= NY
    ->  ( X >= 0 -> Side = '+x' ; Side = '-x' )
    ;   ( Y >= 0 -> Side = '+y' ; Side = '-y' )
    ).

%!  side_frame(+Box2Map, +Dims, +Side, -Side2Map) is det.
%
%   The frame of a person at one side of a box (a table): origin at the
%   middle of that edge on the top face, x pointing into the box (the
%   person's view), y to the person's left, z up.
side_frame(Box, [D,W,H], Side, Frame) :-
    side_origin_yaw(Side, D, W, OX, OY, Yaw),
    OZ is H/2,
    yaw_quaternion(Yaw, Q),
    pose_multiply(Box, [OX,OY,OZ|Q], Frame).

side_origin_yaw('+x', D, _, OX, 0.0, Yaw) :- OX is D/2, Yaw is pi.
side_origin_yaw('-x', D, _, OX, 0.0, 0.0) :- OX is -D/2.
side_origin_yaw('+y', _, W, 0.0, OY, Yaw) :- OY is W/2, Yaw is -pi/2.
side_origin_yaw('-y', _, W, 0.0, OY, Yaw) :- OY is -W/2, Yaw is pi/2.
