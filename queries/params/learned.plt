/** <test> Tests of learned.pl with a stub model over tests/data/facts/kitchen.pl

user:kb_learned_call/2 (the engine's foreign predicate) is stubbed by
the answers in model_answer/1.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../../tests/data/facts/kitchen.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- dynamic user:model_answer/1.
user:kb_learned_call(_Request, Answer) :- user:model_answer(Answer).

:- begin_tests(learned, [cleanup(retractall(user:model_answer(_)))]).
:- use_module(learned).

rk('http://knowrob.org/kb/u_map.owl#SemanticMap_rk').
bowl('http://knowrob.org/kb/knowrob.owl#Bowl').
answer(A) :- retractall(user:model_answer(_)), assertz(user:model_answer(A)).

test(grasps_from_the_model, true(Cs == [candidate(top, 0.7, model), candidate(front, 0.3, model)])) :-
    answer('[{"value": "top", "score": 0.7, "evidence": "model"}, {"value": "front", "score": 0.3, "evidence": "model"}]'),
    bowl(T), rk(Map),
    learned_answer(grasp, T, [map(Map), robot(pr2)], Cs).
%   Base locations whose footprint collides (here: over the table) are dropped.
test(colliding_bases_dropped, true(Cs == [candidate([1.7, 1.3, 0.0, 0.0, 0.0, 0.0, 1.0], 0.6, model)])) :-
    answer('[{"value": [3.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0], "score": 0.4, "evidence": "model"}, {"value": [1.7, 1.3, 0.0, 0.0, 0.0, 0.0, 1.0], "score": 0.6, "evidence": "model"}]'),
    bowl(T), rk(Map),
    learned_answer(base_location_for_grasping, T, [map(Map), robot(pr2)], Cs).
test(model_error, [error(model_error(boom))]) :-
    answer('{"error": "boom"}'),
    bowl(T), rk(Map),
    learned_answer(grasp, T, [map(Map), robot(pr2)], _).
test(no_answer, fail) :-
    answer('[]'),
    bowl(T), rk(Map),
    learned_answer(grasp, T, [map(Map), robot(pr2)], _).
test(no_model_for_arms, fail) :-
    answer('[{"value": "left", "score": 1.0, "evidence": "model"}]'),
    bowl(T), rk(Map),
    learned_answer(arm, T, [map(Map), robot(pr2)], _).

:- end_tests(learned).
