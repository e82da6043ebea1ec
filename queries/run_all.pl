:- module(kb_run_all,
          [ kb_all/10                   % +Id, +Text, +InferenceLimit, +Mode, +N, +TimeLimit, +MaxValueBytes, +Format,
                                        % +Handoff, -Vars
          ]).
/** <module> All solutions of a user query as one page, in the calling thread

The way Engine.query() asks for all solutions (queries/engine.py): one call,
no engine and no engine switch, the page written as the search finds the
answers. run.pl re-exports kb_all/10 beside its paged queries.
*/

:- use_module(library(time)).
:- use_module(library(apply)).
:- use_module(run_parse, [prepared/4]).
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
%   InferenceLimit (per solution; armed once for the page when the page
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
%   is true) or the last. The page's inferences are counted, not limited
%   (within_inferences/3): a page within IL inferences in all has no
%   solution past IL. A page past IL with rows in it runs again with the
%   limit armed per solution (the answers come in the same order), as the
%   limit is meant; one past IL without rows had its first solution past it.
all_rows(Goal, Pub, Names, IL, MaxBytes, Format, N, P, More) :-
    page_open(Names, MaxBytes, Format, P0),
    within_inferences(rows(Goal, Pub, P0, MaxBytes, N, More0), IL, Within),
    (   Within == true
    ->  P = P0, More = More0
    ;   page_size(P0, 0, _)
    ->  page_close(P0),
        throw(inference_limit_exceeded)
    ;   page_close(P0),
        page_open(Names, MaxBytes, Format, P),
        rows(call_with_inference_limit(Goal, IL, R1), R1, Pub, P, MaxBytes, N, More)
    ).

%   within_inferences(:Goal, +IL, -Within): Goal run once; Within is true
%   if this thread counted at most IL inferences from its start to its end,
%   else false. The count is also looked at every inference_watch_interval/1
%   seconds (watch_alarms/1), which stops Goal once it passed IL. Counting
%   costs nothing; call_with_inference_limit/3 makes every call of the
%   search check its limit (~8 % of the verbatim join).
within_inferences(Goal, IL, Within) :-
    statistics(inferences, I0),
    Max is I0 + IL,
    setup_call_cleanup(
        watch_alarms(Max),
        catch(Goal, inference_limit_exceeded, true),
        unwatch),
    statistics(inferences, I1),
    (   I1 =< Max
    ->  Within = true
    ;   Within = false
    ).

inference_watch_interval(0.01).

%   watch_alarms(+Max): two alarms (library(time), remove(false)) in the
%   global variable kb_inference_watch, the first one armed: each one's goal
%   arms the other, since an alarm cannot be armed again while its goal
%   runs, and one that fired is armed again by uninstall_alarm/1 and
%   install_alarm/2. Made and recorded with signals blocked, as query_throttle.pl's
%   arm_alarm/3 (a handle of library(time) must be removed exactly once).
watch_alarms(Max) :-
    inference_watch_interval(S),
    sig_atomic(( alarm(S, inference_watch(Max, 2), A, [remove(false)]),
                 alarm(S, inference_watch(Max, 1), B, [remove(false), install(false)]),
                 nb_setval(kb_inference_watch, watch(A, B)) )).

unwatch :-
    sig_atomic(( nb_current(kb_inference_watch, watch(A, B))
               ->  nb_setval(kb_inference_watch, none),
                   catch(remove_alarm(A), error(_, _), true),
                   catch(remove_alarm(B), error(_, _), true)
               ;   true
               )).

%   inference_watch(+Max, +Next): an alarm's goal: stop the goal if this
%   thread counted more than Max inferences, else arm alarm Next (1 or 2)
%   of kb_inference_watch.
inference_watch(Max, Next) :-
    statistics(inferences, I),
    (   I > Max
    ->  throw(inference_limit_exceeded)
    ;   nb_getval(kb_inference_watch, W),
        arg(Next, W, Alarm),
        inference_watch_interval(S),
        uninstall_alarm(Alarm),                 % it fired: its goal ended an interval ago
        install_alarm(Alarm, S)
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

reply(Id, Json) :- user:kb_query_reply(Id, Json).
