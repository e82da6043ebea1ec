"""The humanoid upper body at a desk: body and world, the teleoperating operator, episodes, execution."""
__all__: list[str] = ["body", "operator", "episode", "demos", "execute"]
