:- module(inference_watch,
          [ set_inference_limit/1,      % +Limit
            watch_inferences/0,
            watch_inferences/1,         % :Tick
            unwatch_inferences/0,
            solution_within/0,
            solution_restart/0
          ]).
/** <module> The inference limit of a user query's solutions, counted instead of armed

A user query may use at most `KB_QUERY_INFERENCE_LIMIT` inferences for
each of its solutions, as call_with_inference_limit/3 means it. That
predicate makes every call of the search check the limit: ~8 % of the
verbatim object-location join. Here the thread's own count
(statistics/2, kept whatever the limit) is looked at instead:

  * at each solution, by solution_within/0: a solution that took more
    than the limit since solution_restart/0 (after the previous one) is
    not given, and inference_limit_exceeded is raised, as
    call_with_inference_limit/3 would have raised it before the solution;
  * between solutions, by an alarm every watch_interval/1 seconds
    (watch_inferences/0 to unwatch_inferences/0), which raises it in a
    search that passed the limit and gives no solution. Such a search
    stops within an interval of passing the limit, not at it.

The search runs in a thread, where an alarm reaches it (not in an engine).
The alarm is query_throttle.pl's kind: made with signals blocked and held
in the global variable kb_inference_watch, removed exactly once.
*/

:- use_module(library(time)).
:- use_module(query_throttle, [arm_alarm/3, disarm/1]).

:- meta_predicate watch_inferences(0).

watch_interval(0.01).

%!  set_inference_limit(+Limit) is det.
%
%   This thread's solutions may take Limit inferences each, the next one
%   counted from now.
set_inference_limit(Limit) :-
    must_be(positive_integer, Limit),
    nb_setval(kb_inference_limit, Limit),
    solution_restart.

%!  watch_inferences is det.
%
%   Arm the watch's alarm (set_inference_limit/1 first): while the search
%   runs; a thread that waits (for its next page) needs no watch.
watch_inferences :-
    watch_inferences(true).

%!  watch_inferences(:Tick) is det.
%
%   As watch_inferences/0, calling Tick first each time the watch looks
%   (every watch_interval/1 seconds): a check of the caller's, which may
%   raise into the search as the watch does.
watch_inferences(Tick) :-
    watch_interval(S),
    arm_alarm(kb_inference_watch, S, inference_watch:look(Tick)).

%!  unwatch_inferences is det.
%
%   Remove the watch's alarm (a no-op when there is none). The count
%   against the limit goes on at each solution_within/0.
unwatch_inferences :-
    disarm(kb_inference_watch).

%!  solution_within is det.
%
%   At a solution: raise inference_limit_exceeded if it took more than
%   the limit since solution_restart/0.
solution_within :-
    statistics(inferences, I),
    nb_getval(kb_solution_start, S),
    nb_getval(kb_inference_limit, L),
    (   I - S > L
    ->  throw(inference_limit_exceeded)
    ;   true
    ).

%!  solution_restart is det.
%
%   The next solution's inferences count from now (call it when the work
%   on the previous solution is done, before backtracking into the search).
solution_restart :-
    statistics(inferences, I),
    nb_setval(kb_solution_start, I).

%   look(:Tick): the alarm's goal: Tick, then raise if the search passed
%   the limit, else look again in an interval (an alarm counts as installed
%   while its goal runs: uninstalled and installed again with signals
%   blocked, as query_throttle.pl's tick does).
look(Tick) :-
    call(Tick),
    solution_within,
    (   nb_current(kb_inference_watch, Alarm), Alarm \== none
    ->  watch_interval(S),
        sig_atomic(catch((uninstall_alarm(Alarm), install_alarm(Alarm, S)), error(_, _), true))
    ;   true
    ).
