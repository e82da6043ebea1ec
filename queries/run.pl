:- module(kb_run,
          [ kb_spawn/6,                 % +Id, +Text, +InferenceLimit, +StackLimit, +Page, -Json
            kb_spawn/7,                 % +Id, +Text, +InferenceLimit, +StackLimit, +Skip, +Page, -Json
            kb_post/2,                  % +Id, +Page
            kb_kill/1,                  % +Id
            kb_kill/2,                  % +Id, -Signalled
            kb_thread_count/1,          % -Count
            kb_throttle/1,              % +Id
            kb_stop_threads/2           % +Timeout, -Left
          ]).
/** <module> Running user queries: parse, plan, page through solutions under limits

A query is parsed from text, planned (kb_plan/2), and run in an SWI-Prolog
engine so that its solutions can be fetched page by page (the openEASE
query / next-solution / finish cycle). Each fetch runs under a wall-time
limit (an alarm armed inside the engine, the only place where it can
interrupt the search) and every solution search under an inference limit
(in an engine, call_with_inference_limit/3; in a query thread or kb_all/10,
counted: inference_watch.pl).
Results are JSON strings (answer_json.pl): one round trip per page; user
queries are proven safe first (query_sandbox.pl; the goal's preparation is
run_parse.pl). The engine's pages are run_engine.pl's (kb_open/4 ...
kb_close/1), the query threads' are this module's; all solutions at once
(kb_all/10, run_all.pl) run without an engine, in the calling thread. This
module re-exports both.
*/

:- use_module(library(time)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(run_parse, [prepared/4]).
:- reexport(run_parse, [kb_forget_plans/0]).
:- reexport(run_all, [kb_all/10]).
:- use_module(run_all, [reply/2]).
:- reexport(run_engine, [kb_open/4, kb_open/5, kb_next/4, kb_next/5, kb_next/6, kb_next_reply/5,
                         kb_close/1, kb_open_count/1]).
:- use_module(run_engine, [page_budget/2]).
:- use_module(answer_json, [page_open/4, page_put/6, page_text/3, page_keep/3, page_close/1,
                            to_json/2, error_json/2]).
:- use_module(query_throttle, [page_started/1, page_ended/0, arm_alarm/3, disarm/1]).
:- use_module(inference_watch, [set_inference_limit/1, watch_inferences/1, unwatch_inferences/0,
                                solution_within/0, solution_restart/0]).

		 /*******************************
		 *   USER QUERIES IN THREADS    *
		 *******************************/

%   A sandboxed query runs in a Prolog thread of its own, not in an engine of the caller's thread: a signal (the page's alarm,
%   kb_kill/1's abort) reaches a thread but not an engine it runs, and the
%   thread's stacks (bounded by StackLimit) go back when it ends. The
%   thread runs the goal directly and waits for the next page request
%   inside the search; each page is answered through the foreign predicate
%   user:kb_query_reply(Id, Json), which hands the JSON to Python.

%!  kb_spawn(+Id, +Text, +InferenceLimit, +StackLimit, +Page, -Json) is det.
%
%   Prove the goal in Text safe, start its thread and post its first Page
%   (`page(N, TimeLimit, MaxBytes, Mode, Format)`, Mode `normal` or `throttled`:
%   query_throttle.pl, Format `json` or `cbor`: answer_json.pl; without
%   Format a page is JSON, without Mode normal). Json is `{"vars": [...], "tid": TID}`
%   (TID the thread's operating-system id, or null while it is not known yet)
%   or `{"error": {...}}` (then no thread is started and no reply follows).
kb_spawn(Id, Text, IL, Stack, Page, Json) :-
    kb_spawn(Id, Text, IL, Stack, 0, Page, Json).

%!  kb_spawn(+Id, +Text, +InferenceLimit, +StackLimit, +Skip, +Page, -Json) is det.
%
%   As kb_spawn/6, leaving out the first Skip solutions: a query resumed
%   where another process left it (answers come in the same order).
kb_spawn(Id, Text, IL, Stack, Skip, Page, Json) :-
    must_be(nonneg, Skip),
    catch(prepared(Text, sandboxed, Planned, Pub), E, true),
    (   nonvar(E)
    ->  error_json(E, Json)
    ;   worker(Stack, T),
        assertz(query_in(Id, T)),
        thread_send_message(T, run(Id, Planned, Pub, IL, Skip)),
        thread_send_message(T, Page),
        maplist(arg(1), Pub, Names0),
        maplist([A, S]>>atom_string(A, S), Names0, Names),
        (   catch(thread_property(T, system_thread_id(TID)), _, fail)
        ->  true
        ;   TID = null
        ),
        to_json(_{vars: Names, tid: TID}, Json)
    ).

%   Query threads are reused: a thread whose query ended without an error
%   waits in the message queue kb_idle for the next one (creating a thread
%   costs about as much as a simple query). A thread that was stopped or
%   raised ends, and its stacks go back with it; on its way out it reports
%   the end of the query it last ran as the reply `ended` to the negated id
%   (kb_query_reply(-Id, "ended")), so that a caller can wait for a stopped
%   query to be gone.
:- dynamic query_in/2.                  % Id, Thread
:- dynamic worker_thread/1.             % Thread: a query thread, running or idle
:- dynamic killed/1.                    % Thread: told to stop by kb_kill/2 (it ends, is not reused)
:- initialization(message_queue_create(_, [alias(kb_idle)]), now).

worker(_, T) :-
    thread_get_message(kb_idle, idle(T), [timeout(0)]),
    !.
worker(Stack, T) :-
    thread_self(Me),
    thread_create(worker_start(Me), T, [detached(true), stack_limit(Stack), at_exit(worker_ended)]),
    thread_get_message(Me, kb_worker_started(T)).   % its system_thread_id is known from then on

%   A stopped query thread dies on the abort it was sent; that is its
%   purpose, not a warning for the service's log.
:- multifile user:message_hook/3.
user:message_hook(abnormal_thread_completion(Goal, exception('$aborted')), warning, _) :-
    strip_module(Goal, _, worker_start(_)).

worker_start(Parent) :-
    thread_self(Me),
    assertz(worker_thread(Me)),
    thread_send_message(Parent, kb_worker_started(Me)),
    worker_loop.

worker_ended :-
    thread_self(Me),
    retractall(worker_thread(Me)),
    retractall(killed(Me)),
    page_stopped,
    (   nb_current(kb_query_id, Id), integer(Id)
    ->  Gone is -Id,
        catch(reply(Gone, "ended"), _, true)
    ;   true
    ).

worker_loop :-
    catch(worker_query(Again), _, Again = false),
    (   Again == true
    ->  trim_stacks,                    % a large query's stacks go back before the thread waits
        thread_self(Me),
        thread_send_message(kb_idle, idle(Me)),
        worker_loop
    ;   true
    ).

worker_query(Again) :-
    thread_get_message(run(Id, Goal, Pub, IL, Skip)),
    worker_run(Id, Goal, Pub, IL, Skip, Again).

%   worker_run(+Id, +Goal, +Pub, +IL, +Skip, -Again): the request of
%   kb_stop_threads/2 (Id `kb_stop`) ends an idle thread (a message, not
%   a signal: a waiting thread can miss a signal's wake-up); any other
%   runs query Id.
worker_run(kb_stop, _, _, _, _, false) :-
    !.
worker_run(Id, Goal, Pub, IL, Skip, Again) :-
    nb_setval(kb_query_id, Id),
    nb_setval(kb_skip, Skip),
    query_thread(Id, Goal, Pub, IL, Ok),
    thread_self(Me),
    (   with_mutex(kb_query_threads, retract(query_in(Id, Me)))
    ->  Again = Ok
    ;   Again = false                   % kb_kill/1 stopped it meanwhile
    ).

%!  kb_post(+Id, +Page) is semidet.
%
%   Ask query Id's thread for its next Page; fails if the query is gone.
kb_post(Id, Page) :-
    query_in(Id, T),
    catch(thread_send_message(T, Page), _, fail).

%!  kb_kill(+Id) is det.
%
%   Stop query Id's thread at its next call port (it may be inside a C
%   builtin until then); a no-op if the query has ended.
kb_kill(Id) :-
    kb_kill(Id, _).

%!  kb_kill(+Id, -Signalled) is det.
%
%   As kb_kill/1; Signalled is `true` if query Id's thread was running it
%   and was told to stop (it then reports its end, see worker/2), `false`
%   if the query had already ended. The thread is sent `abort` and, in
%   case it is waiting for its next page, the request `kb_killed`.
kb_kill(Id, Signalled) :-
    (   with_mutex(kb_query_threads, retract(query_in(Id, T)))
    ->  Signalled = true,
        assertz(killed(T)),
        catch(thread_signal(T, abort), _, true),
        catch(thread_send_message(T, kb_killed), _, true)
    ;   Signalled = false
    ).

%   kill_check: the inference watch's tick in a page (every 10 ms): a
%   thread kb_kill/2 told to stop aborts here if it still runs. The abort
%   signal alone can be lost: SWI-Prolog 9.0 drops it when it comes while
%   the thread is inside some foreign predicates (statistics/2 in the
%   watch's own tick, '$term_size'/3), with the warning "did not clear
%   exception"; the query then ran on to its time limit.
kill_check :-
    thread_self(Me),
    (   killed(Me)
    ->  abort
    ;   true
    ).

%!  kb_throttle(+Id) is det.
%
%   Throttle the page query Id's thread computes (query_throttle.pl): it
%   ran past its time slice. A no-op if the query is gone.
kb_throttle(Id) :-
    (   query_in(Id, T)
    ->  catch(thread_signal(T, query_throttle:throttle), _, true)
    ;   true
    ).

%!  kb_stop_threads(+Timeout, -Left) is det.
%
%   Stop every query thread, those running a query (kb_kill/1) and those
%   idle (the request `run(kb_stop, ...)`), and wait up to Timeout seconds
%   until they are gone; Left is the number still there then. A process calls it before Prolog's cleanup at exit:
%   a query thread that still runs then can deadlock that cleanup in
%   library(time)'s mutex.
kb_stop_threads(Timeout, Left) :-
    must_be(number, Timeout),
    forall(query_in(Id, _), kb_kill(Id)),
    findall(T, worker_thread(T), Ts),
    forall(member(T, Ts), catch(thread_send_message(T, run(kb_stop, true, [], 0, 0)), _, true)),
    get_time(Now),
    Deadline is Now + Timeout,
    threads_gone(Ts, Deadline, Left),
    forall(member(T, Ts), ignore(thread_get_message(kb_idle, idle(T), [timeout(0)]))).

threads_gone(Ts, Deadline, Left) :-
    include(thread_exists, Ts, Alive),
    length(Alive, N),
    (   N =:= 0
    ->  Left = 0
    ;   get_time(Now),
        Now >= Deadline
    ->  Left = N
    ;   sleep(0.005),
        threads_gone(Alive, Deadline, Left)
    ).

thread_exists(T) :-
    catch(thread_property(T, status(_)), _, fail).

%!  kb_thread_count(-Count) is det.
%
%   The number of queries whose thread runs or waits for their next page.
kb_thread_count(Count) :-
    aggregate_all(count, query_in(_, _), Count).

query_thread(Id, Goal, Pub, IL, Ok) :-
    catch(query_pages(Id, Goal, Pub, IL), E, true),
    (   var(E)
    ->  Ok = true
    ;   E == '$aborted'
    ->  throw(E)
    ;   Ok = false,
        page_stopped,
        error_json(E, Json),
        reply(Id, Json)
    ).

%   The page under construction is the global variable kb_page:
%   page(N, Budget, MaxBytes, Page), Page of answer_json.pl; its time
%   limit's alarm is the global variable kb_page_alarm (`none` once
%   removed: query_throttle:arm_alarm/3, disarm/1). Each solution's
%   inferences are counted against IL (inference_watch.pl), its alarm armed
%   with the page's.
query_pages(Id, Goal, Pub, IL) :-
    set_inference_limit(IL),
    thread_get_message(Request),
    start_page(Request, Pub),
    (   kb_query:Goal,
        solution_within,
        (   skipped
        ->  true
        ;   add_row(Id, Pub)
        ),
        solution_restart,
        fail
    ;   send_page(Id, false)
    ).

%   page_done: a page's time is over: its throttle, alarm and inference
%   watch are gone (each a no-op when there is none).
page_done :-
    page_ended,
    disarm(kb_page_alarm),
    unwatch_inferences.

%   page_stopped: page_done for a page a query stopped in (an error, a
%   kill), which also gives back the atoms its rows registered; closing a
%   page sent already is a no-op.
page_stopped :-
    (   nb_current(kb_page, page(_, _, _, Page))
    ->  page_close(Page)
    ;   true
    ),
    page_done.

%   skipped: this solution is one of those kb_spawn/7 leaves out.
skipped :-
    nb_getval(kb_skip, K),
    K > 0,
    K1 is K - 1,
    nb_setval(kb_skip, K1).

%   A thread that waits for its next page when the abort of kb_kill/2
%   comes can miss the signal's wake-up (SWI-Prolog 9.0: it waited until
%   the next message), so the kill is also its next request.
start_page(kb_killed, _) :-
    !,
    abort.
start_page(page(N, TL, MaxBytes), Pub) :-
    !,
    start_page(page(N, TL, MaxBytes, normal, json), Pub).
start_page(page(N, TL, MaxBytes, Mode), Pub) :-
    !,
    start_page(page(N, TL, MaxBytes, Mode, json), Pub).
start_page(page(N, TL, MaxBytes, Mode, Format), Pub) :-
    page_started(Mode),
    arm_alarm(kb_page_alarm, TL, throw(time_limit_exceeded)),
    watch_inferences(kill_check),
    page_budget(MaxBytes, Budget),
    maplist(arg(1), Pub, Names),
    page_open(Names, MaxBytes, Format, Page),
    nb_setval(kb_page, page(N, Budget, MaxBytes, Page)).

%   add_row(+Id, +Bindings): a full page (N rows, or past its byte budget)
%   is sent with more=true when the next answer arrives; that answer opens
%   the next page once its request came.
add_row(Id, Pub) :-
    nb_getval(kb_page, page(N, Budget, MaxBytes, Page)),
    page_put(Page, Pub, MaxBytes, N, Budget, Full),
    (   Full == true
    ->  send_page(Id, true),
        thread_get_message(Request),
        start_page(Request, Pub),
        add_row(Id, Pub)
    ;   true
    ).

%   send_page(+Id, +More): the C writer's page is kept in C under Id and
%   the reply is `kept` (Python takes the bytes: answer_native/kb_answer.c,
%   kb_answer_take()); a page written here is replied as its text.
send_page(Id, More) :-
    page_done,
    nb_getval(kb_page, page(_, _, _, Page)),
    (   page_keep(Page, More, Id)
    ->  reply(Id, "kept")
    ;   page_text(Page, More, Json),
        reply(Id, Json)
    ).

