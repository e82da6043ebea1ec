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

:- end_tests(answer_json).
