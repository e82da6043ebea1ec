"""The service edge: the ``kb`` CLI and REPL (the HTTP service comes with issue 3)."""
__all__: list[str] = []
