"""Readers of RobCoG/USemLog episode logs (event data, semantic maps, raw poses) and KnowRob-2 NEEMs."""
from __future__ import annotations

from kb.readers.discover import EpisodeSource, discover, read_episode
from kb.readers.neem import is_neem_dir, read_neem
from kb.readers.eventdata import EventLog, read_event_log, time_from_timepoint
from kb.readers.rawdata import detect_raw_format, read_raw_log
from kb.readers.semantic_map import SemanticMap, read_semantic_map

__all__ = [
    "EpisodeSource", "discover", "read_episode", "EventLog", "read_event_log", "time_from_timepoint",
    "detect_raw_format", "read_raw_log", "SemanticMap", "read_semantic_map", "is_neem_dir", "read_neem",
]
