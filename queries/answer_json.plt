/** <test> Tests of answer_json.pl: rows, values, truncation markers, errors

Expected texts are written out by hand from the JSON rules in the module
documentation.
*/

:- use_module(library(http/json)).

:- begin_tests(answer_json).
:- use_module(answer_json).

row_text(Bindings, MaxBytes, Text) :-
    nb_setval(kb_row_keys, none),
    with_output_to(string(Text), write_row(Bindings, MaxBytes)).

test(row_of_simple_values, true(T == "{\"X\":1,\"Y\":\"a\",\"Z\":[1.5,2.0]}")) :-
    row_text(['X'=1, 'Y'=a, 'Z'=[1.5, 2.0]], 1000, T).
test(row_of_a_compound, true(T == "{\"T\":{\"functor\":\"f\",\"args\":[1,\"b\"]}}")) :-
    row_text(['T'=f(1, b)], 1000, T).
test(row_of_an_unbound_and_inf, true(T == "{\"V\":null,\"I\":\"inf\"}")) :-
    I is inf,
    row_text(['V'=_, 'I'=I], 1000, T).
test(long_value_is_a_truncation_marker, true(D =@= _{truncated: true, bytes: 22, preview: "\"abcdefghijklmnopqrst\""})) :-
    row_text(['A'="abcdefghijklmnopqrst"], 10, T),
    atom_json_dict(T, Row, [value_string_as(string)]),
    D = Row.'A'.
test(json_value_of_a_nested_list, true(J == [1, "a", [null]])) :-
    kb_json_value([1, a, [_]], J).
test(json_value_of_nan, true(J == "nan")) :-
    X is nan,
    kb_json_value(X, J).
test(error_of_the_time_limit, true(E =@= _{kind: "time_limit", message: "the query exceeded its time limit and was stopped"})) :-
    error_json(time_limit_exceeded, T),
    atom_json_dict(T, D, [value_string_as(string)]),
    E = D.error.
test(error_of_a_sandbox_rejection, true(K == "rejected")) :-
    error_json(error(kb_error(rejected(assertz(x), denied)), _), T),
    atom_json_dict(T, D, [value_string_as(string)]),
    K = D.error.kind.


%   Pages: the C writer (when built) and the Prolog writer give the same rows.
tricky_row(['A'=1, 'B'=2.5, 'C'=x, 'D'="s", 'E'=[1, a], 'F'=f(1, "t"), 'G'=_, 'H'=I, 'J'=[],
            'K'='http://x.org/a#b', 'L'=1.0e-5, 'M'=100000000000000000000000, 'N'="a\"b\\c\nd\u0001",
            'O'=1.0, 'P'=0.1, 'Q'=a-b, 'R'='\u00fcn\u00ef', 'T'=(-0.0), 'U'=1.0e22, 'V'=[[1.5], -3]]) :-
    I is inf.

page_of(Writer, Format, Rows, MaxBytes, Text) :-
    (   Writer == prolog -> nb_setval(kb_prolog_pages, true) ; nb_setval(kb_prolog_pages, false) ),
    Rows = [R0|_], maplist(arg(1), R0, Names),
    call_cleanup(( page_open(Names, MaxBytes, Format, P),
                   forall(member(R, Rows), page_add(P, R, MaxBytes)),
                   page_text(P, true, Text) ),
                 nb_setval(kb_prolog_pages, false)).

split_page(Text, Head, Rows) :-
    sub_string(Text, Before, 1, After, "\n"), !,
    sub_string(Text, 0, Before, _, H), atom_json_dict(H, Head, [value_string_as(string)]),
    sub_string(Text, _, After, 0, R), atom_json_dict(R, Rows, [value_string_as(string)]).

test(pages_of_both_writers_decode_alike, true(C =@= P)) :-
    tricky_row(R),
    page_of(native, json, [R, R], 1000, T1), split_page(T1, _, C),
    page_of(prolog, json, [R, R], 1000, T2), split_page(T2, _, P).
test(page_header, true(H =@= _{more: true, cut: 0, n: 2, iris: I})) :-
    R = ['K'='http://x.org/a#b', 'X'=1, 'Y'=y],
    page_of(native, json, [R, R], 1000, T),
    split_page(T, H, _),
    (   native_pages -> I = ["http://x.org/a#b"] ; I = null ).
test(page_marks_long_values_as_the_prolog_writer_does, true(C-K1 =@= P-K2)) :-
    tricky_row(R),
    page_of(native, json, [R], 12, T1), split_page(T1, H1, C), K1 = H1.cut,
    page_of(prolog, json, [R], 12, T2), split_page(T2, H2, P), K2 = H2.cut.
test(a_row_of_the_prolog_writer_leaves_the_iris_unknown, true(I == null)) :-
    tricky_row(R),                              % its big integer is written in Prolog
    page_of(native, json, [R], 1000, T),
    split_page(T, H, _), I = H.iris.
test(empty_page, true(T == "{\"more\":true,\"cut\":0,\"n\":0,\"iris\":null}\n[]")) :-
    nb_setval(kb_prolog_pages, true),
    call_cleanup(( page_open(['X'], 100, P), page_text(P, true, T) ), nb_setval(kb_prolog_pages, false)).

:- end_tests(answer_json).
