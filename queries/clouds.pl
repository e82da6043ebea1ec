:- module(kb_clouds,
          [ object_point_cloud/3,       % ?Episode, ?Object, -Cloud
            point_cloud_size/2,         % +Cloud, -N
            point_cloud_centroid/2,     % +Cloud, -Centroid
            point_cloud_bounding_box/3, % +Cloud, -Min, -Max
            point_cloud_points/2,       % +Cloud, -Points
            shape_grasp/5,              % +Episode, +Object, -Class, -GraspPose, -MatchRate
            shape_grasp_plan/3,         % +Episode, +Object, -Plan
            grasp_plan_property/3       % +Plan, ?Key, ?Value
          ]).
/** <module> The objects' stored point clouds and the grasps planned from them

A demonstration episode may store the merged point cloud of an object
(`PointClouds/<Object>.ply` at ingest: metres, map frame, at t = 0). A
cloud is the term

    point_cloud(Episode, Object, N, Centroid, Min, Max)

(Episode and Object IRIs, N points, `[X,Y,Z]` centroid and bounding-box
corners); its points are read from the memory only when asked for
(point_cloud_points/2). The memory answers through the foreign predicate
user:kb_cloud_call/2 (queries/_clouds.py); shape_grasp_plan/3 (and
shape_grasp/5, a part of its plan) asks the shape-grasp learner through
user:kb_shape_grasp_call/2, which the service registers
(learners/shape_grasp/). A plan is the term

    grasp_plan(Class, GraspPose, MatchRate, Demonstration, Preshape,
               Closure, Squeeze, Trajectory)

read with grasp_plan_property/3: what `POST /api/grasps/plan` answers.
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module(library(apply)).
:- use_module(library(http/json)).
:- use_module(kb, [kb_resolve/2]).

%!  object_point_cloud(?Episode, ?Object, -Cloud) is nondet.
%
%   Cloud is the stored point cloud of Object in Episode (see the module
%   documentation for its term). Episode may be an IRI or a tag; Object an
%   IRI or a name kb_resolve/2 resolves.
%
%   @error existence_error(episode, Episode) if Episode is bound and unknown.
object_point_cloud(Ep, Obj, point_cloud(E, O, N, C, Min, Max)) :-
    (   nonvar(Ep) -> kb:episode_key(Ep, E, Tag) ; true ),
    (   nonvar(Obj) -> kb_resolve(Obj, O) ; true ),
    cloud_call(json([op=list]), Index),
    member(D, Index),
    get_dict(tag, D, Tag),
    kb_facts:episode(E, Tag),
    get_dict(object, D, O),
    get_dict(n, D, N),
    get_dict(centroid, D, C),
    get_dict(min, D, Min),
    get_dict(max, D, Max),
    (   var(Ep) -> Ep = E ; true ),
    (   var(Obj) -> Obj = O ; true ).

%!  point_cloud_size(+Cloud, -N) is det.
%
%   N is the number of points of Cloud.
point_cloud_size(point_cloud(_, _, N, _, _, _), N0) :- !, N0 = N.
point_cloud_size(Cloud, _) :- type_error(point_cloud, Cloud).

%!  point_cloud_centroid(+Cloud, -Centroid) is det.
%
%   Centroid is the mean `[X,Y,Z]` of Cloud's points (metres, map).
point_cloud_centroid(point_cloud(_, _, _, C, _, _), C0) :- !, C0 = C.
point_cloud_centroid(Cloud, _) :- type_error(point_cloud, Cloud).

%!  point_cloud_bounding_box(+Cloud, -Min, -Max) is det.
%
%   Min and Max are the corners `[X,Y,Z]` of Cloud's axis-aligned
%   bounding box in the map.
point_cloud_bounding_box(point_cloud(_, _, _, _, Min, Max), Min0, Max0) :- !, Min0 = Min, Max0 = Max.
point_cloud_bounding_box(Cloud, _, _) :- type_error(point_cloud, Cloud).

%!  point_cloud_points(+Cloud, -Points) is det.
%
%   Points is the list of Cloud's points `[X,Y,Z]`, in the stored order.
point_cloud_points(point_cloud(E, O, _, _, _, _), Points) :- !,
    kb_facts:episode(E, Tag),
    local_name(O, Local),
    cloud_call(json([op=points, tag=Tag, object=Local]), Flat),
    triples(Flat, Points).
point_cloud_points(Cloud, _) :- type_error(point_cloud, Cloud).

%!  shape_grasp(+Episode, +Object, -Class, -GraspPose, -MatchRate) is semidet.
%
%   The class, grasp pose and match rate of shape_grasp_plan/3's plan for
%   Object's stored cloud: Class the class the learner recognises from the
%   object's stored views (an IRI), GraspPose the hand's tool frame
%   `[X,Y,Z,QX,QY,QZ,QW]` in the map, MatchRate the fraction of the best
%   demonstration's cloud that lands on this one. Fails when no learner is
%   registered (the service registers one).
%
%   @error model_error(Message) if the learner cannot plan (no
%   demonstration of the class, no cloud of Object).
shape_grasp(Ep, Obj, Class, Pose, Rate) :-
    shape_grasp_plan(Ep, Obj, grasp_plan(Class, Pose, Rate, _, _, _, _, _)).

%!  shape_grasp_plan(+Episode, +Object, -Plan) is semidet.
%
%   Plan is the shape-grasp learner's plan for Object's stored cloud
%   against the demonstrations of the other episodes (see the module
%   documentation for its term, grasp_plan_property/3 for its parts).
%   Fails when no learner is registered.
%
%   @error model_error(Message) if the learner cannot plan.
shape_grasp_plan(Ep, Obj, grasp_plan(Class, Pose, Rate, Demo, Pre, Clo, Sq, Traj)) :-
    kb:episode_key(Ep, _, Tag),
    must_be(nonvar, Obj),
    kb_resolve(Obj, O),
    local_name(O, Local),
    current_predicate(user:kb_shape_grasp_call/2),
    request_text(json([tag=Tag, object=Local]), Request),
    user:kb_shape_grasp_call(Request, Answer),
    answer_json(Answer, Json),
    get_dict(class, Json, Local0),
    atom_concat('http://knowrob.org/kb/knowrob.owl#', Local0, Class),
    get_dict(grasp_pose, Json, Pose),
    get_dict(match_rate, Json, Rate),
    get_dict(episode, Json, DemoTag),
    kb:episode_key(DemoTag, Demo, _),
    get_dict(preshape, Json, Pre),
    get_dict(closure, Json, Clo),
    get_dict(squeeze, Json, Sq0),
    ( Sq0 == null -> Sq = [] ; Sq = Sq0 ),
    get_dict(trajectory, Json, Traj).

%!  grasp_plan_property(+Plan, ?Key, ?Value) is nondet.
%
%   Value is Plan's part Key: `class` (IRI), `grasp_pose` (the tool
%   frame `[X,Y,Z,QX,QY,QZ,QW]`, map), `match_rate`, `demonstration` (the
%   episode IRI whose grasp was carried over), `preshape` and `closure`
%   (the hand's 16 joint angles, rad, before the approach and closed as
%   demonstrated), `squeeze` (the 16 joints' squeeze depths the
%   demonstration recorded, rad; `[]` when it recorded none) and
%   `trajectory` (the approach: rows `[T,X,Y,Z,QX,QY,QZ,QW]`, seconds
%   from its start and the tool frame in the map, start first).
%
%   @error type_error(grasp_plan, Plan) if Plan is not a plan.
grasp_plan_property(Plan, Key, Value) :-
    (   Plan = grasp_plan(_, _, _, _, _, _, _, _)
    ->  true
    ;   type_error(grasp_plan, Plan)
    ),
    plan_arg(Key, N),
    arg(N, Plan, Value).

plan_arg(class, 1).
plan_arg(grasp_pose, 2).
plan_arg(match_rate, 3).
plan_arg(demonstration, 4).
plan_arg(preshape, 5).
plan_arg(closure, 6).
plan_arg(squeeze, 7).
plan_arg(trajectory, 8).

cloud_call(Term, Json) :-
    current_predicate(user:kb_cloud_call/2),
    request_text(Term, Request),
    user:kb_cloud_call(Request, Answer),
    answer_json(Answer, Json).

request_text(Term, Text) :-
    with_output_to(string(Text), json_write(current_output, Term, [width(0)])).

answer_json(Answer, Json) :-
    atom_json_dict(Answer, Json, [value_string_as(atom)]),
    (   is_dict(Json), get_dict(error, Json, Message)
    ->  throw(error(model_error(Message), _))
    ;   true
    ).

local_name(IRI, Local) :-
    (   sub_atom(IRI, B, 1, _, '#'), \+ ( sub_atom(IRI, B2, 1, _, '#'), B2 > B )
    ->  B1 is B + 1,
        sub_atom(IRI, B1, _, 0, Local)
    ;   Local = IRI
    ).

triples([], []).
triples([X,Y,Z|Rest], [[X,Y,Z]|Ps]) :-
    triples(Rest, Ps).
