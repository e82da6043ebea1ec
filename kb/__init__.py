"""episodic-kb: an episodic memory for household robots.

The package imports nothing itself, so that ``import kb.pose`` (the robot side's only
import of the memory) does not load rdflib: import the modules by name.

* :mod:`kb.memory` — the memory: episodes' graphs and poses under the data dir;
* :mod:`kb.model` — the episode model shared by readers, stores and the Prolog mirror;
* :mod:`kb.readers` — readers of RobCoG/USemLog logs per generation;
* :mod:`kb.posestore` — where pose samples live (embedded files or MongoDB);
* :mod:`kb.pose` — the pose convention and its converters;
* :mod:`kb.inspect` — views of a stored episode for people and tools;
* :mod:`kb.settings` — the one settings object;
* :mod:`kb.errors` — :class:`kb.errors.KBError` and its subclasses.
"""
from __future__ import annotations

__all__: list[str] = []
