/** <test> Tests of allen.pl over tests/data/facts/events.pl

The quantitative part of KnowRob 2's interval tests (knowrob/knowrob,
src/reasoner/esg/interval.plt over owl/test/events.owl), re-expressed
with the same truth table over a fixture that re-creates the intervals of
its events Long and Short1..Short4; then numeric intervals, the `during`
operator and enumeration.
*/

:- prolog_load_context(directory, Dir),
   atomic_list_concat([Dir, '/../tests/data/facts/events.pl'], Facts),
   load_files(user:Facts, [silent(true)]).

:- begin_tests(allen_knowrob).
:- use_module(allen).

test(d_short1_long) :- during('Short1', 'Long').
test(d_short2_long) :- during('Short2', 'Long').
test(d_short3_long) :- during('Short3', 'Long').
test(d_short4_long, fail) :- during('Short4', 'Long').

test(s_short1_long) :- starts('Short1', 'Long').
test(si_long_short1) :- started_by('Long', 'Short1').
test(s_short2_long, fail) :- starts('Short2', 'Long').

test(f_short3_long) :- finishes('Short3', 'Long').
test(fi_long_short3) :- finished_by('Long', 'Short3').
test(f_short2_long, fail) :- finishes('Short2', 'Long').

test(m_short1_short2) :- meets('Short1', 'Short2').
test(mi_short2_short1) :- met_by('Short2', 'Short1').
test(m_short2_short3, fail) :- meets('Short2', 'Short3').

test(o_long_short4) :- overlaps('Long', 'Short4').
test(oi_short4_long) :- overlapped_by('Short4', 'Long').
test(o_short2_long, fail) :- overlaps('Short2', 'Long').

test(before_short2_short3) :- before('Short2', 'Short3').
test(before_short1_short3) :- before('Short1', 'Short3').
test(before_short3_short4, fail) :- before('Short3', 'Short4').
%   Short1 meets Short2: meeting intervals are not before each other.
test(before_short1_short2, fail) :- before('Short1', 'Short2').

test(after_short3_short2) :- after('Short3', 'Short2').
test(after_short3_short1) :- after('Short3', 'Short1').
test(after_short2_short3, fail) :- after('Short2', 'Short3').

:- end_tests(allen_knowrob).

:- begin_tests(allen).
:- use_module(allen).

t(L, I) :- atom_concat('http://knowrob.org/kb/test_events.owl#', L, I).

test(equals_self) :- equals('Long', 'Long').
test(equals_list) :- equals('Short2', [1377777002, 1377777004]).
test(equals_other, fail) :- equals('Long', 'Short1').
test(contains) :- contains('Long', 'Short2').
test(contains_converse, fail) :- contains('Short2', 'Long').
test(full_iri) :- t('Short1', I), meets(I, 'Short2').
test(numbers_before) :- before([0, 1], [2, 3]).
test(numbers_meets) :- meets([0, 1], [1, 3]).
test(numbers_overlaps) :- overlaps([0, 2], [1, 3]).
test(open_end) :- during([5, 9], [0, inf]).
test(during_operator) :- 'Short2' during [1377777000, 1377777005].
test(during_operator_ends_included) :- 'Short2' during [1377777002, 1377777004].
test(during_operator_outside, fail) :- 'Short4' during [1377777000, 1377777010].
test(enumerate_during, set(E == ['Long', 'Short1', 'Short2', 'Short3'])) :-
    during(I, 'Long'), t(E, I).
test(enumerate_in_list, set(E == ['Short1', 'Short2'])) :-
    I during [1377777001, 1377777005], t(E, I).
test(enumerate_first, set(E == ['Short3', 'Short4'])) :-
    after(I, 'Short2'), t(E, I).
test(unknown_event, fail) :- during(nothing_here, 'Long').
test(bad_interval, error(domain_error(interval, [3, 1]))) :- during([3, 1], 'Long').
test(not_an_interval, error(type_error(interval, 42))) :- during(42, 'Long').

:- end_tests(allen).
