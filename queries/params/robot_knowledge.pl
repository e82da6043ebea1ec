:- module(robot_knowledge,
          [ kr/2,                               % ?Local, ?IRI
            type_iri/2,                         % +Type, -IRI
            robot_body/2,                       % ?Robot, ?Properties
            robot_property/2,                   % +Robot, ?Property
            object_model/4,                     % ?ObjectClass, ?Size, ?Grasps, ?Force
            object_grasps/2,                    % ?ObjectClass, ?Grasps
            type_model/4,                       % +TypeIRI, -Size, -Grasps, -Force
            handle_face/2                       % ?ClassIRI, ?Face
          ]).
/** <module> What the robot knows: its bodies, the object models, the names of classes

The per-robot constants the motion parameters use (robot_body/2), the
object knowledge (sizes, grasps, forces, handles) and the resolution of
class names to KnowRob IRIs.
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module('../kb', [kb_resolve/2]).

:- multifile kb_facts:sub/2.

%!  kr(?Local, ?IRI) is det.
%
%   IRI is the KnowRob (knowrob.owl#) IRI of the local name Local.
kr(Local, IRI) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', Local, IRI).

%!  type_iri(+Type, -IRI) is det.
%
%   IRI is the class a type name resolves to (kb_resolve/2).
%
%   @error existence_error(class, Type) if it names no class.
type_iri(Type, IRI) :-
    must_be(nonvar, Type),
    kb_resolve(Type, IRI),
    (   kb_facts:sub(IRI, _)
    ->  true
    ;   existence_error(class, Type)
    ).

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

%!  robot_property(+Robot, ?Property) is semidet.
%
%   Property is one of the properties of robot_body/2.
%
%   @error existence_error(robot, Robot) for an unknown robot.
robot_property(Robot, Prop) :-
    (   robot_body(Robot, Props)
    ->  memberchk(Prop, Props)
    ;   existence_error(robot, Robot)
    ).

		 /*******************************
		 *           OBJECTS            *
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
