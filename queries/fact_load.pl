:- module(kb_fact_load, [kb_load_fact_parts/3, fact_index/2]).
/** <module> Loading the compiled fact files in two threads

queries/mirror.py compiles each episode into two `.qlf` files: its
triple/3 clauses and the rest (fact_compile.pl). The engine loads the two
lists at once, one in a thread of its own, so no predicate gets clauses
from both threads: every predicate's clauses come in the files' order, as
with one thread, in about half the time on two cores.

It then builds the just-in-time indexes that the joins over episodes ask
for first (fact_index/2), which the first such query would otherwise
build (a second at 900 episodes). The index builds are tasks the two
threads share: a thread that has loaded its list takes the longest task
left whose facts are loaded, waits while the only tasks left are on the
other list's facts, and ends when none is left. SWI-Prolog builds two
indexes of one predicate in two threads at once, so the triples' two
indexes (the longest tasks) need not run one after the other.
*/

:- use_module(library(error)).
:- use_module(library(lists)).
:- use_module(library(apply)).

:- dynamic
    part_loaded/2,                      % Run, Part
    index_task/3.                       % Run, Part, Goal

%   Each load is a Run, named by its message queue.

%!  kb_load_fact_parts(+Files, +TripleFiles, +Index) is det.
%
%   Load the compiled fact files Files and TripleFiles (`.qlf`) into
%   kb_facts, TripleFiles in a thread of their own while this thread
%   loads Files, each list in its order. With Index `true` the two
%   threads then build the indexes of fact_index/2 between them. An
%   exception of either thread is raised here, after both have ended.
kb_load_fact_parts(Files, TripleFiles, Index) :-
    must_be(list, Files),
    must_be(list, TripleFiles),
    must_be(boolean, Index),
    setup_call_cleanup(message_queue_create(Run),
                       ( (   Index == true
                         ->  forall(fact_index(Part, Goal), assertz(index_task(Run, Part, Goal)))
                         ;   true
                         ),
                         load_parts(Run, Files, TripleFiles) ),
                       ( retractall(index_task(Run, _, _)),
                         retractall(part_loaded(Run, _)),
                         message_queue_destroy(Run) )).

load_parts(Run, Files, TripleFiles) :-
    thread_create(load_part(Run, triples, TripleFiles), Id, []),
    catch(load_part(Run, rest, Files), E, true),
    thread_join(Id, Status),
    (   nonvar(E)
    ->  throw(E)
    ;   Status == true
    ->  true
    ;   Status = exception(E2)
    ->  throw(E2)
    ;   throw(error(kb_error(fact_loading(TripleFiles, Status)), _))
    ).

%   load_part(+Run, +Part, +Files): load Files in their order, then take
%   index tasks. The part counts as loaded when its loading has ended,
%   raised or not, so that the other thread never waits for it in vain;
%   a load that raised drops the tasks left (the load fails anyway) and
%   raises again. Run is the load's message queue, where each part's end
%   is announced.
load_part(Run, Part, Files) :-
    catch(forall(member(F, Files), load_files(F, [silent(true), if(true)])), E, true),
    with_mutex(kb_fact_load,
               (   assertz(part_loaded(Run, Part)),
                   (   nonvar(E)
                   ->  retractall(index_task(Run, _, _))
                   ;   true
                   ) )),
    thread_send_message(Run, loaded(Part)),
    (   nonvar(E)
    ->  throw(E)
    ;   index_tasks(Run, Part)
    ).

index_tasks(Run, Part) :-
    with_mutex(kb_fact_load, next_task(Run, Next)),
    (   Next = run(Goal)
    ->  ignore(kb_facts:Goal),
        index_tasks(Run, Part)
    ;   Next == wait
    ->  other_part(Part, Other),
        thread_get_message(Run, loaded(Other)),
        index_tasks(Run, Part)
    ;   true
    ).

other_part(triples, rest).
other_part(rest, triples).

%   next_task(+Run, -Next): run(Goal) for the first task whose part is
%   loaded (taken off the list), wait if the tasks left are all on the
%   part still loading (the other thread's), done if none is left.
next_task(Run, Next) :-
    (   index_task(Run, Part, Goal),
        part_loaded(Run, Part)
    ->  retract(index_task(Run, Part, Goal)),
        Next = run(Goal)
    ;   index_task(Run, _, _)
    ->  Next = wait
    ;   Next = done
    ).

%!  fact_index(?Part, ?Goal) is nondet.
%
%   Calling Goal, on an atom that names nothing, makes SWI-Prolog build
%   the just-in-time index of its bound arguments: the indexes the joins
%   over episodes use (jiti_list/1 after one), with the part of the facts
%   each is on, longest to build first (0.8 and 0.5 CPU-s for the two
%   triple/3 indexes at 900 episodes, 0.3 s and less for the rest).
fact_index(triples, triple(kb_no_such_iri, kb_no_such_iri, _)).
fact_index(triples, triple(_, _, kb_no_such_iri)).
fact_index(rest, name(kb_no_such_iri, _)).
fact_index(rest, inst(kb_no_such_iri, _)).
fact_index(rest, event(_, kb_no_such_iri, _, _)).
fact_index(rest, track(_, kb_no_such_iri, _)).
