:- module(kb_run,
          [ kb_open/4,                  % +Text, +InferenceLimit, -Id, -Json
            kb_open/5,                  % +Text, +InferenceLimit, +Mode, -Id, -Json
            kb_next/4,                  % +Id, +N, +TimeLimit, -Json
            kb_next/5,                  % +Id, +N, +TimeLimit, +MaxValueBytes, -Json
            kb_close/1,                 % +Id
            kb_open_count/1,            % -Count
            kb_spawn/6,                 % +Id, +Text, +InferenceLimit, +StackLimit, +Page, -Json
            kb_post/2,                  % +Id, +Page
            kb_kill/1,                  % +Id
            kb_kill/2,                  % +Id, -Signalled
            kb_thread_count/1,          % -Count
            kb_throttle/1               % +Id
          ]).
/** <module> Running user queries: parse, plan, page through solutions under limits

A query is parsed from text, planned (kb_plan/2), and run in an SWI-Prolog
engine so that its solutions can be fetched page by page (the openEASE
query / next-solution / finish cycle). Each fetch runs under a wall-time
limit (an alarm armed inside the engine, the only place where it can
interrupt the search) and every solution search under an inference limit.
Results are JSON strings (answer_json.pl): one round trip per page; user
queries are proven safe first (query_sandbox.pl).
*/

:- use_module(library(time)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(plan, [kb_plan/2]).
:- use_module(query_sandbox, [kb_safe_goal/1]).
:- use_module(answer_json, [write_row/2, cut_values/1, to_json/2, error_json/2]).
:- use_module(query_throttle, [page_started/1, page_ended/0]).

:- dynamic open_query/4.                % Id, Engine, VarNames, Pending
:- dynamic query_counter/1.
query_counter(0).

%!  kb_open(+Text, +InferenceLimit, -Id, -Json) is det.
%
%   Parse and plan the goal in Text and open it as query Id. Json is
%   `{"id": Id, "vars": [...]}` or `{"error": {...}}` (then Id is -1).
kb_open(Text, IL, Id, Json) :-
    kb_open(Text, IL, trusted, Id, Json).

%!  kb_open(+Text, +InferenceLimit, +Mode, -Id, -Json) is det.
%
%   As kb_open/4; Mode `sandboxed` first proves the goal safe
%   (kb_safe_goal/1) and rejects it with a `rejected` error otherwise.
kb_open(Text, IL, Mode, Id, Json) :-
    catch(( parse_goal(Text, Goal, VN),
            ( Mode == sandboxed -> kb_safe_goal(Goal) ; true )
          ), E, true),
    (   nonvar(E)
    ->  Id = -1, error_json(E, Json)
    ;   kb_plan(Goal, Planned),
        public_vars(VN, Pub),
        Templ = answer(Pub, R),
        engine_create(Templ, guarded(call_with_inference_limit(kb_query:Planned, IL, R)), Engine),
        retract(query_counter(N0)), Id is N0 + 1, assertz(query_counter(Id)),
        assertz(open_query(Id, Engine, Pub, [])),
        maplist(arg(1), Pub, Names0),
        maplist([A, S]>>atom_string(A, S), Names0, Names),
        to_json(_{id: Id, vars: Names}, Json)
    ).

%   parse_goal(+Text, -Goal, -VarNames): Text holds exactly one goal, with
%   or without its closing full stop. Text after the first clause (`true.
%   halt.`) is a syntax error, not ignored.
parse_goal(Text, Goal, VN) :-
    split_string(Text, "", " \t\r\n", [T0]),
    (   read_one_goal(T0, Goal0, VN0)   % the text closes its clause itself
    ->  true
    ;   string_concat(T0, "\n.", T1),  % on a line of its own: after a % comment too
        read_one_goal(T1, Goal0, VN0)
    ->  true
    ;   syntax_error(end_of_file)
    ),
    Goal = Goal0, VN = VN0,
    (   var(Goal)
    ->  instantiation_error(Goal)
    ;   callable(Goal)
    ->  true
    ;   type_error(callable, Goal)
    ).

%   read_one_goal(+Text, -Goal, -VarNames): fails if Text ends before its
%   first clause does; throws a syntax error if anything but layout follows it.
read_one_goal(Text, Goal, VN) :-
    setup_call_cleanup(
        open_string(Text, S),
        ( catch(read_term(S, Goal, [variable_names(VN), syntax_errors(error)]),
                error(syntax_error(Why), Where), syntax_error_in(Why, Where, Text)),
          (   Goal == end_of_file
          ->  syntax_error(kb_no_goal)
          ;   true
          ),
          character_count(S, End),
          catch(read_term(S, Next, [syntax_errors(error)]), error(syntax_error(_), _), Next = more)
        ),
        close(S)),
    (   Next == end_of_file
    ->  true
    ;   sub_string(Text, End, _, 0, Rest0),
        split_string(Rest0, "", " \t\r\n", [Rest1]),
        string_length(Rest1, RL), PL is min(RL, 60),
        sub_string(Rest1, 0, PL, _, Rest),
        syntax_error(kb_one_goal(Rest))
    ).

%   syntax_error_in(+Why, +Where, +Text): fail at the end of the text (the
%   clause is not closed yet); otherwise rethrow with the position in Text,
%   as term_string/3 reports it.
syntax_error_in(end_of_file, _, _) :- !, fail.
syntax_error_in(Why, stream(_, _, _, CharNo), Text) :- !,
    throw(error(syntax_error(Why), string(Text, CharNo))).
syntax_error_in(Why, Where, _) :-
    throw(error(syntax_error(Why), Where)).

%   Variables whose name starts with "_" are not reported (as the toplevel).
public_vars(VN, Pub) :-
    include([Name=_]>>(\+ sub_atom(Name, 0, 1, _, '_')), VN, Pub).

%!  kb_next(+Id, +N, +TimeLimit, -Json) is det.
%
%   Fetch up to N more solutions of query Id within TimeLimit seconds.
%   Json is `{"solutions": [...], "more": Bool, "cut": Count}`; the query is closed
%   when it has no more solutions or raised an error (then Json is
%   `{"error": {...}}`).
kb_next(Id, N, TL, Json) :-
    kb_next(Id, N, TL, 1000000, Json).

%!  kb_next(+Id, +N, +TimeLimit, +MaxValueBytes, -Json) is det.
%
%   As kb_next/4; a binding whose JSON is longer than MaxValueBytes is
%   replaced by `{"truncated": true, "bytes": Length, "preview": Prefix}`,
%   and the page's `"cut"` counts those bindings.
kb_next(Id, N, TL, MaxBytes, Json) :-
    must_be(nonneg, N),
    (   open_query(Id, Engine, Pub, Pending)
    ->  get_time(Now),
        Deadline is Now + TL,
        catch(with_output_to(string(Json0),
                             write_page(Engine, Pending, N, Deadline, MaxBytes, Engine1, Pending1)),
              E, true),
        (   nonvar(E)
        ->  kb_close(Id),
            error_json(E, Json)
        ;   Json = Json0,
            (   Pending1 == []
            ->  kb_close(Id)
            ;   retract(open_query(Id, Engine, Pub, _)),
                assertz(open_query(Id, Engine1, Pub, Pending1))
            )
        )
    ;   error_json(error(existence_error(query, Id), _), Json)
    ).

%   write_page(+Engine, +Pending, +N, +Deadline, +MaxBytes, -Engine1, -Pending1)
%   Write up to N answers as the JSON page `{"solutions": [...], "more": B,
%   "cut": K}` (K bindings replaced by a truncation marker),
%   fetching them as they are written: the answer held back from the last
%   page (Pending, [] or [A]) first. The page stops early once it is longer
%   than page_budget/2 (at least one answer is written). One more answer is
%   fetched to know whether more remain; it is held back as Pending1 (or
%   Pending1 = [] when there are no more). The engine's last ask of a page
%   tells it to disarm its alarm after answering, so the alarm is armed
%   once a page. Engine1 is `done` once the engine has run out (it is
%   destroyed then).
write_page(Engine, Pending, N, Deadline, MaxBytes, Engine1, Pending1) :-
    page_budget(MaxBytes, Budget),
    cut_values(_),
    write('{"solutions":['),
    page_rows(N, first, Engine, Pending, Deadline, MaxBytes, Budget, Engine1, Pending1),
    (   Pending1 == [] -> More = false ; More = true ),
    cut_values(Cut),
    format('],"more":~w,"cut":~d}', [More, Cut]).

page_budget(MaxBytes, Budget) :- Budget is max(4 * MaxBytes, 1048576).

page_rows(K, Sep, E0, P0, Deadline, MaxBytes, Budget, E, P) :-
    ( K =:= 0 -> Last = true ; Last = false ),
    next_of(E0, P0, Deadline, Last, A, E1),
    (   A == none
    ->  E = E1, P = []
    ;   K =:= 0
    ->  E = E1, P = [A]
    ;   ( Sep == first -> true ; put_char(',') ),
        write_row(A, MaxBytes),
        K1 is K - 1,
        (   K1 > 0, character_count(current_output, C), C > Budget
        ->  page_rows(0, more, E1, [], Deadline, MaxBytes, Budget, E, P)
        ;   page_rows(K1, more, E1, [], Deadline, MaxBytes, Budget, E, P)
        )
    ).

%   next_of(+Engine, +Pending, +Deadline, +Last, -Answer, -Engine1)
next_of(E, [A], _, _, A, E) :- !.
next_of(done, [], _, _, none, done) :- !.
next_of(E, [], Deadline, Last, A, E1) :-
    next_answer(E, Deadline, Last, A),
    (   A == none
    ->  catch(engine_destroy(E), _, true),
        E1 = done
    ;   E1 = E
    ).

next_answer(Engine, Deadline, Last, Answer) :-
    get_time(Now),
    Left is Deadline - Now,
    (   Left =< 0
    ->  throw(time_limit_exceeded)
    ;   true
    ),
    (   engine_post(Engine, limits(Left, Last), A)
    ->  A = answer(Bindings, R),
        (   R == inference_limit_exceeded
        ->  throw(inference_limit_exceeded)
        ;   Answer = Bindings
        )
    ;   Answer = none
    ).

%!  kb_close(+Id) is det.
%
%   Close query Id, freeing its engine; closing an unknown id is a no-op.
kb_close(Id) :-
    (   retract(open_query(Id, Engine, _, _))
    ->  ( Engine == done -> true ; catch(engine_destroy(Engine), _, true) )
    ;   true
    ).

%!  kb_open_count(-Count) is det.
kb_open_count(Count) :-
    aggregate_all(count, open_query(_, _, _, _), Count).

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
%   (`page(N, TimeLimit, MaxBytes, Mode)`, Mode `normal` or `throttled`:
%   query_throttle.pl; `page(N, TimeLimit, MaxBytes)` is a normal page). Json is `{"vars": [...], "tid": TID}`
%   (TID the thread's operating-system id, or null while it is not known yet)
%   or `{"error": {...}}` (then no thread is started and no reply follows).
kb_spawn(Id, Text, IL, Stack, Page, Json) :-
    catch(( parse_goal(Text, Goal, VN), kb_safe_goal(Goal) ), E, true),
    (   nonvar(E)
    ->  error_json(E, Json)
    ;   kb_plan(Goal, Planned),
        public_vars(VN, Pub),
        worker(Stack, T),
        assertz(query_in(Id, T)),
        thread_send_message(T, run(Id, Planned, Pub, IL)),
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
    thread_send_message(Parent, kb_worker_started(Me)),
    worker_loop.

worker_ended :-
    page_ended,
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
    thread_get_message(run(Id, Goal, Pub, IL)),
    nb_setval(kb_query_id, Id),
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
%   if the query had already ended.
kb_kill(Id, Signalled) :-
    (   with_mutex(kb_query_threads, retract(query_in(Id, T)))
    ->  Signalled = true,
        catch(thread_signal(T, abort), _, true)
    ;   Signalled = false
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
        page_ended,
        error_json(E, Json),
        reply(Id, Json)
    ).

%   The page under construction is the global variable kb_page:
%   page(Left, Budget, MaxBytes, Rows, Bytes, Alarm), Rows reversed.
query_pages(Id, Goal, Pub, IL) :-
    thread_get_message(Page),
    start_page(Page),
    (   call_with_inference_limit(kb_query:Goal, IL, R),
        (   R == inference_limit_exceeded
        ->  throw(inference_limit_exceeded)
        ;   true
        ),
        add_row(Id, Pub),
        fail
    ;   send_page(Id, false)
    ).

start_page(page(N, TL, MaxBytes)) :-
    !,
    start_page(page(N, TL, MaxBytes, normal)).
start_page(page(N, TL, MaxBytes, Mode)) :-
    page_started(Mode),
    alarm(TL, throw(time_limit_exceeded), Alarm, [remove(false)]),
    page_budget(MaxBytes, Budget),
    cut_values(_),
    nb_setval(kb_page, page(N, Budget, MaxBytes, [], 0, Alarm)).

%   add_row(+Id, +Bindings): a full page (N rows, or past its byte budget)
%   is sent with more=true when the next answer arrives; that answer opens
%   the next page once its request came.
add_row(Id, Pub) :-
    nb_getval(kb_page, page(Left, Budget, _, _, Bytes, _)),
    (   Left =:= 0
    ;   Bytes > Budget
    ),
    !,
    send_page(Id, true),
    thread_get_message(Page),
    start_page(Page),
    add_row(Id, Pub).
add_row(_, Pub) :-
    nb_getval(kb_page, page(Left, Budget, MaxBytes, Rows, Bytes, Alarm)),
    with_output_to(string(Row), write_row(Pub, MaxBytes)),
    string_length(Row, L),
    Left1 is Left - 1,
    Bytes1 is Bytes + L + 1,
    nb_setval(kb_page, page(Left1, Budget, MaxBytes, [Row|Rows], Bytes1, Alarm)).

send_page(Id, More) :-
    page_ended,
    nb_getval(kb_page, page(_, _, _, Rows0, _, Alarm)),
    catch(remove_alarm(Alarm), _, true),
    reverse(Rows0, Rows),
    atomic_list_concat(Rows, ',', Text),
    cut_values(Cut),
    format(string(Json), '{"solutions":[~w],"more":~w,"cut":~d}', [Text, More, Cut]),
    reply(Id, Json).

reply(Id, Json) :- user:kb_query_reply(Id, Json).

		 /*******************************
		 *     LIMITS INSIDE ENGINES    *
		 *******************************/

%   guarded(:Goal): run Goal with an alarm armed while it searches. The
%   time left and whether this is the last answer of the page are posted
%   with each engine_post/3 and fetched on every entry (the first call and
%   each redo); the alarm is armed on the first entry of a page and
%   removed after its last answer, when Goal fails, or when it raises.
:- meta_predicate guarded(0).
guarded(Goal) :-
    arm,
    (   catch(Goal, E, (disarm, throw(E)))
    *-> disarm_if_last,
        rearm_on_redo
    ;   disarm,
        fail
    ).
guarded(_) :-
    disarm,
    fail.

rearm_on_redo.
rearm_on_redo :- arm, fail.

arm :-
    (   catch(engine_fetch(limits(Left, Last)), _, fail)
    ->  nb_setval(kb_last, Last),
        (   nb_current(kb_alarm, Id), Id \== none
        ->  true
        ;   alarm(Left, throw(time_limit_exceeded), Id, [remove(false)]),
            nb_setval(kb_alarm, Id)
        )
    ;   nb_setval(kb_last, true)
    ).

disarm_if_last :-
    (   nb_current(kb_last, false)
    ->  true
    ;   disarm
    ).

disarm :-
    (   nb_current(kb_alarm, Id), Id \== none
    ->  catch(remove_alarm(Id), _, true),
        nb_setval(kb_alarm, none)
    ;   true
    ).
