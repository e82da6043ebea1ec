:- module(answer_json,
          [ write_row/2,                % +Bindings, +MaxBytes
            page_open/3,                % +Names, +MaxBytes, -Page
            page_open/4,                % +Names, +MaxBytes, +Format, -Page
            page_add/3,                 % +Page, +Bindings, +MaxBytes
            page_size/3,                % +Page, -Rows, -Bytes
            page_put/6,                 % +Page, +Bindings, +MaxBytes, +N, +Budget, -Full
            page_text/3,                % +Page, +More, -Text
            page_close/1,               % +Page
            page_keep/3,                % +Page, +More, +Id
            native_pages/0,
            cut_values/1,               % -Count
            kb_json_value/2,            % +Term, -JsonValue
            to_json/2,                  % +Dict, -Json
            error_json/2                % +Error, -Json
          ]).
/** <module> Answers and errors of user queries as JSON text

A page of answers is built with page_open/3, page_add/3 and page_text/3:
by the C writer of answer_native/kb_answer.c when it is built (`make
native`), a few hundred ns an answer, else here in Prolog. The page text is
a header line `{"more": B, "cut": K, "n": Rows, "iris": [IRI, ...] | null}`,
a newline, and the rows as one JSON array, so that a reader takes the
header without parsing the rows and can pass the rows on as they are
(`iris`: the page's distinct IRIs, null when a row was written here).
One solution is one JSON object (write_row/2). A binding longer than the
size limit is written as a truncation marker, and counted (cut_values/1).
Errors become `{"error": {"kind": K, "message": M}}`.
*/

:- use_module(library(http/json)).
:- use_module(library(lists)).
:- use_module(library(apply)).


%   load_native: load the C page writer if it is built; native_pages/0 says whether it is.
load_native :-
    prolog_load_context(directory, Dir),
    atomic_list_concat([Dir, '/answer_native/_build/kb_answer.so'], So),
    (   exists_file(So)
    ->  catch(load_foreign_library(So, install_kb_answer), E,
              print_message(warning, E))
    ;   true
    ).

:- initialization(load_native, now).

%!  native_pages is semidet.
%
%   True if pages are written by the C writer (answer_native/kb_answer.c).
native_pages :-
    current_predicate(answer_json:kb_answer_row/2),
    \+ nb_current(kb_prolog_pages, true).

%!  page_open(+Names, +MaxBytes, -Page) is det.
%!  page_open(+Names, +MaxBytes, +Format, -Page) is det.
%
%   A new page of answers whose bindings are named Names (atoms, in
%   order); a binding's JSON longer than MaxBytes becomes a truncation
%   marker. Format is `json` (the default), `cbor`: the rows as CBOR
%   (answer_native/kb_answer.c), or `marshal`: the rows as the data
%   Python's marshal.loads() reads as the list of solutions
%   (kb_answer_marshal.c), when the C writer is built; without it the
%   rows are JSON whatever the format (a reader tells them apart by their
%   first byte: `[`, CBOR's tag 256 or marshal's flagged list 0xdb). The
%   cut count (cut_values/1) starts again from 0.
page_open(Names, MaxBytes, Page) :-
    page_open(Names, MaxBytes, json, Page).
page_open(Names, MaxBytes, Format, Page) :-
    must_be(oneof([json, cbor, marshal]), Format),
    cut_values(_),
    (   native_pages
    ->  kb_answer_open(Names, MaxBytes, Format, Page)
    ;   Page = prolog_page([], 0, 0)
    ).

%!  page_add(+Page, +Bindings, +MaxBytes) is det.
%
%   Append one answer (a list of Name=Value in the page's order).
page_add(P, Bindings, MaxBytes) :-
    P = prolog_page(Rows, N, Bytes), !,
    with_output_to(string(Row), write_row(Bindings, MaxBytes)),
    string_length(Row, L),
    N1 is N + 1, B1 is Bytes + L + 1,
    nb_setarg(1, P, [Row|Rows]), nb_setarg(2, P, N1), nb_setarg(3, P, B1).
page_add(Page, Bindings, MaxBytes) :-
    (   kb_answer_row(Page, Bindings)
    ->  true
    ;   with_output_to(string(Row), write_row(Bindings, MaxBytes)),
        kb_answer_raw(Page, Row)
    ).

%!  page_put(+Page, +Bindings, +MaxBytes, +N, +Budget, -Full) is det.
%
%   As the page loops ask (run.pl): Full is `true`, and nothing is added,
%   when the page holds N rows, or at least one and more than Budget
%   bytes; else Bindings are added (page_add/3) and Full is `false`.
page_put(P, Bindings, MaxBytes, N, Budget, Full) :-
    P = prolog_page(_, Rows, Bytes), !,
    (   ( Rows >= N ; Rows > 0, Bytes > Budget )
    ->  Full = true
    ;   Full = false,
        page_add(P, Bindings, MaxBytes)
    ).
page_put(P, Bindings, MaxBytes, N, Budget, Full) :-
    kb_answer_put(P, Bindings, N, Budget, R),
    (   R == full
    ->  Full = true
    ;   Full = false,
        (   R == prolog
        ->  with_output_to(string(Row), write_row(Bindings, MaxBytes)),
            kb_answer_raw(P, Row)
        ;   true
        )
    ).

%!  page_size(+Page, -Rows, -Bytes) is det.
page_size(prolog_page(_, N, B), N, B) :- !.
page_size(Page, N, B) :-
    kb_answer_size(Page, N, B).

%!  page_close(+Page) is det.
%
%   Page closed unwritten: a C writer's page frees its memory and
%   unregisters its atoms; a page written here needs nothing.
page_close(prolog_page(_, _, _)) :- !.
page_close(Page) :-
    kb_answer_close(Page).

%!  page_keep(+Page, +More, +Id) is semidet.
%
%   Keep the finished Page (with More and the count of cut values) in C
%   under Id for the host program to take (kb_answer_keep/4,
%   answer_native/kb_answer_keep.c), closing it. Fails, leaving Page as it
%   is, if Page was written here or the writer as built cannot keep pages
%   (a library built before it): such a page is replied as its text.
page_keep(Page, More, Id) :-
    Page \= prolog_page(_, _, _),
    current_predicate(answer_json:kb_answer_keep/4),
    cut_values(Cut),
    kb_answer_keep(Page, More, Cut, Id).

%!  page_text(+Page, +More, -Text) is det.
%
%   The page's text (header line, newline, rows array); closes the page.
page_text(prolog_page(Rows0, N, _), More, Text) :- !,
    cut_values(Cut),
    reverse(Rows0, Rows),
    atomic_list_concat(Rows, ',', Body),
    format(string(Text), '{"more":~w,"cut":~d,"n":~d,"iris":null}\n[~w]', [More, Cut, N, Body]).
page_text(Page, More, Text) :-
    cut_values(Cut),
    kb_answer_text(Page, More, Cut, Text).

%!  write_row(+Bindings, +MaxBytes) is det.
%
%   Write one answer (a list of Name=Value) as a JSON object. The keys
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
    note_cut,
    write(Marker).
write_capped(V, MaxBytes) :-
    (   small_term(V, MaxBytes)
    ->  write_json(V)
    ;   with_output_to(string(S), write_json(V)),
        string_length(S, L),
        (   L > MaxBytes
        ->  Len is min(200, L), sub_string(S, 0, Len, _, Pre),
            to_json(_{truncated: true, bytes: L, preview: Pre}, Marker),
            note_cut,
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

%   note_cut: count one binding replaced by a marker (see cut_values/1).
%   The count is a global variable, which SWI-Prolog keeps per thread: the
%   pages of queries running in threads of their own count apart.
note_cut :-
    (   nb_current(kb_cut_values, N) -> true ; N = 0 ),
    N1 is N + 1,
    nb_setval(kb_cut_values, N1).

%!  cut_values(-Count) is det.
%
%   Count is the number of bindings write_row/2 replaced by a truncation
%   marker in this thread since the last call; the count starts again from 0.
cut_values(Count) :-
    (   nb_current(kb_cut_values, C) -> Count = C ; Count = 0 ),
    nb_setval(kb_cut_values, 0).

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

%!  to_json(+Dict, -Json) is det.
%
%   Json is the one-line JSON text of Dict.
to_json(Dict, Json) :-
    with_output_to(string(Json),
                   json_write_dict(current_output, Dict,
                                   [width(0), null(null), true(true), false(false)])).

%!  error_json(+Error, -Json) is det.
%
%   Json is `{"error": {"kind": Kind, "message": Message}}` for Error
%   (a limit, a syntax or existence error, a sandbox rejection, ...).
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

why_text(denied, T) :- !,
    T = "is not allowed in queries (it changes the database, blocks, writes to the server's streams, \
or reads or clears the service's state: global variables, tables)".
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
prolog:message(error(syntax_error(kb_one_goal(Rest)), _)) -->
    [ 'Syntax error: expected one goal, got more text after its full stop: ~q '-[Rest],
      '(a query is one clause: join goals with "," and leave out the "." between them)' ].
prolog:message(error(syntax_error(kb_no_goal), _)) -->
    [ 'Syntax error: expected a goal, got none' ].
