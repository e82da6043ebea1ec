/** <test> Tests of fact_compile.pl: the .qlf holds exactly the source's facts
*/

%   As kb.pl declares the predicates of kb_facts.
:- multifile fc_t:triple/3, fc_t:event/4, fc_t:map_object/4, fc_u:triple/3, fc_u:episode/2.

:- begin_tests(fact_compile).
:- use_module(fact_compile).

%   A fact file as queries/mirror.py writes them: quoted IRIs, strings,
%   numbers (an infinity too), lists, escapes, the trailer comment.
source_text("fc_t:triple('http://x/a#S', 'http://x/a#p', 'http://x/a#O').
fc_t:triple('http://x/a#S', 'http://x/a#label', \"it's a \\\"bowl\\\"\").
fc_t:event('http://x/a#E', 'http://x/a#Ev', 1.5, 1.0Inf).
fc_t:map_object('http://x/a#E', 'http://x/a#M', 'http://x/a#O', [0.1, -2.0, 3.0e-5, 0.0, 0.0, 0.0, 1.0]).
fc_t:triple('http://x/a#S', 'http://x/a#n', 42).
% end of generated facts
").

expected([ triple('http://x/a#S', 'http://x/a#p', 'http://x/a#O'),
           triple('http://x/a#S', 'http://x/a#label', "it's a \"bowl\""),
           triple('http://x/a#S', 'http://x/a#n', 42),
           event('http://x/a#E', 'http://x/a#Ev', 1.5, Inf),
           map_object('http://x/a#E', 'http://x/a#M', 'http://x/a#O', [0.1, -2.0, 3.0e-5, 0.0, 0.0, 0.0, 1.0])
         ]) :-
    Inf is inf.

loaded(Facts) :-
    findall(triple(S, P, O), fc_t:triple(S, P, O), Ts),
    findall(event(E, V, B, U), fc_t:event(E, V, B, U), Es),
    findall(map_object(E, M, O, X), fc_t:map_object(E, M, O, X), Ms),
    append([Ts, Es, Ms], Facts).

compiled(Facts, Dynamic) :-
    tmp_file(fc, Base),
    atom_concat(Base, '.pl', Source),
    atom_concat(Base, '-stub.pl', Stub),
    atom_concat(Base, '-stub.qlf', Qlf),
    source_text(Text),
    setup_call_cleanup(open(Source, write, Out, [encoding(utf8)]), write(Out, Text), close(Out)),
    compile_fact_files([Source-Stub]),
    findall(x, fc_t:triple(_, _, _), Before),
    load_files(Qlf, [silent(true)]),
    loaded(Facts),
    (   predicate_property(fc_t:triple(_, _, _), (dynamic)) -> Dynamic = yes ; Dynamic = no ),
    unload_file(Stub),
    assertion(Before == []),
    delete_file(Source), delete_file(Stub), delete_file(Qlf).

test(same_facts_as_the_source, Facts == Expected) :-
    expected(Expected),
    compiled(Facts, _).

test(static, Dynamic == no) :-
    compiled(_, Dynamic).

test(unloaded_with_the_stub, fail) :-
    compiled(_, _),
    fc_t:triple(_, _, _).

%   Split: the triples in one .qlf, the rest in the other, each in the source's order.
test(split_into_triples_and_the_rest, [Ts, Rest] == [ExpectedTs, ExpectedRest]) :-
    expected(Expected),
    partition([F]>>(F = triple(_, _, _)), Expected, ExpectedTs, ExpectedRest),
    tmp_file(fc, Base),
    atom_concat(Base, '.pl', Source),
    atom_concat(Base, '-a.pl', Stub), atom_concat(Base, '-a.qlf', Qlf),
    atom_concat(Base, '-t.pl', TStub), atom_concat(Base, '-t.qlf', TQlf),
    source_text(Text),
    setup_call_cleanup(open(Source, write, Out, [encoding(utf8)]), write(Out, Text), close(Out)),
    compile_fact_files([Source-Stub-TStub]),
    load_files(TQlf, [silent(true)]),
    loaded(Ts),
    unload_file(TStub),
    load_files(Qlf, [silent(true)]),
    loaded(Rest),
    unload_file(Stub),
    maplist(delete_file, [Source, Stub, Qlf, TStub, TQlf]).

test(missing_source, error(existence_error(source_sink, '/nonexistent/fc.pl'))) :-
    compile_fact_files(['/nonexistent/fc.pl'-'/tmp/fc-missing-stub.pl']).

:- end_tests(fact_compile).

:- begin_tests(fact_compile_union).
:- use_module(fact_compile).

%   Two sources into one pair: the triple/3 part holds the triples of
%   both sources and nothing else, the other part the rest, each the
%   first source's first, as the sources' own parts loaded one after
%   the other would give them.
test(union_in_order, [Ts, Es0, Es] == [[1, 2, 3], [], [a, b]]) :-
    tmp_file(fcu, Base),
    format(atom(S1), "~w-1.pl", [Base]), format(atom(S2), "~w-2.pl", [Base]),
    format(atom(Stub), "~w-u.pl", [Base]), format(atom(TStub), "~w-u.t.pl", [Base]),
    forall(member(F-Text, [S1-"fc_u:triple(s, p, 1).\nfc_u:episode(a, x).\nfc_u:triple(s, p, 2).\n",
                           S2-"fc_u:episode(b, y).\nfc_u:triple(s, p, 3).\n"]),
           setup_call_cleanup(open(F, write, Out), write(Out, Text), close(Out))),
    compile_fact_union([S1, S2], Stub, TStub),
    file_name_extension(B1, pl, Stub), file_name_extension(B1, qlf, Q1),
    file_name_extension(B2, pl, TStub), file_name_extension(B2, qlf, Q2),
    load_files(Q2, [silent(true)]),             % the triple/3 part alone
    findall(X, fc_u:triple(s, p, X), Ts),
    findall(E, fc_u:episode(E, _), Es0),
    load_files(Q1, [silent(true)]),
    findall(E, fc_u:episode(E, _), Es),
    unload_file(Stub), unload_file(TStub),
    forall(member(F, [S1, S2, Stub, TStub, Q1, Q2]), delete_file(F)).

:- end_tests(fact_compile_union).
