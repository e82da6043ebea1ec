:- module(kb_run,
          [ kb_open/4,                  % +Text, +InferenceLimit, -Id, -Json
            kb_open/5,                  % +Text, +InferenceLimit, +Mode, -Id, -Json
            kb_safe_goal/1,             % +Goal
            kb_next/4,                  % +Id, +N, +TimeLimit, -Json
            kb_next/5,                  % +Id, +N, +TimeLimit, +MaxValueBytes, -Json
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
:- use_module(params, []).
:- use_module(designators, []).
:- use_module(library(sandbox)).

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
    kb_next(Id, N, TL, 1000000, Json).

%!  kb_next(+Id, +N, +TimeLimit, +MaxValueBytes, -Json) is det.
%
%   As kb_next/4; a binding whose JSON is longer than MaxValueBytes is
%   replaced by `{"truncated": true, "bytes": Length, "preview": Prefix}`.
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
%   Write up to N answers as the JSON page `{"solutions": [...], "more": B}`,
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
    write('{"solutions":['),
    page_rows(N, first, Engine, Pending, Deadline, MaxBytes, Budget, Engine1, Pending1),
    (   Pending1 == [] -> More = false ; More = true ),
    format('],"more":~w}', [More]).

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
		 *           SANDBOX            *
		 *******************************/

%   User queries run in module kb_query: it imports the memory predicates
%   and defines nothing, so there is no dynamic predicate a query could
%   assert to or retract from.
setup_query_module :-
    set_module(kb_query:base(system)),
    forall(( query_module(M),
             module_property(M, exports(PIs)),
             member(Name/Arity, PIs) ),
           ( functor(H, Name, Arity), kb_query:import(M:H) )).

%   The modules whose exports user queries may call.
query_module(kb).
query_module(kb_params).
query_module(kb_designators).
:- initialization(setup_query_module, now).

%!  kb_safe_goal(+Goal) is det.
%
%   Succeed if Goal may run on behalf of an untrusted user: it passes
%   library(sandbox)'s safe_goal/1 in module kb_query and calls none of
%   the predicates denied below (database changes, blocking calls,
%   output to the server's streams).
%
%   @error kb_error(rejected(Culprit, Why)) if it may not.
kb_safe_goal(Goal) :-
    variant_sha1(Goal, Hash),
    (   proven_safe(Hash)
    ->  true
    ;   prove_safe(Goal),
        remember_safe(Hash)
    ).

%   Proofs are remembered by the goal's variant hash (robots ask the same
%   questions again and again); the table is bounded.
:- dynamic proven_safe/1.
remember_safe(Hash) :-
    (   predicate_property(proven_safe(_), number_of_clauses(N)), N >= 10000
    ->  retractall(proven_safe(_))
    ;   true
    ),
    assertz(proven_safe(Hash)).

prove_safe(Goal) :-
    (   denied_subgoal(Goal, Culprit)
    ->  throw(error(kb_error(rejected(Culprit, denied)), _))
    ;   true
    ),
    catch(safe_goal(kb_query:Goal), error(E, _),
          throw(error(kb_error(rejected(Goal, E)), _))).

denied_subgoal(G, _) :- var(G), !, fail.
denied_subgoal(G, G) :- callable(G), denied(G), !.
denied_subgoal(G, C) :- compound(G), arg(_, G, A), denied_subgoal(A, C), !.

denied(G) :- functor(G, N, A), denied_pi(N, A), !.
denied(M:_) :- \+ ( atom(M), public_module(M) ), !.
denied(format(Sink, Fmt, _)) :- ( \+ memory_sink(Sink) ; \+ bounded_format(Fmt) ), !.
denied(catch(_, C, _)) :- \+ safe_catcher(C), !.
denied(catch_with_backtrace(_, C, _)) :- \+ safe_catcher(C), !.

%   Module-qualified goals may name only these modules: the memory's
%   predicates and facts and the plain libraries. Other modules hold the
%   service's state (kb_run keeps every client's open queries).
public_module(kb).
public_module(kb_facts).
public_module(kb_params).
public_module(kb_designators).
public_module(kb_query).
public_module(system).
public_module(lists).
public_module(apply).
public_module(aggregate).
public_module(pairs).
public_module(strings).
public_module(solution_sequences).

%   A catcher that could match the limit exceptions would let a query run
%   on after its time or inference limit: it must be written out and must
%   not unify with them.
safe_catcher(C) :-
    nonvar(C),
    \+ C = time_limit_exceeded,
    \+ C = inference_limit_exceeded,
    \+ C = '$aborted',
    \+ C = unwind(_).

%   format/3 into memory is allowed for format texts written out in the
%   query whose directives take no `*` argument and no numeric argument
%   above 10000 (`~*c` and `~100000000c` build huge atoms in C, beyond the
%   reach of the time limit).
bounded_format(Fmt) :-
    ground(Fmt),
    catch(text_to_string(Fmt, S), _, fail),
    string_codes(S, Cs),
    bounded_directives(Cs).

bounded_directives([]).
bounded_directives([0'~|Cs]) :- !,
    digits(Cs, Ds, Rest),
    (   Rest = [0'*|_] -> fail ; true ),
    (   Ds == [] -> true ; number_codes(N, Ds), N =< 10000 ),
    (   Rest = [_|Rest1] -> bounded_directives(Rest1) ; true ).
bounded_directives([_|Cs]) :-
    bounded_directives(Cs).

digits([C|Cs], [C|Ds], Rest) :- code_type(C, digit), !, digits(Cs, Ds, Rest).
digits(Cs, [], Cs).

memory_sink(S) :- var(S), !, fail.
memory_sink(atom(_)).
memory_sink(string(_)).
memory_sink(codes(_)).
memory_sink(codes(_, _)).
memory_sink(chars(_)).
memory_sink(chars(_, _)).

denied_pi(assert, 1). denied_pi(asserta, 1). denied_pi(assertz, 1).
denied_pi(asserta, 2). denied_pi(assertz, 2). denied_pi(retract, 1).
denied_pi(retractall, 1). denied_pi(abolish, 1). denied_pi(abolish, 2).
denied_pi(erase, 1). denied_pi(recorda, 2). denied_pi(recorda, 3).
denied_pi(recordz, 2). denied_pi(recordz, 3). denied_pi(flag, 3).
denied_pi(nb_setval, 2). denied_pi(b_setval, 2). denied_pi(sleep, 1).
denied_pi(write, 1). denied_pi(writeln, 1). denied_pi(print, 1).
denied_pi(writeq, 1). denied_pi(write_canonical, 1). denied_pi(write_term, 2).
denied_pi(print_message, 2). denied_pi(nl, 0). denied_pi(put_char, 1).
denied_pi(format, 1). denied_pi(format, 2). denied_pi(portray_clause, 1).
denied_pi(tab, 1). denied_pi(listing, 0). denied_pi(listing, 1).
%   Queries load no code: a library's load-time directives run as trusted
%   code (library(inclpr) sets a global flag, for one).
denied_pi(use_module, 1). denied_pi(use_module, 2). denied_pi(ensure_loaded, 1).
denied_pi(consult, 1). denied_pi(load_files, 1). denied_pi(load_files, 2).
denied_pi(reexport, 1). denied_pi(reexport, 2). denied_pi(autoload, 1). denied_pi(autoload, 2).
denied_pi(set_prolog_flag, 2). denied_pi(create_prolog_flag, 3).

%   The memory predicates are safe: they read static facts and call the
%   pose lookups, which only read.
:- multifile sandbox:safe_primitive/1.
sandbox:safe_primitive(kb:episode(_)).
sandbox:safe_primitive(kb:episode_tag(_, _)).
sandbox:safe_primitive(kb:occurs(_, _, _, _)).
sandbox:safe_primitive(kb:type(_, _)).
sandbox:safe_primitive(kb:subclass_of(_, _)).
sandbox:safe_primitive(kb:property(_, _, _)).
sandbox:safe_primitive(kb:time_between(_, _, _)).
sandbox:safe_primitive(kb:time_between(_, _)).
sandbox:safe_primitive(kb:time_value(_, _)).
sandbox:safe_primitive(kb:actor_pose(_, _, _, _)).
sandbox:safe_primitive(kb:actor_trajectory(_, _, _, _, _)).
sandbox:safe_primitive(kb:bone_pose(_, _, _, _, _)).
sandbox:safe_primitive(kb:object_dimensions(_, _)).
sandbox:safe_primitive(kb:kb_resolve(_, _)).
sandbox:safe_primitive(kb:kb_predicate(_, _, _)).
%   The motion-parameter predicates read the same facts; the heuristics
%   reseed the random generator, which only affects later random numbers.
%   kb_params re-exports predicates of the modules in params/: the
%   sandbox looks them up in the module that defines them.
term_expansion(safe_parameter_predicates, Clauses) :-
    findall(sandbox:safe_primitive(D:H),
            ( member(M, [kb_params, kb_designators]),
              module_property(M, exports(PIs)),
              member(N/A, PIs), functor(H, N, A),
              (   predicate_property(M:H, imported_from(D0)) -> D = D0 ; D = M ) ),
            Clauses).
safe_parameter_predicates.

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

		 /*******************************
		 *             JSON             *
		 *******************************/

%   write_row(+Bindings, +MaxBytes): one answer as a JSON object. The keys
%   are the same in every row; their JSON text is made once and kept.
write_row(Bindings, MaxBytes) :-
    row_keys(Bindings, Keys),
    put_char('{'),
    (   acyclic_term(Bindings)
    ->  write_values(Bindings, Keys, MaxBytes)
    ;   write_values_checked(Bindings, Keys, MaxBytes)
    ),
    put_char('}').

row_keys(Bindings, Keys) :-
    maplist(arg(1), Bindings, Names),
    (   nb_current(kb_row_keys, Names-Keys0)
    ->  Keys = Keys0
    ;   key_texts(Names, first, Keys),
        nb_setval(kb_row_keys, Names-Keys)
    ).

key_texts([], _, []).
key_texts([N|Ns], Pos, [K|Ks]) :-
    with_output_to(string(K0), json:json_write_string(current_output, N)),
    ( Pos == first -> format(string(K), "~w:", [K0]) ; format(string(K), ",~w:", [K0]) ),
    key_texts(Ns, rest, Ks).

write_values([], [], _).
write_values([_=V|Bs], [K|Ks], MaxBytes) :-
    write(K),
    write_value(V, MaxBytes),
    write_values(Bs, Ks, MaxBytes).

write_values_checked([], [], _).
write_values_checked([_=V|Bs], [K|Ks], MaxBytes) :-
    write(K),
    write_capped(V, MaxBytes),
    write_values_checked(Bs, Ks, MaxBytes).

%   write_value(+Value, +MaxBytes): as write_capped/2 for an acyclic value,
%   with fast paths for the common cases (IRIs, numbers, poses).
write_value(V, MaxBytes) :-
    atom(V), atom_length(V, L), L * 6 < MaxBytes, !,  % even fully escaped it fits
    json:json_write_string(current_output, V).
write_value(V, _) :- integer(V), !, write(V).
write_value(V, _) :-
    is_list(V), V = [_|_], length(V, N), N =< 64,
    catch(sum_list(V, S), _, fail), float(S), S =:= S, S =\= inf, S =\= -inf, !,
    atomic_list_concat(V, ',', Text),       % finite numbers only: valid JSON
    put_char('['), write(Text), put_char(']').
write_value(V, MaxBytes) :- write_capped(V, MaxBytes).

%   write_capped(+Value, +MaxBytes): Value as JSON, or a truncation marker
%   `{"truncated": true, "bytes": Length, "preview": Prefix}` when its JSON
%   is longer than MaxBytes.
write_capped(V, _) :-
    \+ acyclic_term(V), !,
    format(string(Pre), "~W", [V, [max_depth(12), quoted(true)]]),
    to_json(_{truncated: true, cyclic: true, preview: Pre}, Marker),
    write(Marker).
write_capped(V, MaxBytes) :-
    (   small_term(V, MaxBytes)
    ->  write_json(V)
    ;   with_output_to(string(S), write_json(V)),
        string_length(S, L),
        (   L > MaxBytes
        ->  Len is min(200, L), sub_string(S, 0, Len, _, Pre),
            to_json(_{truncated: true, bytes: L, preview: Pre}, Marker),
            write(Marker)
        ;   write(S)
        )
    ).

small_term(V, _) :- var(V), !.
small_term(V, _) :- number(V), !.
small_term(V, MaxBytes) :- atom(V), !, atom_length(V, L), L * 6 < MaxBytes.
small_term(V, MaxBytes) :- string(V), !, string_length(V, L), L * 6 < MaxBytes.
small_term(V, _) :- is_list(V), length(V, N), N =< 64, maplist(number, V), !.  % poses
small_term(V, MaxBytes) :- term_size(V, Cells), Cells * 32 < MaxBytes.

%   write_json(+Term): the JSON form of kb_json_value/2, written directly.
write_json(V) :- var(V), !, write(null).
write_json(V) :- float(V), !,
    (   V =:= inf -> write('"inf"')
    ;   V =:= -inf -> write('"-inf"')
    ;   V =\= V -> write('"nan"')
    ;   write(V)
    ).
write_json(V) :- number(V), !, write(V).
write_json(V) :- atom(V), !, json:json_write_string(current_output, V).
write_json(V) :- string(V), !, json:json_write_string(current_output, V).
write_json(V) :- is_list(V), !, put_char('['), write_items(V), put_char(']').
write_json(V) :- compound(V), !,
    compound_name_arguments(V, Name, Args),
    write('{"functor":'), json:json_write_string(current_output, Name),
    write(',"args":['), write_items(Args), write(']}').
write_json(V) :- term_string(V, S), json:json_write_string(current_output, S).

write_items([]).
write_items([X|Xs]) :- write_json(X), ( Xs == [] -> true ; put_char(','), write_items(Xs) ).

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
error_kind(error(kb_error(rejected(_, _)), _), rejected) :- !.
error_kind(error(resource_error(_), _), resource) :- !.
error_kind(_, runtime).

message_text(time_limit_exceeded, "the query exceeded its time limit and was stopped") :- !.
message_text(inference_limit_exceeded, "the query exceeded its inference limit and was stopped") :- !.
message_text(error(kb_error(rejected(G, Why)), _), Msg) :- !,
    why_text(Why, WhyText),
    format(string(Msg), "rejected by the sandbox: ~W ~w", [G, [max_depth(6), quoted(true)], WhyText]).
message_text(E, Msg) :-
    catch(message_to_codes(E, Msg0), _, fail), !,
    Msg = Msg0.
message_text(E, Msg) :-
    format(string(Msg), "~q", [E]).

message_to_codes(E, Msg) :-
    '$messages':translate_message(E, Lines, []),
    with_output_to(string(Msg0), print_message_lines(current_output, '', Lines)),
    split_string(Msg0, "", " \n", [Msg]).

why_text(denied, "is not allowed in queries (it changes the database, blocks, or writes to the server's streams)") :- !.
why_text(permission_error(call, sandboxed, G), T) :- !,
    format(string(T), "calls ~W, which is not allowed in queries", [G, [max_depth(4), quoted(true)]]).
why_text(instantiation_error, "calls a goal that is not known until run time (meta-calls must be visible)") :- !.
why_text(existence_error(procedure, PI), T) :- !,
    format(string(T), "calls ~q, which does not exist", [PI]).
why_text(E, T) :-
    format(string(T), "~q", [E]).

:- multifile prolog:message//1.
prolog:message(error(kb_error(ambiguous_name(Name, Cands)), _)) -->
    [ 'name ~q is ambiguous: candidates ~q'-[Name, Cands] ].
