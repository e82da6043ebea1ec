"""PyBullet robot executor and VR demonstrator (talks to the service over HTTP only)."""
__all__: list[str] = []
