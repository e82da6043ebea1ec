"""episodic-kb: an episodic memory for household robots."""
