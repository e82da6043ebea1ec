"""KnowRob TBox, namespace constants and the alias rule for episodic-kb.

See ``README.md`` in this folder for the alias rule and how to add a class. The package
re-exports the public names of its three modules.
"""

from __future__ import annotations

from ontology import aliases, namespaces, tbox
from ontology.aliases import *  # noqa: F403 - the package's names are its modules' __all__
from ontology.namespaces import *  # noqa: F403
from ontology.tbox import *  # noqa: F403

__all__ = sorted([*aliases.__all__, *namespaces.__all__, *tbox.__all__])
