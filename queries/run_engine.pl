:- module(kb_run_engine,
          [ kb_open/4,                  % +Text, +InferenceLimit, -Id, -Json
            kb_open/5,                  % +Text, +InferenceLimit, +Mode, -Id, -Json
            kb_next/4,                  % +Id, +N, +TimeLimit, -Json
            kb_next/5,                  % +Id, +N, +TimeLimit, +MaxValueBytes, -Json
            kb_next/6,                  % +Id, +N, +TimeLimit, +MaxValueBytes, +Format, -Json
            kb_next_reply/5,            % +Id, +N, +TimeLimit, +MaxValueBytes, +Format
            kb_close/1,                 % +Id
            kb_open_count/1,            % -Count
            page_budget/2               % +MaxValueBytes, -Budget
          ]).
/** <module> A user query paged through an SWI-Prolog engine

A query opened with kb_open/5 runs in an engine of the calling thread, so
that its solutions can be fetched page by page (the openEASE query /
next-solution / finish cycle). Each fetch runs under a wall-time limit (an
alarm armed inside the engine, the only place where it can interrupt the
search) and every solution search under call_with_inference_limit/3 (an
alarm does not reach an engine, so the counted limit of
inference_watch.pl does not apply here). run.pl re-exports these
predicates beside its query threads; its plunit tests (run.plt) are
these predicates' too.
*/

:- use_module(library(time)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(yall)).
:- use_module(run_parse, [prepared/4]).
:- use_module(run_all, [reply/2]).
:- use_module(answer_json, [page_open/3, page_open/4, page_add/3, page_put/6, page_text/3,
                            to_json/2, error_json/2]).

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
    catch(prepared(Text, Mode, Planned, Pub), E, true),
    (   nonvar(E)
    ->  Id = -1, error_json(E, Json)
    ;   engine_create(Page, engine_pages(kb_query:Planned, Pub, IL, Page), Engine),
        retract(query_counter(N0)), Id is N0 + 1, assertz(query_counter(Id)),
        assertz(open_query(Id, Engine, Pub, [])),
        maplist(arg(1), Pub, Names0),
        maplist([A, S]>>atom_string(A, S), Names0, Names),
        to_json(_{id: Id, vars: Names}, Json)
    ).

%!  kb_next(+Id, +N, +TimeLimit, -Json) is det.
%
%   Fetch up to N more solutions of query Id within TimeLimit seconds.
%   Json is the page text of answer_json.pl (a header line
%   `{"more": Bool, "cut": Count, "n": Rows, "iris": [...] | null}`, a
%   newline, the solutions as a JSON array); the query is closed when it has
%   no more solutions or raised an error (then Json is `{"error": {...}}`).
kb_next(Id, N, TL, Json) :-
    kb_next(Id, N, TL, 1000000, Json).

%!  kb_next(+Id, +N, +TimeLimit, +MaxValueBytes, -Json) is det.
%
%   As kb_next/4; a binding whose JSON is longer than MaxValueBytes is
%   replaced by `{"truncated": true, "bytes": Length, "preview": Prefix}`,
%   and the page's `"cut"` counts those bindings.
kb_next(Id, N, TL, MaxBytes, Json) :-
    kb_next(Id, N, TL, MaxBytes, json, Json).

%!  kb_next(+Id, +N, +TimeLimit, +MaxValueBytes, +Format, -Json) is det.
%
%   As kb_next/5; Format `cbor` asks for the rows as CBOR (answer_json.pl).
kb_next(Id, N, TL, MaxBytes, Format, Json) :-
    must_be(nonneg, N),
    must_be(oneof([json, cbor]), Format),
    (   open_query(Id, Engine, _, _)
    ->  catch(( engine_post(Engine, page(N, TL, MaxBytes, Format), page(More, Json0))
              ->  true
              ;   More = false, empty_page(Json0)
              ), E, true),
        (   nonvar(E)
        ->  kb_close(Id),
            error_json(E, Json)
        ;   Json = Json0,
            ( More == false -> kb_close(Id) ; true )
        )
    ;   error_json(error(existence_error(query, Id), _), Json)
    ).

%!  kb_next_reply(+Id, +N, +TimeLimit, +MaxValueBytes, +Format) is det.
%
%   As kb_next/6, the page handed to user:kb_query_reply(Id, Json) (a CBOR
%   page is binary: Python takes it from there as bytes).
kb_next_reply(Id, N, TL, MaxBytes, Format) :-
    kb_next(Id, N, TL, MaxBytes, Format, Json),
    reply(Id, Json).

empty_page(Json) :-
    page_open([], 0, P),
    page_text(P, false, Json).

%!  page_budget(+MaxValueBytes, -Budget) is det.
%
%   The bytes a page may hold before it is full, whatever its row count.
page_budget(MaxBytes, Budget) :- Budget is max(4 * MaxBytes, 1048576).

%   engine_pages(:Goal, +Pub, +IL, -Page): the goal of a query's engine.
%   Each engine_post/3 of `page(N, TimeLimit, MaxBytes)` gets the next page
%   `page(More, Json)`: the answers are added to a page (answer_json.pl) as
%   the search finds them, inside the engine, so that a page costs one
%   engine switch. A full page (N rows, or past its byte budget) is yielded
%   when the next answer arrives; that answer opens the next page, so
%   More is true only if another answer exists. The page's alarm is armed
%   inside the engine, where it can interrupt the search.
engine_pages(Goal, Pub, IL, Page) :-
    State = state(none),
    engine_fetch(Request),
    epage_open(State, Request, Pub),
    catch(engine_search(State, Goal, Pub, IL, Page), E,
          ( epage_disarm(State), throw(E) )).

engine_search(State, Goal, Pub, IL, Page) :-
    (   call_with_inference_limit(Goal, IL, R),
        (   R == inference_limit_exceeded
        ->  throw(inference_limit_exceeded)
        ;   true
        ),
        engine_answer(State, Pub, Page)
    ;   epage_close(State, false, Page)
    ).

engine_answer(State, Pub, Page) :-
    arg(1, State, epage(N, Budget, MaxBytes, P, _)),
    page_put(P, Pub, MaxBytes, N, Budget, Full),
    (   Full == true
    ->  epage_close(State, true, Page0),
        (   Page = Page0
        ;   engine_fetch(Request),
            epage_open(State, Request, Pub),
            arg(1, State, epage(_, _, MaxBytes1, P1, _)),
            page_add(P1, Pub, MaxBytes1),
            fail
        )
    ;   fail
    ).

epage_open(State, page(N, TL, MaxBytes, Format), Pub) :-
    must_be(nonneg, N),
    maplist(arg(1), Pub, Names),
    page_open(Names, MaxBytes, Format, P),
    page_budget(MaxBytes, Budget),
    sig_atomic(( alarm(TL, throw(time_limit_exceeded), Alarm, [remove(false)]),
                 nb_setarg(1, State, epage(N, Budget, MaxBytes, P, Alarm)) )).

epage_close(State, More, page(More, Json)) :-
    arg(1, State, epage(_, _, _, P, _)),
    epage_disarm(State),
    page_text(P, More, Json).

%   epage_disarm(+State): the page's alarm removed and replaced by `none`,
%   with signals blocked (query_throttle:disarm/1 says why: a removed
%   alarm's handle must not be removed again, by the engine's error
%   handler after a later page failed to open).
epage_disarm(State) :-
    sig_atomic(epage_take_alarm(State)).

epage_take_alarm(State) :-
    (   arg(1, State, epage(N, Budget, MaxBytes, P, Alarm)),
        Alarm \== none
    ->  nb_setarg(1, State, epage(N, Budget, MaxBytes, P, none)),
        catch(remove_alarm(Alarm), error(_, _), true)
    ;   true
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
