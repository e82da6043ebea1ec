/** <test> Tests of inference_watch.pl

Run with `swipl -g "load_test_files([]), run_tests" -t halt queries/inference_watch.pl`.
numlist/3 of N numbers takes about N inferences.
*/

:- begin_tests(inference_watch).

:- use_module(inference_watch).
:- use_module(library(time)).

test(a_solution_past_the_limit_raises, E == inference_limit_exceeded) :-
    set_inference_limit(1000),
    numlist(1, 5000, _),
    catch(solution_within, E, true).

test(a_solution_within_the_limit_passes) :-
    set_inference_limit(100000),
    numlist(1, 5000, _),
    solution_within.

test(the_count_restarts_after_a_solution) :-
    set_inference_limit(1000),
    numlist(1, 5000, _),
    solution_restart,
    numlist(1, 500, _),
    solution_within.

%   Without the watch's alarm the search below never ends; the time limit makes that a failure.
test(the_watch_stops_a_search_without_solutions, E == inference_limit_exceeded) :-
    set_inference_limit(200000),
    call_with_time_limit(20,
        setup_call_cleanup(watch_inferences, catch((repeat, fail), E, true), unwatch_inferences)).

%   The tick is called at each look, before the count: it raises into the search.
test(the_watch_calls_its_tick_into_the_search, E == ticked) :-
    set_inference_limit(1000000000),
    call_with_time_limit(20,
        setup_call_cleanup(watch_inferences(throw(ticked)), catch((repeat, fail), E, true),
                           unwatch_inferences)).

test(unwatch_leaves_no_alarm, [true(D-W == 0-none)]) :-
    aggregate_all(count, current_alarm(_, _, _, _), N0),
    set_inference_limit(1000),
    watch_inferences,
    unwatch_inferences,
    unwatch_inferences,                   % twice: a no-op
    aggregate_all(count, current_alarm(_, _, _, _), N1),
    nb_getval(kb_inference_watch, W),
    D is N1 - N0.

test(the_limit_must_be_positive, error(type_error(positive_integer, 0))) :-
    set_inference_limit(0).

:- end_tests(inference_watch).
