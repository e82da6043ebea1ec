:- module(learned,
          [ learned_answer/4                    % +Parameter, +TypeIRI, +Options, -Candidates
          ]).
/** <module> Learned: answers of the models trained on the robot's experience

The models of `kb learn` (learners/) answer through the engine's handler
(queries/_learned.py, the foreign predicate user:kb_learned_call/2, a
JSON question and answer). Other models can add clauses to the hook
learned:learned_answer/4.
*/

:- use_module(library(lists)).
:- use_module(library(option)).
:- use_module(library(http/json)).
:- use_module(robot_knowledge, [robot_property/2, type_model/4]).
:- use_module(footprints, [base_pose_free/3]).
:- use_module(ranking, [first_n/3]).

%!  learned_answer(+Parameter, +TypeIRI, +Options, -Candidates) is semidet.
%
%   Hook for models trained on the robot's experience (learners/): fails
%   when no model answers.
:- multifile learned_answer/4.
:- dynamic learned_answer/4.

%   The models of `kb learn` answer through the engine's handler
%   (queries/_learned.py, user:kb_learned_call/2, a JSON question and
%   answer): grasps ranked by the grasp model; base locations drawn from
%   the success distribution, the ones whose footprint collides dropped.
learned_answer(Param, TypeIRI, Opts, Cs) :-
    memberchk(Param, [grasp, base_location_for_grasping, base_location_for_placing]),
    current_predicate(user:kb_learned_call/2),
    option(map(Map), Opts),
    option(robot(Robot), Opts),
    learned_request(Param, TypeIRI, Robot, Opts, Request),
    user:kb_learned_call(Request, Answer),
    atom_json_dict(Answer, Json, [value_string_as(atom)]),
    (   is_dict(Json), get_dict(error, Json, Message)
    ->  throw(error(model_error(Message), learned_answer/4))
    ;   true
    ),
    learned_candidates(Param, Map, Robot, Opts, Json, Cs),
    Cs \== [].

learned_request(Param, TypeIRI, Robot, Opts, Text) :-
    atom_concat('http://knowrob.org/kb/knowrob.owl#', Local, TypeIRI),
    downcase_atom(Local, Type),
    robot_property(Robot, reach(RMin, RMax)),
    type_model(TypeIRI, _, Grasps, _),
    option(seed(Seed), Opts, 0),
    option(samples(N), Opts, 10),
    findall(K-V, ( member(K, [object_pose, target_pose, base_pose, arm, grasp]),
                   O =.. [K, V], option(O, Opts) ), Given),
    dict_pairs(Request, json, [parameter-Param, type-Type, robot-Robot, reach-[RMin, RMax],
                               grasps-Grasps, seed-Seed, samples-N|Given]),
    with_output_to(string(Text), json_write_dict(current_output, Request, [width(0)])).

learned_candidates(grasp, _, _, _, Json, Cs) :- !,
    findall(candidate(G, S, E), ( member(D, Json), learned_item(D, G, S, E) ), Cs).
learned_candidates(_, Map, Robot, Opts, Json, Cs) :-
    robot_property(Robot, footprint(L, W)),
    option(samples(N), Opts, 10),
    findall(candidate(P, S, E), ( member(D, Json), learned_item(D, P, S, E),
                                  base_pose_free(Map, footprint(L, W), P) ), Free),
    first_n(N, Free, Cs).

learned_item(D, Value, Score, Evidence) :-
    get_dict(value, D, Value),
    get_dict(score, D, Score),
    get_dict(evidence, D, Evidence).
