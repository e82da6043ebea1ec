/** <module> The object-likely-location join over SWI's semweb/rdf_db (the KnowRob 1.x storage)

Usage: swipl bench/rdfdb_join.pl DIR N
Loads every *.nt file of DIR (one per episode plus the TBox) with rdf_load/2,
then runs a hand-written KnowRob-1.x-style join (rdf_has/3,
rdfs_individual_of/2, timepoint names parsed to numbers) N times and prints
one line: `RESULT load_s=<s> triples=<n> solutions=<n> median_ms=<ms> p90_ms=<ms> inferences=<n>`.
*/
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/rdfs)).
:- use_module(library(semweb/rdf_ntriples)).   % the ntriples parser plugin of rdf_load/2
:- use_module(library(aggregate)).
:- use_module(library(lists)).
:- use_module(library(apply)).

:- rdf_register_prefix(knowrob, 'http://knowrob.org/kb/knowrob.owl#').
:- rdf_register_prefix(log, 'http://knowrob.org/kb/unreal_log.owl#').

%   time point IRI -> seconds, as KnowRob 1.x's time_term/2 did.
tp(TP, T) :-
    rdf_global_id(log:Local, TP),
    atom_concat(timepoint_, S, Local),
    atom_number(S, T).

% Selective order: the few grasps first, then touches of the grasped object.
olj(Ep, Obj, Ev, GS, TEv, Surf) :-
    rdfs_individual_of(Ev, knowrob:'GraspingSomething'),
    rdf_has(Ev, knowrob:objectActedOn, Obj),
    rdfs_individual_of(Obj, knowrob:'Bowl'),
    rdf_has(Ep, knowrob:subAction, Ev),
    rdf_has(Ev, knowrob:startTime, GSt), tp(GSt, GS),
    rdf_has(TEv, knowrob:inContact, Obj),
    rdfs_individual_of(TEv, knowrob:'TouchingSituation'),
    rdf_has(Ep, knowrob:subAction, TEv),
    rdf_has(TEv, knowrob:startTime, TSt), tp(TSt, TS),
    TS =< GS,
    rdf_has(TEv, knowrob:endTime, TEt), tp(TEt, TE),
    GS =< TE,
    rdf_has(TEv, knowrob:inContact, Surf),
    Surf \== Obj.

run(Count) :- aggregate_all(count, olj(_, _, _, _, _, _), Count).

main :-
    current_prolog_flag(argv, [Dir, NA|_]),
    atom_number(NA, N),
    directory_files(Dir, Fs0), include([F]>>file_name_extension(_, nt, F), Fs0, Fs1), msort(Fs1, Fs),
    get_time(L0),
    forall(member(F, Fs), ( directory_file_path(Dir, F, P), rdf_load(P, [format(ntriples), graph(F), silent(true)]) )),
    get_time(L1),
    LoadS is L1 - L0,
    rdf_statistics(triples(NTr)),
    run(Count),                                   % warm-up (builds indexes)
    statistics(inferences, I0), run(_), statistics(inferences, I1), Inf is I1 - I0,
    findall(Ms, ( between(1, N, _), get_time(T0), run(_), get_time(T1), Ms is (T1-T0)*1000 ), Ts),
    msort(Ts, S), length(S, Len),
    M is (Len - 1) // 2, nth0(M, S, Med),
    P9 is min(Len - 1, floor(0.9 * Len)), nth0(P9, S, P90),
    format("RESULT load_s=~4f triples=~d solutions=~d median_ms=~3f p90_ms=~3f inferences=~d~n",
           [LoadS, NTr, Count, Med, P90, Inf]).

:- initialization(main, main).
