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
:- use_module(library(apply)).
:- use_module(library(http/json)).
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
%   The robot bodies the parameters know, one per data file
%   ontology/robots/<Robot>.json (its README gives each key's unit and
%   meaning; sim/robot/robots.py reads the same files). The facts are
%   made from the files when this module loads; Properties has a term per
%   key after `name`, in the files' order, named as the key:
%   `urdf(File)`; `footprint(Length, Width)` (the base's floor rectangle,
%   full sizes: code that needs half sizes halves them);
%   `vr_base_offset(M)` (how far the base stands back from a person's
%   projected head, the one per-robot constant of the VR rules);
%   `reach(Min, Max)` (the heuristics' ring of base-to-target distances);
%   `grasp_distance(Min, Max)` (the base-to-target distances at which the
%   arms grasp and place over a counter: bases for grasping and placing
%   transferred from VR are moved along the line to the target into this
%   window; bench/bench_reach.py measures it); `arm_length(M)` (shoulder
%   to tool, arm straight); `arm_shift(M)` (how far aside of the target a
%   base for grasping or placing with a given arm stands, so that the
%   target is in front of that arm: bench/bench_reach.py finds it helps
%   the PR2, not Boxy); `camera_height(M)`; `max_perception_distance(M)`;
%   `field_of_view(HorizontalDeg, VerticalDeg)`; `torso_default(M)`;
%   `park(Angles)` and `rest(Angles)` (the left arm's, radians);
%   `arms(Arms)`; `grasps(Grasps)` (the grasps the body can do). Lengths
%   are metres.

%   body_key(?Key, ?Kind): the keys of a robot body's file after `name`,
%   in the files' order, and the kind of each one's value.
body_key(urdf, atom).
body_key(footprint, pair).
body_key(vr_base_offset, number).
body_key(reach, pair).
body_key(grasp_distance, pair).
body_key(arm_length, number).
body_key(arm_shift, number).
body_key(camera_height, number).
body_key(max_perception_distance, number).
body_key(field_of_view, pair).
body_key(torso_default, number).
body_key(park, joints).
body_key(rest, joints).
body_key(arms, atoms).
body_key(grasps, atoms).

term_expansion(robot_bodies, Clauses) :-
    prolog_load_context(directory, Dir),
    atomic_list_concat([Dir, '/../../ontology/robots'], BodyDir),
    absolute_file_name(BodyDir, Abs, [file_type(directory)]),
    directory_files(Abs, Entries),
    msort(Entries, Sorted),
    findall(robot_body(Name, Props),
            ( member(Entry, Sorted),
              file_name_extension(Name, json, Entry),
              directory_file_path(Abs, Entry, File),
              \+ hand_file(File),
              body_file(File, Name, Props) ),
            Clauses),
    (   Clauses == []
    ->  existence_error(robot_files, Abs)
    ;   true
    ).

%   hand_file(+File): File describes a hand (a `joints` key, as
%   hand16.json of the grasp lab), not a mobile robot body.
hand_file(File) :-
    setup_call_cleanup(open(File, read, In, [encoding(utf8)]),
                       json_read_dict(In, Dict),
                       close(In)),
    get_dict(joints, Dict, _).

%   body_file(+File, +Name, -Props): the properties of the robot body
%   file File, which must name the robot Name.
body_file(File, Name, Props) :-
    setup_call_cleanup(open(File, read, In, [encoding(utf8)]),
                       json_read_dict(In, Dict),
                       close(In)),
    dict_pairs(Dict, _, Pairs),
    forall(member(K-_, Pairs),
           (   ( K == name ; body_key(K, _) )
           ->  true
           ;   body_error(File, K, domain_error(robot_file_key, K))
           )),
    body_value(File, Dict, name, atom, Name0),
    (   Name0 == Name
    ->  true
    ;   body_error(File, name, domain_error(Name, Name0))
    ),
    findall(P, ( body_key(K, Kind), body_value(File, Dict, K, Kind, V), body_term(Kind, K, V, P) ),
            Props).

body_value(File, Dict, Key, Kind, Value) :-
    (   get_dict(Key, Dict, V0)
    ->  true
    ;   body_error(File, Key, existence_error(key, Key))
    ),
    (   catch(body_kind(Kind, V0, Value), error(_, _), fail)
    ->  true
    ;   body_error(File, Key, type_error(Kind, V0))
    ).

body_kind(atom, S, A) :- string(S), atom_string(A, S).
body_kind(number, N, N) :- number(N).
body_kind(pair, [A, B], [A, B]) :- number(A), number(B).
body_kind(joints, Qs, Qs) :- length(Qs, 7), maplist(number, Qs).
body_kind(atoms, Ss, As) :- is_list(Ss), maplist(body_kind(atom), Ss, As).

body_term(pair, K, [A, B], P) :- !, P =.. [K, A, B].
body_term(_, K, V, P) :- P =.. [K, V].

body_error(File, Key, Formal) :-
    throw(error(Formal, context(robot_body/2, robot_file(File, Key)))).

robot_bodies.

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
