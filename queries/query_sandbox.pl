:- module(query_sandbox,
          [ kb_safe_goal/1              % +Goal
          ]).
/** <module> The sandbox of user queries

A query sent by a user runs in module `kb_query`, which imports the
memory's, the motion parameters' and the designators' exported
predicates and defines nothing. Before it runs, kb_safe_goal/1 proves it
safe: library(sandbox)'s safe_goal/1 plus a list of denied predicates
(database changes, blocking calls, output to the server's streams, code
loading, the service's global variables and tables) and modules (only the memory's and the plain libraries' may be
named).
*/

:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(library(sandbox)).
:- use_module(params, []).
:- use_module(designators, []).
:- use_module(robcog, []).
:- use_module(allen, []).
:- use_module(clouds, []).
:- use_module(motions, []).


%   User queries run in module kb_query: it imports the memory predicates
%   and defines nothing, so there is no dynamic predicate a query could
%   assert to or retract from. A name exported by two query modules comes
%   from the first: robcog's actor_pose/4 and bone_pose/5 stay behind kb's
%   and are called qualified (robcog:actor_pose/4).
setup_query_module :-
    set_module(kb_query:base(system)),
    forall(( query_module(M),
             module_property(M, exports(PIs)),
             member(Name/Arity, PIs),
             functor(H, Name, Arity),
             \+ predicate_property(kb_query:H, imported_from(_)) ),
           kb_query:import(M:H)).

%   The modules whose exports user queries may call, first wins. Queries
%   load no code (use_module is denied below): the knowrob_robcog API and
%   the Allen relations are imported here instead.
query_module(kb).
query_module(kb_params).
query_module(kb_designators).
query_module(robcog).
query_module(allen).
query_module(kb_clouds).
query_module(motions).
:- initialization(setup_query_module, now).

%!  kb_safe_goal(+Goal) is det.
%
%   Succeed if Goal may run on behalf of an untrusted user: it passes
%   library(sandbox)'s safe_goal/1 in module kb_query and calls none of
%   the predicates denied below (database changes, blocking calls,
%   output to the server's streams, global variables, table management).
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
denied(call_cleanup(_, C)) :- C \== true, !.
denied(call_cleanup(_, _, C)) :- C \== true, !.
denied(setup_call_cleanup(_, _, C)) :- C \== true, !.
denied(setup_call_catcher_cleanup(_, _, _, C)) :- C \== true, !.

%   Module-qualified goals may name only these modules: the memory's
%   predicates and facts and the plain libraries. Other modules hold the
%   service's state (kb_run keeps every client's open queries, this
%   module the proofs it remembers).
public_module(kb).
public_module(kb_facts).
public_module(kb_params).
public_module(kb_designators).
public_module(robcog).
public_module(allen).
public_module(motions).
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

%   A cleanup handler runs with signals held off: `call_cleanup((repeat,
%   fail), (repeat, fail))` would run past every limit and the abort that
%   stops a query's thread. Queries may only name `true` as the cleanup.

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
%   Global variables hold the service's state (the runner's alarm and page
%   flags, the JSON writer's row keys): queries read none of them.
denied_pi(nb_getval, 2). denied_pi(b_getval, 2). denied_pi(nb_current, 2).
%   The tables are the motion-parameter caches every client shares: queries
%   neither wipe nor inspect them.
denied_pi(abolish_all_tables, 0). denied_pi(abolish_private_tables, 0).
denied_pi(abolish_shared_tables, 0). denied_pi(abolish_monotonic_tables, 0).
denied_pi(abolish_nonincremental_tables, 0). denied_pi(abolish_nonincremental_tables, 1).
denied_pi(abolish_table_subgoals, 1). denied_pi(abolish_module_tables, 1).
denied_pi(table, 1). denied_pi(untable, 1). denied_pi(current_table, 2).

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
%   The knowrob_robcog API and the Allen relations only read facts and
%   poses; the cloud predicates (clouds.pl) only read the stored clouds
%   and ask the shape-grasp learner, which reads the memory.
%   kb_params re-exports predicates of the modules in params/: the
%   sandbox looks them up in the module that defines them.
term_expansion(safe_parameter_predicates, Clauses) :-
    findall(sandbox:safe_primitive(D:H),
            ( member(M, [kb_params, kb_designators, robcog, allen, kb_clouds, motions]),
              module_property(M, exports(PIs)),
              member(N/A, PIs), functor(H, N, A),
              (   predicate_property(M:H, imported_from(D0)) -> D = D0 ; D = M ) ),
            Clauses).
safe_parameter_predicates.
