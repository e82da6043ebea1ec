:- module(environments,
          [ environment/1,                      % ?Environment
            environment_object/4,               % ?Environment, ?Object, ?Class, ?Pose
            env_map/2,                          % +Name, -MapIRI
            env_surface/5,                      % +Map, +Class, -Surface, -Pose, -Dims
            object_dims/2,                      % +Object, -Dims
            direct_class/2,                     % +Instance, -Class
            obstacle/4,                         % +Map, -Object, -Pose, -Dims
            room/5,                             % +Map, -Xmin, -Ymin, -Xmax, -Ymax
            surface_below/5                     % +Map, +Pose, +Class, -SurfacePose, -Dims
          ]).
/** <module> Environments: the semantic maps, their surfaces and furniture

An environment is a semantic map in the memory: a map ingested on its
own (the robot's kitchens) or the map of a VR episode. Poses are
`[X,Y,Z,QX,QY,QZ,QW]` in the map (metres, quaternion x-y-z-w), boxes
`[Depth, Width, Height]` along the object's own axes.
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module(library(solution_sequences)).
:- use_module('../kb', [kb_resolve/2]).
:- use_module('../transform', [pose_relative/3]).
:- use_module(robot_knowledge, [kr/2]).

:- multifile kb_facts:episode/2, kb_facts:environment/2, kb_facts:map_object/4, kb_facts:event/4,
    kb_facts:inst/2, kb_facts:triple/3, kb_facts:track/3, kb_facts:dims/4, kb_facts:sub/2,
    kb_facts:subprop/2.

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

%!  env_map(+Name, -MapIRI) is det.
%
%   The map of Name: a map IRI, an environment's tag, or a VR episode
%   (its map).
%
%   @error existence_error(environment, Name) for another name.
env_map(Name, Map) :-
    must_be(nonvar, Name),
    kb_resolve(Name, I),
    (   kb_facts:map_object(_, I, _, _)
    ->  Map = I
    ;   kb_facts:episode(I, _), kb_facts:map_object(I, M, _, _)
    ->  Map = M
    ;   existence_error(environment, Name)
    ).

%!  env_surface(+Map, +Class, -Surface, -Pose, -Dims) is nondet.
%
%   A supporting surface of Class or a subclass of it in the map, with
%   its pose and box. The surfaces of a map are tabled (env_surfaces/3).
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

%!  object_dims(+Object, -Dims) is semidet.
%
%   Dims is `[Depth, Width, Height]` of a map object, metres.
object_dims(O, [D,W,H]) :- once(kb_facts:dims(O, D, W, H)).

%!  direct_class(+Instance, -Class) is semidet.
%
%   Class is the first asserted class of Instance.
direct_class(I, C) :- once(kb_facts:inst(I, C)).

%!  obstacle(+Map, -Object, -Pose, -Dims) is nondet.
%
%   The boxes a robot base must not overlap: all furniture but the floor.
obstacle(Map, O, Pose, Dims) :-
    kr('Floor', Floor),
    distinct(O, kb_facts:map_object(_, Map, O, _)),
    \+ ( kb_facts:inst(O, C), kb_facts:sub(C, Floor) ),
    once(kb_facts:map_object(_, Map, O, Pose)),
    object_dims(O, Dims).

%!  room(+Map, -Xmin, -Ymin, -Xmax, -Ymax) is semidet.
%
%   The floor's rectangle (metres, map), if the map has a floor.
room(Map, X0, Y0, X1, Y1) :-
    kr('Floor', Floor),
    kb_facts:map_object(_, Map, F, [X,Y|_]),
    kb_facts:inst(F, C), kb_facts:sub(C, Floor), !,
    object_dims(F, [D,W,_]),
    X0 is X - D/2, X1 is X + D/2, Y0 is Y - W/2, Y1 is Y + W/2.

%!  surface_below(+Map, +Pose, +Class, -SurfacePose, -Dims) is det.
%
%   The supporting surface whose top Pose stands over (5 cm of slack), the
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
