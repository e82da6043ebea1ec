:- module(fact_compile, [compile_fact_files/1, compile_fact_union/3]).
/** <module> Compiling the generated fact files to .qlf without term expansion

queries/mirror.py writes each episode's facts as Prolog text: ground facts
`kb_facts:Name(...)`, one a line. Loading such a file the usual way runs
every clause through expand_term/2 (term and goal expansion, functional
notation on dicts), which cost about two thirds of qcompile/1's time on
these files. A fact needs none of it, so this module compiles a file in
two steps: it reads the file's clauses with read_term/3 first, then
qcompiles a two-line stub whose second term a term_expansion/2 hook of
this module replaces by storing the clauses read, one by one, as the
loader stores a clause it has expanded ('$store_clause'/2). The .qlf then
holds the same clauses as `qcompile(Source)` would have written. Used
only in the separate `swipl` that compiles fact files; the engine loads
the .qlf files.
*/

:- use_module(library(lists)).
:- use_module(library(apply)).

:- dynamic pending/2.

%!  compile_fact_files(+Jobs) is det.
%
%   Jobs is a list of `Source-Stub` or `Source-Stub-TripleStub`: each
%   Source (a generated fact file) is compiled to the .qlf of Stub (a
%   path ending in `.pl`, written here), so that a caller can rename that
%   .qlf into place. With a TripleStub the Source's triple/3 clauses go
%   to TripleStub's .qlf instead and the rest to Stub's: the engine loads
%   the two parts of every episode in two threads at once (fact_load.pl,
%   kb_load_fact_parts/3), each part in the files' order.
compile_fact_files(Jobs) :-
    must_be(list, Jobs),
    forall(member(Job, Jobs), compile_job(Job)).

%!  compile_fact_union(+Sources, +Stub, +TripleStub) is det.
%
%   Compile the clauses of all Sources, in their order, into two .qlf
%   files: the triple/3 clauses to TripleStub's, the rest to Stub's (a
%   snapshot of many episodes, queries/snapshot.py). Each predicate's
%   clauses come in the same order as from loading the Sources' own
%   parts one after the other.
compile_fact_union(Sources, Stub, TripleStub) :-
    must_be(list, Sources),
    maplist(read_source, Sources, Clauses0),
    append(Clauses0, Clauses),
    partition(is_triple, Clauses, Triples, Rest),
    compile_clauses(union(Stub)-rest, Rest, Stub),
    compile_clauses(union(Stub)-triples, Triples, TripleStub).

compile_job(Source-Stub-TripleStub) :-
    !,
    read_source(Source, Clauses),
    partition(is_triple, Clauses, Triples, Rest),
    compile_clauses(Source-rest, Rest, Stub),
    compile_clauses(Source-triples, Triples, TripleStub).
compile_job(Source-Stub) :-
    read_source(Source, Clauses),
    compile_clauses(Source, Clauses, Stub).

is_triple(_:triple(_, _, _)).

read_source(Source, Clauses) :-
    setup_call_cleanup(open(Source, read, In, [encoding(utf8)]),
                       read_clauses(In, Clauses),
                       close(In)).

compile_clauses(Key, Clauses, Stub) :-
    assertz(pending(Key, Clauses)),
    %   The stub's first term starts the .qlf (the loader opens its file
    %   record at a file's first term); the second is replaced by the clauses.
    setup_call_cleanup(open(Stub, write, Out, [encoding(utf8)]),
                       format(Out, ":- true.~n~q.~n", [fact_compile_source(Key)]),
                       close(Out)),
    qcompile(Stub),
    unload_file(Stub),
    retractall(pending(Key, _)).

read_clauses(In, Clauses) :-
    read_term(In, Term, [module(user)]),
    (   Term == end_of_file
    ->  Clauses = []
    ;   Clauses = [Term|Rest],
        read_clauses(In, Rest)
    ).

:- multifile user:term_expansion/2.

user:term_expansion(fact_compile_source(Key), []) :-
    pending(Key, Clauses),
    source_location(File, _),
    forall(member(Clause, Clauses), '$store_clause'(Clause, File)).
