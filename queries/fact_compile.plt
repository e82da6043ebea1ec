/** <test> Tests of fact_compile.pl: the .qlf holds exactly the source's facts
*/

%   As kb.pl declares the predicates of kb_facts.
:- multifile fc_t:triple/3, fc_t:event/4, fc_t:map_object/4.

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
