:- module(query_throttle,
          [ page_started/1,             % +Mode
            page_ended/0,
            throttle/0,
            busy_pages/1,               % -Count
            throttled/0,
            pauses/1,                   % -Count
            arm_alarm/3,                % +Key, +Seconds, :Goal
            disarm/1                    % +Key
          ]).
/** <module> Throttling query threads that use more than their share

A query thread computes pages of a user query (run.pl). A page is either
*normal* or *throttled*. Normal pages are counted in the global flag
`kb_busy` from their start to their end. A throttled page (its owner used
more than its CPU share, or it ran past its time slice: the service decides,
queries/_fairshare.py) is interrupted every `run_slice/1` seconds by an
alarm; while any normal page is being computed, or one ended less than
`busy_linger/1` seconds ago, it then sleeps for `pause_slice/1` seconds
before it goes on. So a throttled page takes at most run/(run + pause) of
a core while other clients are being served, and all the idle CPU
otherwise. (A request spends most of its time outside its page, in HTTP
and the event loop; the linger keeps a steady stream of short pages
counting as busy between them.)

It pauses only at a call port, where the thread holds no lock (operating
system priorities would let a low-priority thread holding the allocator's
or the interpreter's lock stall everyone), and sleeping uses no CPU.
*/

:- use_module(library(time)).

:- meta_predicate arm_alarm(+, +, 0).

%   run_slice(-Seconds), pause_slice(-Seconds), busy_linger(-Seconds): a
%   throttled page runs 5 ms, then pauses 95 ms while others are busy
%   (5 % of a core); a normal page counts as busy until 50 ms after it ended.
run_slice(0.005).
pause_slice(0.095).
busy_linger(0.05).

%!  page_started(+Mode) is det.
%
%   A page of this thread starts; Mode is `normal` (counted as busy) or
%   `throttled`.
page_started(normal) :-
    nb_setval(kb_in_page, true),
    nb_setval(kb_throttle, none),
    flag(kb_busy, N, N + 1),
    nb_setval(kb_counted, true).
page_started(throttled) :-
    nb_setval(kb_in_page, true),
    nb_setval(kb_throttle, none),
    nb_setval(kb_counted, false),
    throttle.

%!  page_ended is det.
%
%   The page of this thread ended (answered, raised or aborted): it is no
%   longer busy, and its throttle alarm is removed. Calling it twice is
%   harmless.
page_ended :-
    nb_setval(kb_in_page, false),
    uncount,
    disarm(kb_throttle).

%!  arm_alarm(+Key, +Seconds, :Goal) is det.
%
%   Schedule Goal in Seconds in this thread (an alarm of library(time),
%   remove(false)) and hold the alarm in the global variable Key, both
%   with signals blocked: no signal (an abort, another alarm) comes
%   between making the alarm and recording it. An alarm Key held before
%   is removed first.
arm_alarm(Key, Seconds, Goal) :-
    sig_atomic(( take_alarm(Key),
                 alarm(Seconds, Goal, Alarm, [remove(false)]),
                 nb_setval(Key, Alarm) )).

%!  disarm(+Key) is det.
%
%   Remove the alarm held in the global variable Key (arm_alarm/3) and
%   set Key to `none`, both with signals blocked; a no-op if Key holds
%   none or is unset. A handle of library(time) is a bare pointer to the
%   alarm: removing it a second time frees the memory again, or another
%   thread's alarm that was given the same memory meanwhile (a heap
%   corruption: glibc's `double free`, the assertion in pl-rec.c when
%   that alarm's goal record is erased). So a removed alarm never stays
%   where a later disarm/1 (the page's end, the thread's at_exit, an
%   error handler) finds it, and no abort can come between the removal
%   and the reset.
disarm(Key) :-
    sig_atomic(take_alarm(Key)).

take_alarm(Key) :-
    (   nb_current(Key, Alarm), Alarm \== none
    ->  nb_setval(Key, none),
        catch(remove_alarm(Alarm), error(_, _), true)
    ;   true
    ).

uncount :-
    (   nb_current(kb_counted, true)
    ->  nb_setval(kb_counted, false),
        flag(kb_busy, N, max(0, N - 1)),
        get_time(Now),
        busy_linger(L),
        Until is truncate((Now + L) * 1000),
        flag(kb_busy_until, _, Until)
    ;   true
    ).

busy :-
    (   flag(kb_busy, B, B), B > 0
    ->  true
    ;   flag(kb_busy_until, Until, Until),
        get_time(Now),
        Now * 1000 < Until
    ).

%!  throttle is det.
%
%   Throttle the page this thread computes from now on (a no-op if it is
%   throttled already, or if no page is being computed: the signal came
%   late). Run in the thread itself: directly, or as the goal of
%   thread_signal/2.
throttle :-
    (   nb_current(kb_in_page, true)
    ->  uncount,
        sig_atomic(( nb_current(kb_throttle, A), A \== none
                   ->  true
                   ;   arm
                   ))
    ;   true
    ).

%   One alarm per page, created once with remove(false) and installed
%   again after each tick; it is removed when the page ends. (Alarms that
%   remove themselves once fired, remove(true), crashed SWI-Prolog 9.0
%   when their thread was aborted and exited.) throttle/0 checks and arms
%   with signals blocked, so that a throttle signal arriving meanwhile
%   does not arm a second alarm that nothing removes.
arm :-
    run_slice(Run),
    arm_alarm(kb_throttle, Run, query_throttle:tick).

tick :-
    (   busy
    ->  pause_slice(P),
        flag(kb_pauses, K, K + 1),
        Steps is round(P / 0.01),               % in 10 ms steps: an abort (a cancel) waits
        forall(between(1, Steps, _), sleep(0.01))   % for the current step only
    ;   true
    ),
    (   nb_current(kb_in_page, true),         % not ended meanwhile
        nb_current(kb_throttle, Alarm), Alarm \== none
    ->  run_slice(Run),
        sig_atomic(catch((uninstall_alarm(Alarm), install_alarm(Alarm, Run)), error(_, _), true))
        % it counts as installed while it runs; with signals blocked, no abort (which the catch-all
        % here once swallowed) comes between uninstalling and installing it again
    ;   true
    ).

%!  throttled is semidet.
%
%   True if the page this thread computes is throttled.
throttled :-
    nb_current(kb_throttle, A),
    A \== none.

%!  busy_pages(-Count) is det.
%
%   The number of normal pages being computed now (over all threads; the
%   linger after a page's end is not counted).
busy_pages(N) :-
    flag(kb_busy, N, N).

%!  pauses(-Count) is det.
%
%   How many times throttled pages paused since the process started.
pauses(N) :-
    flag(kb_pauses, N, N).
