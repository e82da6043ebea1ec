:- module(bench_kb, [bench_goal/5, bench_actor_pose/5]).
/** <module> Prolog-side timing loops for bench/bench_query.py (loaded into the engine's Prolog)
*/
:- use_module(library(aggregate)).
:- use_module(library(random)).
:- use_module(library(lists)).
:- use_module(library(apply)).

:- meta_predicate bench_goal(0, +, -, -, -).

%!  bench_goal(:Goal, +N, -Count, -TimesMs, -Inferences)
%   Count all solutions of Goal once (warm-up), then N more times, timing
%   each run (wall ms); Inferences is per run.
bench_goal(Goal, N, Count, Times, Inf) :-
    aggregate_all(count, Goal, Count),
    statistics(inferences, I0),
    aggregate_all(count, Goal, _),
    statistics(inferences, I1),
    Inf is I1 - I0,
    findall(Ms, ( between(1, N, _),
                  get_time(T0),
                  aggregate_all(count, Goal, _),
                  get_time(T1),
                  Ms is (T1 - T0) * 1000 ), Times).

%!  bench_actor_pose(+N, +Duration, +Seed, -TimesUs, -Failures)
%   N calls of kb:actor_pose/4 on random (episode, actor) tracks at random
%   times in [0, Duration]; per-call wall time in microseconds.
bench_actor_pose(N, Dur, Seed, Times, Fails) :-
    set_random(seed(Seed)),
    findall(E-A, kb_facts:track(E, A, _), Tracks),
    length(Tracks, NT),
    length(Args, N),
    maplist(random_call(Tracks, NT, Dur), Args),
    foldl(call_pose, Args, Times, 0, Fails).

random_call(Tracks, NT, Dur, E-A-T) :-
    random_between(1, NT, K),
    nth1(K, Tracks, E-A),
    random(R),
    T is R * Dur.

call_pose(E-A-T, Us, F0, F) :-
    get_time(T0),
    (   kb:actor_pose(E, A, T, _) -> F = F0 ; F is F0 + 1 ),
    get_time(T1),
    Us is (T1 - T0) * 1.0e6.
