/** <test> Tests of clouds.pl over the hand-made fixture tests/data/facts/mini.pl

The foreign predicates are stubbed here with fixed JSON answers, so the
Prolog logic runs without Python: user:kb_cloud_call/2 knows one cloud,
Cup_a1 of episode mA with the three points (0,0,0), (2,0,0), (1,3,0)
(centroid (1,1,0), box (0,0,0)-(2,3,0)); user:kb_shape_grasp_call/2
answers one grasp for it. Expected values are worked out by hand from
those points.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../tests/data/facts/mini.pl'], Facts),
   atomic_list_concat([Dir, '/../tests/data/facts/mini_poses.pl'], Poses),
   load_files(user:Facts, [silent(true)]),
   load_files(user:Poses, [silent(true)]).

:- use_module(library(http/json)).

user:kb_cloud_call(Request, Answer) :-
    atom_json_dict(Request, D, [value_string_as(atom)]),
    (   D.op == list
    ->  Answer = '[{"tag": "mA", "object": "http://knowrob.org/kb/unreal_log.owl#Cup_a1", "n": 3, "centroid": [1.0, 1.0, 0.0], "min": [0.0, 0.0, 0.0], "max": [2.0, 3.0, 0.0]}]'
    ;   D.op == points, D.tag == mA, D.object == 'Cup_a1'
    ->  Answer = '[0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 1.0, 3.0, 0.0]'
    ;   Answer = '{"error": "no such cloud"}'
    ).

user:kb_shape_grasp_call(Request, Answer) :-
    atom_json_dict(Request, D, [value_string_as(atom)]),
    (   D.tag == mA, D.object == 'Cup_a1'
    ->  Answer = '{"class": "Cup", "grasp_pose": [1.0, 1.0, 0.1, 0.0, 0.0, 0.0, 1.0], "match_rate": 0.75, "episode": "mB", "preshape": [0.1, 0.2], "closure": [0.3, 0.4], "squeeze": null, "trajectory": [[0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0], [1.5, 1.0, 1.0, 0.1, 0.0, 0.0, 0.0, 1.0]]}'
    ;   D.tag == mB, D.object == 'Cup_a1'
    ->  Answer = '{"class": "Cup", "grasp_pose": [1.0, 1.0, 0.1, 0.0, 0.0, 0.0, 1.0], "match_rate": 0.5, "episode": "mA", "preshape": [0.1, 0.2], "closure": [0.3, 0.4], "squeeze": [0.05, 0.0], "trajectory": [[0.0, 1.0, 1.0, 0.1, 0.0, 0.0, 0.0, 1.0]]}'
    ;   Answer = '{"error": "expected a stored cloud"}'
    ).

l(L, I) :- atom_concat('http://knowrob.org/kb/unreal_log.owl#', L, I).

:- begin_tests(clouds).
:- use_module(clouds).

test(enumerate, EOs == [EA-OA]) :-
    l('UnrealExperiment_mA', EA), l('Cup_a1', OA),
    findall(E-O, object_point_cloud(E, O, _), EOs).
test(by_tag_and_name, N-C == 3-[1.0, 1.0, 0.0]) :-
    object_point_cloud(mA, 'Cup_a1', Cloud),
    point_cloud_size(Cloud, N),
    point_cloud_centroid(Cloud, C).
test(bounding_box, Min-Max == [0.0, 0.0, 0.0]-[2.0, 3.0, 0.0]) :-
    object_point_cloud(mA, _, Cloud),
    point_cloud_bounding_box(Cloud, Min, Max).
test(points, Ps == [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 3.0, 0.0]]) :-
    object_point_cloud(mA, _, Cloud),
    point_cloud_points(Cloud, Ps).
test(other_episode_has_none, fail) :-
    object_point_cloud(mB, _, _).
test(unknown_episode, error(existence_error(episode, nope))) :-
    object_point_cloud(nope, _, _).
test(not_a_cloud, error(type_error(point_cloud, foo))) :-
    point_cloud_size(foo, _).
test(shape_grasp, C-P-R == 'http://knowrob.org/kb/knowrob.owl#Cup'-[1.0, 1.0, 0.1, 0.0, 0.0, 0.0, 1.0]-0.75) :-
    shape_grasp(mA, 'Cup_a1', C, P, R).
test(shape_grasp_error, error(model_error('expected a stored cloud'), _)) :-
    shape_grasp(mA, 'Bowl_a1', _, _, _).
test(shape_grasp_plan, KVs == [class-'http://knowrob.org/kb/knowrob.owl#Cup',
                               grasp_pose-[1.0, 1.0, 0.1, 0.0, 0.0, 0.0, 1.0], match_rate-0.75,
                               demonstration-D, preshape-[0.1, 0.2], closure-[0.3, 0.4], squeeze-[],
                               trajectory-[[0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0], [1.5, 1.0, 1.0, 0.1, 0.0, 0.0, 0.0, 1.0]]]) :-
    l('UnrealExperiment_mB', D),
    shape_grasp_plan(mA, 'Cup_a1', Plan),
    findall(K-V, grasp_plan_property(Plan, K, V), KVs).
test(shape_grasp_plan_squeeze, S-D == [0.05, 0.0]-E) :-
    l('UnrealExperiment_mA', E),
    shape_grasp_plan(mB, 'Cup_a1', Plan),
    grasp_plan_property(Plan, squeeze, S),
    grasp_plan_property(Plan, demonstration, D).
test(not_a_plan, error(type_error(grasp_plan, foo))) :-
    grasp_plan_property(foo, class, _).

:- end_tests(clouds).
