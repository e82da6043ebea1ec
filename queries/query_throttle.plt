:- begin_tests(query_throttle).

:- use_module(query_throttle).
:- use_module(library(time)).

%   disarm/1 removes the alarm once: the key holds none afterwards, and a
%   second disarm/1 leaves alone the alarm that got the removed one's
%   memory (the sentinel, made right after: it still fires).
test(disarm_removes_the_alarm_once, [true(K-Fired == none-true)]) :-
    arm_alarm(plt_alarm, 100, true),
    disarm(plt_alarm),
    nb_getval(plt_alarm, K),
    nb_setval(plt_fired, false),
    alarm(0.02, nb_setval(plt_fired, true), S, [remove(false)]),
    disarm(plt_alarm),
    sleep(0.2),
    nb_getval(plt_fired, Fired),
    remove_alarm(S).

test(disarm_of_an_unset_key_is_a_no_op) :-
    disarm(plt_never_armed).

%   Arming a key that holds an alarm removes that one first: one alarm more, not two.
test(arming_again_replaces_the_alarm, [true(D == 1)]) :-
    aggregate_all(count, current_alarm(_, _, _, _), N0),
    arm_alarm(plt_again, 100, true),
    arm_alarm(plt_again, 100, true),
    aggregate_all(count, current_alarm(_, _, _, _), N1),
    disarm(plt_again),
    D is N1 - N0.

%   A throttle of a throttled page arms no second alarm: one alarm of this
%   thread more while the page runs, none once it ended.
test(throttle_twice_arms_one_alarm, [true(D1-D2 == 1-0)]) :-
    thread_alarms(N0),
    page_started(throttled),
    throttle,
    thread_alarms(N1),
    page_ended,
    thread_alarms(N2),
    D1 is N1 - N0, D2 is N2 - N0.

thread_alarms(N) :-
    aggregate_all(count, current_alarm(_, query_throttle:tick, _, _), N).

test(normal_page_counts_as_busy_until_it_ends, [true(B0-B1-B2 == 0-1-0)]) :-
    busy_pages(B0),
    page_started(normal),
    busy_pages(B1),
    \+ throttled,
    page_ended,
    page_ended,                                 % twice is harmless
    busy_pages(B2).

test(throttled_page_is_not_busy, [true(B-T == 0-true)]) :-
    page_started(throttled),
    busy_pages(B),
    ( throttled -> T = true ; T = false ),
    page_ended,
    \+ throttled.

test(throttling_a_normal_page_stops_counting_it, [true(B1-B2 == 1-0)]) :-
    page_started(normal),
    busy_pages(B1),
    throttle,
    busy_pages(B2),
    throttled,
    page_ended.

test(throttle_outside_a_page_is_a_no_op, [true(B == 0)]) :-
    page_ended,
    throttle,
    \+ throttled,
    busy_pages(B).

%   While another page is busy, a throttled page pauses at its next tick
%   (at most 5 ms of work later); with nobody busy (and the linger after the
%   last normal page over) it never pauses.
test(throttled_page_pauses_only_while_others_are_busy, [true(Idle-Busy == 0-true)]) :-
    sleep(0.06),
    pauses(P0),
    page_started(throttled),
    work(0.05),
    page_ended,
    pauses(P1),
    Idle is P1 - P0,
    flag(kb_busy, N, N + 1),                    % another page is busy
    page_started(throttled),
    (   between(1, 200, _), work(0.01), pauses(P2), P2 > P1   % bounded: 2 s of work at most
    ->  Busy = true
    ;   Busy = false
    ),
    page_ended,
    flag(kb_busy, M, M - 1),
    M =:= N + 1.

work(D) :-
    get_time(T0),
    repeat,
    get_time(T),
    T - T0 >= D,
    !.

:- end_tests(query_throttle).
