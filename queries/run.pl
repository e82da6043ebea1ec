:- module(kb_run,
          [ kb_open/4,                  % +Text, +InferenceLimit, -Id, -Json
            kb_next/4,                  % +Id, +N, +TimeLimit, -Json
            kb_close/1,                 % +Id
            kb_open_count/1,            % -Count
            kb_json_value/2             % +Term, -JsonValue
          ]).
/** <module> Running user queries: parse, plan, page through solutions under limits

A query is parsed from text, planned (kb_plan/2), and run in an SWI-Prolog
engine so that its solutions can be fetched page by page (the openEASE
query / next-solution / finish cycle). Each fetch runs under a wall-time
limit (an alarm armed inside the engine, the only place where it can
interrupt the search) and every solution search under an inference limit.
Results are JSON strings built here: one round trip per page.
*/

:- use_module(library(time)).
:- use_module(library(http/json)).
:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(plan, [kb_plan/2]).

:- dynamic open_query/4.                % Id, Engine, VarNames, Pending
:- dynamic query_counter/1.
query_counter(0).

%!  kb_open(+Text, +InferenceLimit, -Id, -Json) is det.
%
%   Parse and plan the goal in Text and open it as query Id. Json is
%   `{"id": Id, "vars": [...]}` or `{"error": {...}}` (then Id is -1).
kb_open(Text, IL, Id, Json) :-
    catch(parse_goal(Text, Goal, VN), E, true),
    (   nonvar(E)
    ->  Id = -1, error_json(E, Json)
    ;   kb_plan(Goal, Planned),
        public_vars(VN, Pub),
        Templ = answer(Pub, R),
        engine_create(Templ, guarded(call_with_inference_limit(user:Planned, IL, R)), Engine),
        retract(query_counter(N0)), Id is N0 + 1, assertz(query_counter(Id)),
        assertz(open_query(Id, Engine, Pub, none)),
        maplist(arg(1), Pub, Names0),
        maplist([A, S]>>atom_string(A, S), Names0, Names),
        to_json(_{id: Id, vars: Names}, Json)
    ).

parse_goal(Text, Goal, VN) :-
    split_string(Text, "", " \t\r\n", [T0]),
    (   sub_string(T0, B, 1, 0, "."), B > 0
    ->  T1 = T0
    ;   string_concat(T0, " .", T1)
    ),
    term_string(Goal, T1, [variable_names(VN), syntax_errors(error)]),
    (   var(Goal)
    ->  instantiation_error(Goal)
    ;   callable(Goal)
    ->  true
    ;   type_error(callable, Goal)
    ).

%   Variables whose name starts with "_" are not reported (as the toplevel).
public_vars(VN, Pub) :-
    include([Name=_]>>(\+ sub_atom(Name, 0, 1, _, '_')), VN, Pub).

%!  kb_next(+Id, +N, +TimeLimit, -Json) is det.
%
%   Fetch up to N more solutions of query Id within TimeLimit seconds.
%   Json is `{"solutions": [...], "more": Bool}`; the query is closed
%   when it has no more solutions or raised an error (then Json is
%   `{"error": {...}}`).
kb_next(Id, N, TL, Json) :-
    (   open_query(Id, Engine, Pub, Pending)
    ->  get_time(Now),
        Deadline is Now + TL,
        catch(fetch(Engine, Pending, N, Deadline, Rows, More), E, true),
        (   nonvar(E)
        ->  kb_close(Id),
            error_json(E, Json)
        ;   (   More = more(Next)
            ->  retract(open_query(Id, Engine, Pub, _)),
                assertz(open_query(Id, Engine, Pub, Next)),
                MoreB = true
            ;   kb_close(Id),
                MoreB = false
            ),
            maplist(row_json, Rows, JRows),
            to_json(_{solutions: JRows, more: MoreB}, Json)
        )
    ;   error_json(error(existence_error(query, Id), _), Json)
    ).

%   fetch(+Engine, +Pending, +N, +Deadline, -Rows, -More)
%   Rows are N answers (the pending one first); More is more(Answer)
%   holding one answer looked ahead, or none.
fetch(Engine, Pending, N, Deadline, Rows, More) :-
    (   Pending == none
    ->  next_answer(Engine, Deadline, First)
    ;   First = Pending
    ),
    (   First == none
    ->  Rows = [], More = none
    ;   N =< 0
    ->  Rows = [], More = more(First)
    ;   Rows = [First|Rest],
        N1 is N - 1,
        fetch(Engine, none, N1, Deadline, Rest, More)
    ).

next_answer(Engine, Deadline, Answer) :-
    get_time(Now),
    Left is Deadline - Now,
    (   Left =< 0
    ->  throw(time_limit_exceeded)
    ;   true
    ),
    (   engine_post(Engine, limits(Left), A)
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
    ->  catch(engine_destroy(Engine), _, true)
    ;   true
    ).

%!  kb_open_count(-Count) is det.
kb_open_count(Count) :-
    aggregate_all(count, open_query(_, _, _, _), Count).

		 /*******************************
		 *     LIMITS INSIDE ENGINES    *
		 *******************************/

%   guarded(:Goal): run Goal with an alarm armed while it searches. The
%   time left is posted with each engine_post/3 and fetched on every
%   entry: the first call and each redo.
:- meta_predicate guarded(0).
guarded(Goal) :-
    arm,
    (   catch(Goal, E, (disarm, throw(E)))
    *-> disarm,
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
    (   catch(engine_fetch(limits(Left)), _, fail)
    ->  alarm(Left, throw(time_limit_exceeded), Id, [remove(false)]),
        nb_setval(kb_alarm, Id)
    ;   nb_setval(kb_alarm, none)
    ).

disarm :-
    (   nb_current(kb_alarm, Id), Id \== none
    ->  catch(remove_alarm(Id), _, true),
        nb_setval(kb_alarm, none)
    ;   true
    ).

		 /*******************************
		 *             JSON             *
		 *******************************/

row_json(Bindings, Dict) :-
    foldl([Name=Value, D0, D]>>(kb_json_value(Value, J), put_dict(Name, D0, J, D)), Bindings, _{}, Dict).

%!  kb_json_value(+Term, -Json) is det.
%
%   JSON form of a binding: numbers as numbers (infinities and NaN as
%   strings), atoms and strings as strings, proper lists as arrays,
%   compound terms as `{"functor": F, "args": [...]}`, unbound as null.
kb_json_value(V, null) :- var(V), !.
kb_json_value(V, J) :- float(V), !, ( V =:= inf -> J = "inf" ; V =:= -inf -> J = "-inf" ; V =\= V -> J = "nan" ; J = V ).
kb_json_value(V, V) :- number(V), !.
kb_json_value(V, S) :- atom(V), !, atom_string(V, S).
kb_json_value(V, V) :- string(V), !.
kb_json_value(V, J) :- is_list(V), !, maplist(kb_json_value, V, J).
kb_json_value(V, _{functor: F, args: Js}) :-
    compound(V), !,
    compound_name_arguments(V, Name, Args),
    atom_string(Name, F),
    maplist(kb_json_value, Args, Js).
kb_json_value(V, S) :- term_string(V, S).

to_json(Dict, Json) :-
    with_output_to(string(Json),
                   json_write_dict(current_output, Dict,
                                   [width(0), null(null), true(true), false(false)])).

error_json(E, Json) :-
    error_kind(E, Kind),
    message_text(E, Msg),
    to_json(_{error: _{kind: Kind, message: Msg}}, Json).

error_kind(time_limit_exceeded, time_limit) :- !.
error_kind(inference_limit_exceeded, inference_limit) :- !.
error_kind(error(syntax_error(_), _), syntax) :- !.
error_kind(error(kb_error(ambiguous_name(_, _)), _), ambiguous_name) :- !.
error_kind(error(existence_error(query, _), _), unknown_query) :- !.
error_kind(error(permission_error(_, _, _), _), permission) :- !.
error_kind(_, runtime).

message_text(time_limit_exceeded, "the query exceeded its time limit and was stopped") :- !.
message_text(inference_limit_exceeded, "the query exceeded its inference limit and was stopped") :- !.
message_text(error(kb_error(ambiguous_name(Name, Cands)), _), Msg) :- !,
    format(string(Msg), "name ~q is ambiguous: candidates ~q", [Name, Cands]).
message_text(E, Msg) :-
    catch(message_to_codes(E, Msg0), _, fail), !,
    Msg = Msg0.
message_text(E, Msg) :-
    format(string(Msg), "~q", [E]).

message_to_codes(E, Msg) :-
    '$messages':translate_message(E, Lines, []),
    with_output_to(string(Msg0), print_message_lines(current_output, '', Lines)),
    split_string(Msg0, "", " \n", [Msg]).

:- multifile prolog:message//1.
prolog:message(error(kb_error(ambiguous_name(Name, Cands)), _)) -->
    [ 'name ~q is ambiguous: candidates ~q'-[Name, Cands] ].
