"""Prolog predicates over the memory, the one pyswip engine, and the fact mirror."""
__all__ = ["Engine", "Mirror"]


def __getattr__(name: str):  # lazy: importing queries must not start Prolog
    if name == "Engine":
        from queries.engine import Engine
        return Engine
    if name == "Mirror":
        from queries.mirror import Mirror
        return Mirror
    raise AttributeError(name)
