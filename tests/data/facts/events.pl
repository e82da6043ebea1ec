%!  events.pl -- HAND-MADE fact fixture for queries/allen.plt
%
%   Re-creates the intervals of KnowRob 2's interval test fixture
%   (knowrob/knowrob, owl/test/events.owl: the events Long and Short1..4,
%   each with a dul:TimeInterval whose soma:hasIntervalBegin/End are unix
%   seconds), as kb_facts the way queries/mirror.py writes them:
%
%   Long    1377777001 .. 1377777010
%   Short1  1377777001 .. 1377777002
%   Short2  1377777002 .. 1377777004
%   Short3  1377777008 .. 1377777010
%   Short4  1377777009 .. 1377777011
%
%   The events belong to one episode, tag `ev`; bare names resolve through
%   name/2 as in a mirrored episode.

kb_facts:episode('http://knowrob.org/kb/test_events.owl#Episode', ev).

kb_facts:event('http://knowrob.org/kb/test_events.owl#Episode', 'http://knowrob.org/kb/test_events.owl#Long', 1377777001.0, 1377777010.0).
kb_facts:event('http://knowrob.org/kb/test_events.owl#Episode', 'http://knowrob.org/kb/test_events.owl#Short1', 1377777001.0, 1377777002.0).
kb_facts:event('http://knowrob.org/kb/test_events.owl#Episode', 'http://knowrob.org/kb/test_events.owl#Short2', 1377777002.0, 1377777004.0).
kb_facts:event('http://knowrob.org/kb/test_events.owl#Episode', 'http://knowrob.org/kb/test_events.owl#Short3', 1377777008.0, 1377777010.0).
kb_facts:event('http://knowrob.org/kb/test_events.owl#Episode', 'http://knowrob.org/kb/test_events.owl#Short4', 1377777009.0, 1377777011.0).

kb_facts:name(ev, 'http://knowrob.org/kb/test_events.owl#Episode').
kb_facts:name(long, 'http://knowrob.org/kb/test_events.owl#Long').
kb_facts:name(short1, 'http://knowrob.org/kb/test_events.owl#Short1').
kb_facts:name(short2, 'http://knowrob.org/kb/test_events.owl#Short2').
kb_facts:name(short3, 'http://knowrob.org/kb/test_events.owl#Short3').
kb_facts:name(short4, 'http://knowrob.org/kb/test_events.owl#Short4').
