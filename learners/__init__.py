"""Models that specialise the robot's answers from experience."""
__all__: list[str] = []
