:- module(demonstrations,
          [ vr_demonstration/3,                 % +ObjectType, +Options, -Demonstration
            vr_demo/3,                          % +TypeIRI, +Options, -Demonstration
            default_lookback/1,                 % ?Seconds
            contact_surface/7,                  % +Ep, +Obj, +Class, +T, +Before, +After, -Surface
            head_actor/2,                       % +Episode, -Head
            surface_pose/4                      % +Episode, +Surface, +Time, -Pose
          ]).
/** <module> VR demonstrations: grasps, their contact surfaces, the person's head

A demonstration is one VR grasp of an object in the table-setting
context, with the supporting surfaces it was taken from and put on.
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module(library(option)).
:- use_module(library(solution_sequences)).
:- use_module('../kb', [actor_pose/4]).
:- use_module(robot_knowledge, [kr/2, type_iri/2]).

:- multifile kb_facts:episode/2, kb_facts:environment/2, kb_facts:map_object/4, kb_facts:event/4,
    kb_facts:inst/2, kb_facts:triple/3, kb_facts:track/3, kb_facts:dims/4, kb_facts:sub/2,
    kb_facts:subprop/2.

%!  default_lookback(?Seconds) is det.
%
%   The default of the lookback(Seconds) option: how long a contact may
%   end before a grasp starts and still give the supporting surface. The
%   engine sets it from the settings (KB_CONTACT_LOOKBACK).
:- dynamic default_lookback/1.
default_lookback(0.1).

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
%   Hand is the performing hand or `none`. Options (batch, destination,
%   lookback) as for motion_parameter/4 (queries/params.pl).
vr_demonstration(Type, Opts, Demo) :-
    type_iri(Type, TypeIRI),
    vr_demo(TypeIRI, Opts, Demo).

%!  vr_demo(+TypeIRI, +Options, -Demonstration) is nondet.
%
%   vr_demonstration/3 for a resolved class IRI.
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

%!  contact_surface(+Ep, +Obj, +Class, +T, +Before, +After, -Surface) is semidet.
%
%   The surface of Class in contact with Obj at T, where the contact may have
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

%!  head_actor(+Episode, -Head) is semidet.
%
%   Head is the head (camera) of an episode: the tracked CharacterCamera.
%   Tabled: the answers depend only on the loaded facts, and the engine
%   abolishes all tables when it loads other facts.
:- table head_actor/2 as shared.
head_actor(Ep, Head) :-
    kr('CharacterCamera', Camera),
    kb_facts:track(Ep, Head, _),
    once(( kb_facts:inst(Head, C), kb_facts:sub(C, Camera) )), !.

%!  surface_pose(+Episode, +Surface, +Time, -Pose) is det.
%
%   The pose of a surface in a VR episode: tracked, else as in its map.
surface_pose(Ep, Surface, T, Pose) :-
    (   actor_pose(Ep, Surface, T, Pose0)
    ->  Pose = Pose0
    ;   once(kb_facts:map_object(Ep, _, Surface, Pose))
    ).
