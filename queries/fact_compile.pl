:- module(fact_compile, [compile_fact_files/1]).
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

:- dynamic pending/2.

%!  compile_fact_files(+Pairs) is det.
%
%   Pairs is a list of `Source-Stub`: each Source (a generated fact file)
%   is compiled to the .qlf of Stub (a path ending in `.pl`, written
%   here), so that a caller can rename that .qlf into place.
compile_fact_files(Pairs) :-
    must_be(list, Pairs),
    forall(member(Source-Stub, Pairs), compile_fact_file(Source, Stub)).

compile_fact_file(Source, Stub) :-
    setup_call_cleanup(open(Source, read, In, [encoding(utf8)]),
                       read_clauses(In, Clauses),
                       close(In)),
    assertz(pending(Source, Clauses)),
    %   The stub's first term starts the .qlf (the loader opens its file
    %   record at a file's first term); the second is replaced by the clauses.
    setup_call_cleanup(open(Stub, write, Out, [encoding(utf8)]),
                       format(Out, ":- true.~n~q.~n", [fact_compile_source(Source)]),
                       close(Out)),
    qcompile(Stub),
    unload_file(Stub),
    retractall(pending(Source, _)).

read_clauses(In, Clauses) :-
    read_term(In, Term, [module(user)]),
    (   Term == end_of_file
    ->  Clauses = []
    ;   Clauses = [Term|Rest],
        read_clauses(In, Rest)
    ).

:- multifile user:term_expansion/2.

user:term_expansion(fact_compile_source(Source), []) :-
    pending(Source, Clauses),
    source_location(File, _),
    forall(member(Clause, Clauses), '$store_clause'(Clause, File)).
