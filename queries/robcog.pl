:- module(robcog,
          [ ep_inst/1,                  % ?Episode
            ep_tag/2,                   % ?Episode, ?Tag
            u_occurs/2,                 % ?Episode, ?Event
            u_occurs/4,                 % ?Episode, ?Event, ?Start, ?End
            u_occurs/5,                 % ?Episode, ?Event, ?Type, ?Start, ?End
            event_type/2,               % +Event, ?Type
            obj_type/2,                 % ?Object, ?Type
            acted_on/2,                 % +Event, ?ObjectType
            u_acted_on/2,               % +Event, ?ShortName
            performed_by/2,             % +Event, ?Hand
            in_contact/3,               % +Event, ?Type1, ?Type2
            actor_pose/4,               % +Episode, +Actor, +Time, -Pose
            actor_traj/6,               % +Episode, +Actor, +Start, +End, +DT, -Traj
            bone_pose/5,                % +Episode, +Actor, +Bone, +Time, -Pose
            bone_traj/7,                % +Episode, +Actor, +Bone, +Start, +End, +DT, -Traj
            bones_names/3,              % +Episode, +Actor, -Bones
            actor_traveled_distance/6,  % +Episode, +Actor, +Start, +End, +DT, -Distance
            actor_traveled_distance_xy/6 % +Episode, +Actor, +Start, +End, +DT, -Distance
          ]).
/** <module> The knowrob_robcog API over the memory

The predicates of knowrob_robcog (`robcog_games.pl`,
`robcog_mongo_queries.pl`) as its clients (CRAM's VR queries) call them,
answered from the memory instead of rdf_db and MongoDB. Load with
`:- use_module(library(robcog))` (the engine registers queries/ as a
`library` directory; so does loading kb.pl).

Where knowrob_robcog and the memory's predicates (kb.pl) disagree, this
module does as knowrob_robcog does:

  - no reasoning: types are the *direct* `rdf:type`s (`u_occurs/5` with a
    superclass finds nothing; use kb's type/2 for that);
  - event times are the timepoint IRIs of `knowrob:startTime`/`endTime`,
    not numbers;
  - a time given as a timepoint IRI (or any text) is read from the text
    after `timepoint_`, with everything but digits and `.` dropped, and
    rounded to milliseconds; a number is used as it is;
  - a pose lookup before the actor's first sample gives `Pose = []`
    (knowrob_robcog's empty array), not a failure;
  - trajectories are lists of poses without their time stamps.

Two differences remain: IRIs are the memory's canonical ones
(`knowrob_sim:`/`knowrob_u:` terms come back in `knowrob:`, one term for
the three spellings, as everywhere in the memory), and bones_names/3
lists the bones in the memory's (alphabetical) order, not the log's.

Name clash: kb.pl exports actor_pose/4 and bone_pose/5 too. The query
module `kb_query` imports this module's other predicates, keeps kb's
actor_pose/4 and bone_pose/5, and user queries call these two as
`robcog:actor_pose/4` and `robcog:bone_pose/5`. A module that imports kb
loads this one with `use_module(library(robcog), except([actor_pose/4,
bone_pose/5]))`; a module that does not gets all of them with
`use_module(library(robcog))`.
*/

:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(error)).
:- use_module(kb, [kb_resolve/2, property/3]).

rdf_type('http://www.w3.org/1999/02/22-rdf-syntax-ns#type').
named_individual('http://www.w3.org/2002/07/owl#NamedIndividual').
kr(Local, IRI) :- atom_concat('http://knowrob.org/kb/knowrob.owl#', Local, IRI).

%   has(?S, +PLocal, ?O): S has knowrob:PLocal (or a sub-property) O,
%   as rdf_has/3. Bound names are resolved by kb's property/3.
has(S, PLocal, O) :-
    kr(PLocal, P),
    property(S, P, O).

%   direct_type(?I, ?T): I's asserted rdf:type T (owl:NamedIndividual too).
direct_type(I, T) :-
    opt(I, II),
    opt(T, TI),
    rdf_type(P),
    kb_facts:triple(II, P, TI).

%   object_type(?I, ?T): direct_type/2 without owl:NamedIndividual.
object_type(I, T) :-
    direct_type(I, T),
    \+ named_individual(T).

opt(X, X) :- var(X), !.
opt(X, I) :- kb_resolve(X, I).

		 /*******************************
		 *       EPISODES & EVENTS      *
		 *******************************/

%!  ep_inst(?Episode) is nondet.
%
%   Episode is an individual typed `knowrob:UnrealExperiment` (one per
%   loaded VR episode; robot episodes and maps are not).
ep_inst(Ep) :-
    kr('UnrealExperiment', C),
    direct_type(Ep, C).

%!  ep_tag(?Episode, ?Tag) is nondet.
%
%   Tag (an atom) is the `knowrob:experiment` literal of Episode (`u_0`,
%   `'RvYS'`).
ep_tag(Ep, Tag) :-
    (   var(Tag) -> true ; must_be(atomic, Tag) ),
    has(Ep, experiment, Lit),
    atom_string(Tag, Lit).

%!  u_occurs(?Episode, ?Event) is nondet.
%
%   Event is a `knowrob:subAction` of Episode.
u_occurs(Ep, Ev) :-
    has(Ep, subAction, Ev).

%!  u_occurs(?Episode, ?Event, ?Start, ?End) is nondet.
%
%   As u_occurs/2, with Start and End the event's timepoint IRIs (e.g.
%   `'http://knowrob.org/kb/unreal_log.owl#timepoint_10.316236'`), not
%   numbers: convert them with time_value/2. Events without an end time
%   are left out, as in knowrob_robcog.
u_occurs(Ep, Ev, Start, End) :-
    has(Ep, subAction, Ev),
    has(Ev, startTime, Start),
    has(Ev, endTime, End).

%!  u_occurs(?Episode, ?Event, ?Type, ?Start, ?End) is nondet.
%
%   As u_occurs/4, with Type a *direct* rdf:type of Event (no subclass
%   reasoning; `owl:NamedIndividual` is one of them when the log says so).
u_occurs(Ep, Ev, Type, Start, End) :-
    has(Ep, subAction, Ev),
    direct_type(Ev, Type),
    has(Ev, startTime, Start),
    has(Ev, endTime, End).

%!  event_type(+Event, ?Type) is nondet.
%
%   Type is a direct rdf:type of Event, `owl:NamedIndividual` included.
event_type(Ev, Type) :-
    direct_type(Ev, Type).

%!  obj_type(?Object, ?Type) is nondet.
%
%   Type is a direct rdf:type of Object other than `owl:NamedIndividual`.
obj_type(Obj, Type) :-
    object_type(Obj, Type).

%!  acted_on(+Event, ?ObjectType) is nondet.
%
%   ObjectType is a direct type of the `knowrob:objectActedOn` of Event.
acted_on(Ev, Type) :-
    has(Ev, objectActedOn, Obj),
    object_type(Obj, Type).

%!  u_acted_on(+Event, ?ShortName) is nondet.
%
%   ShortName is the local name of the object Event acts on (the part of
%   its IRI after `#`): the actor name of the pose predicates.
u_acted_on(Ev, Name) :-
    has(Ev, objectActedOn, Obj),
    local_name(Obj, Name).

%!  performed_by(+Event, ?Hand) is nondet.
%
%   Hand is the `knowrob:performedBy` of Event (absent in 2016 logs).
performed_by(Ev, Hand) :-
    has(Ev, performedBy, Hand).

%!  in_contact(+Event, ?Type1, ?Type2) is nondet.
%
%   Event has two distinct `inContact` participants of direct types Type1
%   and Type2 (both orders). The `knowrob_sim:`, `knowrob_u:` and
%   `knowrob:` spellings of inContact are one property here, so the 2016
%   logs answer too (knowrob_robcog itself asks only `knowrob_u:`).
in_contact(Ev, T1, T2) :-
    has(Ev, inContact, O1),
    has(Ev, inContact, O2),
    O1 \== O2,
    object_type(O1, T1),
    object_type(O2, T2).

local_name(IRI, Name) :-
    (   sub_atom(IRI, _, _, _, '#')
    ->  atomic_list_concat(Parts, '#', IRI),
        last(Parts, Name)
    ;   file_base_name(IRI, Name)
    ).

		 /*******************************
		 *             POSES            *
		 *******************************/

%!  actor_pose(+Episode, +Actor, +Time, -Pose) is det.
%
%   Pose `[X,Y,Z,QX,QY,QZ,QW]` of Actor (its short name, or any name of
%   the individual) at Time: the latest sample at or before Time, or `[]`
%   before the first sample (knowrob_robcog). Time is a timepoint IRI
%   (rounded to milliseconds, as knowrob_robcog does) or a number (used as
%   it is). Episode is the experiment IRI or its tag.
%
%   @error existence_error(episode, Episode) if Episode is unknown.
actor_pose(Ep, Actor, Time, Pose) :-
    robcog_time(Time, T),
    (   actor_track(Ep, Actor, Tag, Track),
        user:kb_pose_at(Tag, Track, T, Pose0)
    ->  Pose = Pose0
    ;   Pose = []
    ).

%!  bone_pose(+Episode, +Actor, +Bone, +Time, -Pose) is det.
%
%   As actor_pose/4 for one bone (`palm_r`, …) of a skeletal actor.
bone_pose(Ep, Actor, Bone, Time, Pose) :-
    robcog_time(Time, T),
    (   bone_track(Ep, Actor, Bone, Tag, Track),
        user:kb_pose_at(Tag, Track, T, Pose0)
    ->  Pose = Pose0
    ;   Pose = []
    ).

%!  actor_traj(+Episode, +Actor, +Start, +End, +DT, -Traj) is det.
%
%   Traj is the list of poses of Actor sampled at Start =< T =< End,
%   oldest first, decimated: a sample is kept when it is more than DT
%   seconds after the last kept one, counting from time 0 (as
%   knowrob_robcog, so a first sample at T =< DT is dropped). With no
%   sample in the window, Traj is `[Pose]`, Pose the actor's pose at
%   Start (`[]` before its first sample). Start and End are read as in
%   actor_pose/4.
actor_traj(Ep, Actor, Start, End, DT, Traj) :-
    must_be(number, DT),
    window(Start, End, T0, T1),
    (   actor_track(Ep, Actor, Tag, Track)
    ->  traj(Tag, Track, T0, T1, DT, Traj0)
    ;   Traj0 = []
    ),
    (   Traj0 == []
    ->  actor_pose(Ep, Actor, T0, Pose),
        Traj = [Pose]
    ;   Traj = Traj0
    ).

%!  bone_traj(+Episode, +Actor, +Bone, +Start, +End, +DT, -Traj) is det.
%
%   As actor_traj/6 for one bone of a skeletal actor.
bone_traj(Ep, Actor, Bone, Start, End, DT, Traj) :-
    must_be(number, DT),
    window(Start, End, T0, T1),
    (   bone_track(Ep, Actor, Bone, Tag, Track)
    ->  traj(Tag, Track, T0, T1, DT, Traj0)
    ;   Traj0 = []
    ),
    (   Traj0 == []
    ->  bone_pose(Ep, Actor, Bone, T0, Pose),
        Traj = [Pose]
    ;   Traj = Traj0
    ).

%!  bones_names(+Episode, +Actor, -Bones) is det.
%
%   Bones is the list of the bone names of Actor (`[]` for an actor
%   without bones), in the memory's alphabetical order.
bones_names(Ep, Actor, Bones) :-
    episode_key(Ep, E, _),
    actor_iri(E, Actor, A),
    findall(B, kb_facts:bone(E, A, B, _), Bones0),
    sort(Bones0, Bones).

%!  actor_traveled_distance(+Episode, +Actor, +Start, +End, +DT, -Distance) is det.
%
%   Distance (metres) along the positions of actor_traj/6's decimated
%   samples in [Start, End]; 0.0 when there are fewer than two.
actor_traveled_distance(Ep, Actor, Start, End, DT, D) :-
    traveled(Ep, Actor, Start, End, DT, xyz, D).

%!  actor_traveled_distance_xy(+Episode, +Actor, +Start, +End, +DT, -Distance) is det.
%
%   As actor_traveled_distance/6, in the XY plane (heights ignored).
actor_traveled_distance_xy(Ep, Actor, Start, End, DT, D) :-
    traveled(Ep, Actor, Start, End, DT, xy, D).

traveled(Ep, Actor, Start, End, DT, Dims, D) :-
    must_be(number, DT),
    window(Start, End, T0, T1),
    (   actor_track(Ep, Actor, Tag, Track)
    ->  traj(Tag, Track, T0, T1, DT, Traj)
    ;   Traj = []
    ),
    path_length(Traj, Dims, 0.0, D).

path_length([P0, P1|Ps], Dims, D0, D) :- !,
    step(Dims, P0, P1, S),
    D1 is D0 + S,
    path_length([P1|Ps], Dims, D1, D).
path_length(_, _, D, D).

step(xyz, [X0,Y0,Z0|_], [X1,Y1,Z1|_], S) :- S is sqrt((X1-X0)**2 + (Y1-Y0)**2 + (Z1-Z0)**2).
step(xy, [X0,Y0|_], [X1,Y1|_], S) :- S is sqrt((X1-X0)**2 + (Y1-Y0)**2).

%   traj(+Tag, +Track, +T0, +T1, +DT, -Poses): the samples in [T0, T1],
%   decimated from time 0 as knowrob_robcog's GetActorTraj.
traj(Tag, Track, T0, T1, DT, Poses) :-
    user:kb_pose_range(Tag, Track, T0, T1, Flat),
    decimate(Flat, 0.0, DT, Poses).

decimate([], _, _, []).
decimate([T,X,Y,Z,A,B,C,D|Rest], Prev, DT, Poses) :-
    (   T - Prev > DT
    ->  Poses = [[X,Y,Z,A,B,C,D]|Poses1],
        decimate(Rest, T, DT, Poses1)
    ;   decimate(Rest, Prev, DT, Poses)
    ).

window(Start, End, T0, T1) :-
    robcog_time(Start, T0),
    robcog_time(End, T1).

%   robcog_time(+Time, -Seconds): a number as it is; text (a timepoint
%   IRI) as knowrob_robcog's parser: after `timepoint_`, only digits and
%   `.`, rounded to milliseconds.
robcog_time(T, S) :-
    number(T), !,
    S = T.
robcog_time(T, _) :-
    var(T), !,
    instantiation_error(T).
robcog_time(T, S) :-
    (   catch(text_to_string(T, Str), _, fail),
        (   sub_string(Str, B, 10, _, "timepoint_")
        ->  A is B + 10,
            sub_string(Str, A, _, 0, Num0)
        ;   Num0 = Str
        ),
        string_codes(Num0, Cs0),
        include([C]>>( code_type(C, digit) ; C == 0'. ), Cs0, Cs),
        catch(number_codes(V, Cs), _, fail)
    ->  S is round(V * 1000) / 1000
    ;   type_error(time, T)
    ).

actor_track(Ep, Actor, Tag, Track) :-
    episode_key(Ep, E, Tag),
    actor_iri(E, Actor, A),
    kb_facts:track(E, A, Track), !.

bone_track(Ep, Actor, Bone, Tag, Track) :-
    must_be(atom, Bone),
    episode_key(Ep, E, Tag),
    actor_iri(E, Actor, A),
    kb_facts:bone(E, A, Bone, Track), !.

%   actor_iri(+E, +Actor, -A): the actor individual of a short name (the
%   raw log's key, matched exactly) or of any name kb_resolve/2 reads.
actor_iri(E, Actor, A) :-
    must_be(atom, Actor),
    (   kb_facts:track(E, A0, Actor)
    ->  A = A0
    ;   kb_facts:bone(E, A0, _, Track), sub_atom(Track, 0, L, _, Actor),
        sub_atom(Track, L, 1, _, '/')
    ->  A = A0
    ;   kb_resolve(Actor, A)
    ).

%   episode_key(+Episode, -IRI, -Tag): kb.pl's own episode lookup (an
%   unknown episode is an existence_error).
episode_key(Ep, E, Tag) :-
    kb:episode_key(Ep, E, Tag).
