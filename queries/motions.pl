:- module(motions,
          [ grasp_demonstration/4,      % ?Episode, ?Approach, ?Position, ?Box
            motion_model/3              % ?Key, ?Version, ?Info
          ]).
/** <module> Motions: the teleoperation demonstrations and the predictive motion models

The humanoid's grasp demonstrations (sim/robot/humanoid/, ingested as
legacy USemLog episodes tagged `Teleop_<position>_<approach>_<take>`)
and the motion models trained from them (learners/motion/, in the
model store), for listing them from a query. The models are reached
through the engine's learned-model handler (user:kb_learned_call/2, as
params/learned.pl does); there is no model without a handler.
*/

:- use_module(library(lists)).
:- use_module(library(http/json)).
:- use_module(kb, [episode_tag/2, property/3, occurs/4, type/2]).

%!  grasp_demonstration(?Episode, ?Approach, ?Position, ?Box) is nondet.
%
%   Episode is a teleoperated grasp demonstration of the Box at the
%   desk position Position (atom, e.g. 'P3') from Approach (`above`,
%   `'above-right'`, `'above-left'`), read from the experiment's
%   taskContext "Grasp the box with the left hand from <Approach> at
%   position <Position>" and its GraspingSomething's objectActedOn.
grasp_demonstration(Ep, Approach, Position, Box) :-
    episode_tag(Ep, Tag),
    sub_atom(Tag, 0, _, _, 'Teleop_'),
    property(Ep, taskContext, Context),
    context_parts(Context, Approach, Position),
    occurs(Ep, G, _, _),
    type(G, 'GraspingSomething'),
    property(G, objectActedOn, Box).

context_parts(Context, Approach, Position) :-
    text_to_string(Context, S),
    split_string(S, " ", "", Words),
    append(_, ["from", A, "at", "position", P], Words), !,
    atom_string(Approach, A),
    atom_string(Position, P).

%!  motion_model(?Key, ?Version, ?Info) is nondet.
%
%   A stored motion model: Key (e.g. `lstm`), its Version, and Info, a
%   dict with `trained_at`, `episodes` (training demonstrations) and
%   `counts` (demonstrations per approach). Fails when the engine has no
%   learned-model handler.
motion_model(Key, Version, Info) :-
    current_predicate(user:kb_learned_call/2),
    user:kb_learned_call("{\"parameter\": \"motion_models\"}", Answer),
    atom_json_dict(Answer, List, [value_string_as(atom)]),
    is_list(List),
    member(D, List),
    get_dict(value, D, Key),
    get_dict(score, D, Version),
    get_dict(evidence, D, Info).
