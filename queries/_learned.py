"""The bridge from Prolog to the learned models: the foreign predicate ``kb_learned_call/2``.

``user:kb_learned_call(+Request, -Answer)`` passes a JSON text (the question, built by
``kb_params`` for the ``learned`` and ``auto`` sources) to a Python handler and unifies
Answer with the JSON text of its candidates. It fails when no handler is set or the handler
answers None (no model); a handler error comes back as ``{"error": message}``. The handler
is the owning engine's :attr:`queries.engine.Engine.learned` (the server sets it to a
:class:`learners.answer.LearnedAnswers`; ``queries`` itself never imports ``learners``).
"""
from __future__ import annotations

import ctypes
import json
from typing import Any, Callable, Optional

__all__ = ["LearnedForeign"]

_term_t = ctypes.c_size_t
_CVT_ATOM, _CVT_STRING, _BUF_STACK, _REP_UTF8, _PL_STRING = 0x1, 0x2, 0x10000, 0x100000, 6


class LearnedForeign:
    """Registers ``user:kb_learned_call/2``; ``handler()`` gives the current handler or None.

    ``name`` registers the same JSON bridge under another name (``kb_cloud_call``,
    ``kb_shape_grasp_call``) for another handler; a handler may answer any JSON value.
    """

    def __init__(self, lib: Any, handler: Callable[[], Optional[Callable[[dict[str, Any]], Any]]],
                 name: str = "kb_learned_call") -> None:
        lib = ctypes.CDLL(lib._name, mode=ctypes.RTLD_GLOBAL)  # own handle: keep pyswip's argtypes
        self.lib, self.handler = lib, handler
        lib.PL_get_chars.argtypes = [_term_t, ctypes.POINTER(ctypes.c_char_p), ctypes.c_uint]
        lib.PL_get_chars.restype = ctypes.c_int
        lib.PL_unify_chars.argtypes = [_term_t, ctypes.c_int, ctypes.c_size_t, ctypes.c_char_p]
        lib.PL_unify_chars.restype = ctypes.c_int
        self._fn = ctypes.CFUNCTYPE(ctypes.c_size_t, _term_t, _term_t)(self._call)
        lib.PL_register_foreign_in_module.restype = ctypes.c_int
        ok = lib.PL_register_foreign_in_module(b"user", name.encode(), ctypes.c_int(2),
                                               ctypes.cast(self._fn, ctypes.c_void_p), ctypes.c_int(0))
        if not ok:
            raise RuntimeError(f"expected to register foreign predicate {name}/2, SWI-Prolog refused")

    def _call(self, request_t: int, answer_t: int) -> int:
        try:
            handler = self.handler()
            if handler is None:
                return 0
            text = ctypes.c_char_p()
            flags = _CVT_ATOM | _CVT_STRING | _BUF_STACK | _REP_UTF8
            if not self.lib.PL_get_chars(request_t, ctypes.byref(text), flags) or text.value is None:
                return 0
            answer: Any
            try:
                answer = handler(json.loads(text.value.decode("utf-8")))
            except Exception as e:  # reported to Prolog, which raises it
                answer = {"error": f"{type(e).__name__}: {e}"}
            if answer is None:
                return 0
            data = json.dumps(answer).encode("utf-8")
            return int(self.lib.PL_unify_chars(answer_t, _PL_STRING | _REP_UTF8, len(data), data))
        except Exception:  # nothing may cross into C
            return 0
