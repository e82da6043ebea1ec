:- module(kb_run_all,
          [ kb_all/10,                  % +Id, +Text, +InferenceLimit, +Mode, +N, +TimeLimit, +MaxValueBytes, +Format,
                                        % +Handoff, -Vars
            reply/2                     % +Id, +Json
          ]).
/** <module> All solutions of a user query as one page, in the calling thread

The way Engine.query() asks for all solutions (queries/engine.py): one call,
no engine and no engine switch, the page written as the search finds the
answers. run.pl re-exports kb_all/10 beside its paged queries.
*/

:- use_module(library(time)).
:- use_module(library(apply)).
:- use_module(run_parse, [prepared/4]).
:- use_module(inference_watch, [set_inference_limit/1, watch_inferences/0, unwatch_inferences/0,
                                solution_within/0]).
:- use_module(answer_json, [page_open/4, page_put/6, page_size/3, page_text/3, page_close/1, page_keep/3,
                            to_json/2, error_json/2]).

%!  kb_all(+Id, +Text, +InferenceLimit, +Mode, +N, +TimeLimit, +MaxValueBytes, +Format, +Handoff, -Vars) is det.
%
%   The first N solutions of the goal in Text as one page, written as
%   the search finds them, in the calling thread, without an engine (the
%   way Engine.query() asks for all solutions: one call, no engine switch,
%   no page's byte budget, only N). The page (or `{"error": {...}}`) goes
%   to user:kb_query_reply(Id, Page); with Handoff `keep` a page of the C
%   writer is kept in C under Id instead, for the caller to take
%   (answer_native/kb_answer.c, kb_answer_take(): no Prolog string is made
%   of it; Handoff `reply` always replies). Its `more` says whether another
%   solution exists. Vars is `{"vars": [...]}` (`[]` after an error). Mode,
%   InferenceLimit (per solution; counted for the page in all when the page
%   stays within it, see all_rows/9) and MaxValueBytes are as for
%   kb_open/5 and kb_next/6; Format is as for page_open/4 (`marshal`: the
%   rows as Python's marshal data of the solutions, which Engine.query()
%   asks for); TimeLimit (seconds) holds for the whole page.
kb_all(Id, Text, IL, Mode, N, TL, MaxBytes, Format, Handoff, Vars) :-
    must_be(nonneg, N),
    must_be(oneof([json, cbor, marshal]), Format),
    must_be(oneof([reply, keep]), Handoff),
    catch(all_page(Text, IL, Mode, N, TL, MaxBytes, Format, Names, P, More), E,
          ( Names = [], error_json(E, Json) )),
    to_json(_{vars: Names}, Vars),
    (   nonvar(Json)
    ->  reply(Id, Json)
    ;   Handoff == keep,
        page_keep(P, More, Id)          % the C writer's: its bytes stay in C for the caller to take
    ->  true
    ;   page_text(P, More, Json),
        reply(Id, Json)
    ).

all_page(Text, IL, Mode, N, TL, MaxBytes, Format, Names, P, More) :-
    prepared(Text, Mode, Planned, Pub),
    maplist(arg(1), Pub, Names0),
    maplist([A, S]>>atom_string(A, S), Names0, Names),
    setup_call_cleanup(
        alarm(TL, throw(time_limit_exceeded), Alarm, [remove(false)]),
        all_rows(kb_query:Planned, Pub, Names0, IL, MaxBytes, Format, N, P, More),
        catch(remove_alarm(Alarm), error(_, _), true)).

%   all_rows(:Goal, +Pub, +Names, +IL, +MaxBytes, +Format, +N, -Page, -More):
%   the answers put into a new Page until the one after the Nth (then More
%   is true) or the last. The page's inferences are counted in all, not
%   limited (inference_watch.pl; its alarm stops a page once past IL): a
%   page within IL inferences in all has no solution past IL. A page past
%   IL with rows in it runs again with the limit armed per solution (the
%   answers come in the same order), as the limit is meant; one past IL
%   without rows had its first solution past it.
all_rows(Goal, Pub, Names, IL, MaxBytes, Format, N, P, More) :-
    page_open(Names, MaxBytes, Format, P0),
    set_inference_limit(IL),
    catch(setup_call_cleanup(watch_inferences,
                             ( rows(Goal, Pub, P0, MaxBytes, N, More0), solution_within ),
                             unwatch_inferences),
          inference_limit_exceeded, Over = true),
    (   Over \== true
    ->  P = P0, More = More0
    ;   page_size(P0, 0, _)
    ->  page_close(P0),
        throw(inference_limit_exceeded)
    ;   page_close(P0),
        page_open(Names, MaxBytes, Format, P),
        rows(call_with_inference_limit(Goal, IL, R1), R1, Pub, P, MaxBytes, N, More)
    ).

rows(Goal, Pub, P, MaxBytes, N, More) :-
    rows(Goal, !, Pub, P, MaxBytes, N, More).

%   rows(:Goal, ?Result, ...): Result is call_with_inference_limit/3's, when Goal calls it.
rows(Goal, R, Pub, P, MaxBytes, N, More) :-
    Budget is 1 << 62,
    (   call(Goal),
        (   R == inference_limit_exceeded
        ->  throw(inference_limit_exceeded)
        ;   true
        ),
        page_put(P, Pub, MaxBytes, N, Budget, Full),
        Full == true
    ->  More = true
    ;   More = false
    ).

%!  reply(+Id, +Json) is det.
%
%   Hand Json, the page or the end of query Id, to the host program
%   (user:kb_query_reply/2, a foreign predicate of Python's).
reply(Id, Json) :- user:kb_query_reply(Id, Json).
