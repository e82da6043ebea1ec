"""The predictive motion model: an LSTM that predicts the next posture from the posture and the box.

A frame is 147 values: the 20 parts' poses then the box's pose (``[x, y, z, qx, qy, qz, qw]``
each, metres, map; :data:`learners.motion.dataset.BONES`), positions taken relative to the
robot's pelvis. With ``inputs="relative"`` (the default) the network sees per step

* the left arm's nine parts (shoulder to fingers) relative to the box, in decimetres, and no
  absolute position at all: reaching is the same motion relative to the box wherever the box
  is, so what is learnt at five positions carries over to the positions between them;
* every part's and the box's orientation, standardised by the training frames' mean and
  standard deviation (:class:`Normaliser`);
* the approach (one-hot: above, above-right, above-left);
* a clock: the seconds since the motion started over ``clock`` (the phase: when to descend,
  close the hand and lift is decided by time as well as by where the hand is).

With ``inputs="absolute"`` it sees the whole standardised frame (the literature's input), the
box relative to the left hand's parts, the approach and the clock. Either way it predicts the
change to the next frame (divided by the changes' root mean square). Generation runs closed
loop: the prediction, added to the frame, is the next input.

Training is teacher-forced on the model's own kind of errors (DART-style): the left hand
(wrist and fingers) is moved off the demonstrated path by a drift (an AR(1) process per
sequence, decay 0.8 a step, ``drift`` m standard deviation) and the target is the change that
brings it back to the demonstration's next frame, so in closed loop the hand is pulled back
onto the path instead of carrying its error into the last drop and the grasp; every input
also gets Gaussian noise (``noise`` standard deviations, target unchanged). The loss weighs the
values the executor plays (the left wrist's pose, the thumb's and index finger's
orientations) ``focus`` times the rest. Every sequence is padded to one length by repeating
its last frame (the operator holds the box); the seed is fixed. The LSTM is equinox's
``nn.LSTMCell``; optax's Adam fits it. Parameters are stored as plain lists of numbers (no pickle).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from learners.errors import MissingDependency
from learners.motion.dataset import BONES, FRAME_HZ, Demonstration

__all__ = ["APPROACHES", "MotionModel", "Normaliser", "TrainConfig", "generate_closed_loop"]

APPROACHES: tuple[str, ...] = ("above", "above-right", "above-left")
_N = len(BONES) * 7 + 7
_POS = np.array([k * 7 + i for k in range(len(BONES) + 1) for i in range(3)])
_RELATIVE = tuple(BONES.index(b) for b in ("wrist_l", "elbow_l", "thumb_l", "index_l", "middle_l", "ring_l", "pinky_l"))
_LEFT_ARM = tuple(BONES.index(b) for b in ("shoulder_l", "upperarm_l", "elbow_l", "wrist_l", "thumb_l", "index_l",
                                           "middle_l", "ring_l", "pinky_l"))
_QUAT = np.array([k * 7 + i for k in range(len(BONES) + 1) for i in range(3, 7)])
_BOX = len(BONES) * 7
_WRIST = BONES.index("wrist_l") * 7
_HAND = tuple(BONES.index(b) for b in ("wrist_l", "thumb_l", "index_l", "middle_l", "ring_l", "pinky_l"))
_TRIGGER = tuple(BONES.index(b) for b in ("thumb_l", "index_l"))
#: Per-step decay of the training drift (an AR(1) process of the left arm's offset).
_DRIFT_DECAY = 0.8


def _n_inputs(inputs: str, clock: float) -> int:
    extra = len(APPROACHES) + (1 if clock > 0 else 0)
    if inputs == "relative":
        return 3 * len(_LEFT_ARM) + len(_QUAT) + extra
    if inputs == "absolute":
        return _N + 3 * len(_RELATIVE) + extra
    raise ValueError(f"expected inputs 'relative' or 'absolute', got {inputs!r}")


def _weights(focus: float) -> np.ndarray:
    """The loss weight of each of the 147 values: ``focus`` for what the executor plays (the left
    wrist's pose, the left thumb's and index finger's orientations), 1 for the rest."""
    w = np.ones(_N)
    w[_WRIST:_WRIST + 7] = focus
    for k in _TRIGGER:
        w[k * 7 + 3:k * 7 + 7] = focus
    return w


def _drift_matrix(n: int) -> np.ndarray:
    """(n, n) lower-triangular: row t sums the shocks 0..t decayed by :data:`_DRIFT_DECAY` per step."""
    i = np.arange(n)
    return np.tril(_DRIFT_DECAY ** np.maximum(i[:, None] - i[None, :], 0).astype(float))


def _jax() -> Any:
    try:
        import equinox as eqx
        import jax
        import jax.numpy as jnp
        import optax  # type: ignore[import-untyped]
    except ImportError as e:  # pragma: no cover - the venv has them
        raise MissingDependency("jax[cpu], equinox and optax", "the predictive motion model") from e
    return jax, jnp, eqx, optax


@dataclass(frozen=True)
class TrainConfig:
    """Training settings: hidden units, Adam steps and learning rate, input noise (standardised units), seed,
    the stride over the demonstrations' frames (2: the model steps at 10 Hz), and what the network
    sees: ``"relative"`` (the left arm's positions relative to the box, every orientation, the
    approach) or ``"absolute"`` (the whole standardised frame as the literature's model, plus the
    box relative to the left hand and the approach); ``drift`` the standard deviation (m) of the
    left hand's training drift that the model learns to return from (0: none), ``clock`` the
    seconds the clock input is divided by (0: no clock input), ``focus`` the loss weight of the
    values the executor plays."""

    hidden: int = 64
    steps: int = 600
    learning_rate: float = 3e-3
    noise: float = 0.05
    seed: int = 0
    stride: int = 2
    inputs: str = "relative"
    drift: float = 0.01
    clock: float = 5.0
    focus: float = 4.0


@dataclass
class Normaliser:
    """Standardisation of frames (mean, standard deviation) and of frame changes (their root mean
    square, so that a constant change is 1); ``origin`` (3,) is the pelvis, map. Floors: 1 mm for
    a frame value's deviation, 0.1 mm for a change's."""

    origin: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    delta_std: np.ndarray

    @classmethod
    def fit(cls, frames: Sequence[np.ndarray], origin: np.ndarray) -> Normaliser:
        local = np.concatenate([_local(f, origin) for f in frames])
        deltas = np.concatenate([np.diff(_local(f, origin), axis=0) for f in frames])
        return cls(origin, local.mean(0), np.maximum(local.std(0), 1e-3), np.maximum(np.sqrt((deltas**2).mean(0)), 1e-4))

    def to_dict(self) -> dict[str, list[float]]:
        return {k: np.asarray(getattr(self, k)).tolist() for k in ("origin", "mean", "std", "delta_std")}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Normaliser:
        return cls(*(np.asarray(d[k], dtype=float) for k in ("origin", "mean", "std", "delta_std")))


def _local(frames: np.ndarray, origin: np.ndarray) -> np.ndarray:
    out = np.array(frames, dtype=float)
    out[:, _POS] -= np.tile(origin, len(_POS) // 3)
    return out


def _features(jnp: Any, local: Any, norm: dict[str, Any], approach: Any, inputs: str, progress: Any) -> Any:
    """The network's input for frames ``local`` (..., 147) in the pelvis frame; ``progress`` (..., 1)
    the time since the start over the clock, or None."""
    box = local[..., _BOX:_BOX + 3]
    tail = [approach] if progress is None else [approach, progress]
    if inputs == "relative":
        rel = [(local[..., k * 7:k * 7 + 3] - box) * 10.0 for k in _LEFT_ARM]
        quats = (local[..., _QUAT] - norm["mean"][_QUAT]) / norm["std"][_QUAT]
        return jnp.concatenate([*rel, quats, *tail], axis=-1)
    rel = [(box - local[..., k * 7:k * 7 + 3]) * 10.0 for k in _RELATIVE]
    return jnp.concatenate([(local - norm["mean"]) / norm["std"], *rel, *tail], axis=-1)


@dataclass
class MotionModel:
    """A trained predictive motion model (see the module's docstring)."""

    params: Any
    norm: Normaliser
    length: int
    start: dict[str, list[float]]
    config: TrainConfig = field(default_factory=TrainConfig)
    episodes: tuple[str, ...] = ()
    losses: list[float] = field(default_factory=list)

    # --- training --------------------------------------------------------------------------

    @classmethod
    def fit(cls, demos: Sequence[Demonstration], config: TrainConfig = TrainConfig(),
            origin: Sequence[float] = (0.0, 0.0, 0.0)) -> MotionModel:
        """Train on ``demos``; the start posture per approach is the mean of their first frames."""
        jax, jnp, eqx, optax = _jax()
        if not demos:
            raise ValueError("expected at least one demonstration to train on, got none")
        frames = [d.frames[::config.stride] for d in demos]
        norm = Normaliser.fit(frames, np.asarray(origin, dtype=float))
        length = max(len(f) for f in frames)
        local = np.stack([_pad(_local(f, norm.origin), length) for f in frames])
        onehot = np.stack([_onehot(d.approach) for d in demos])
        start = {a: np.mean([f[0] for f, d in zip(frames, demos) if d.approach == a], axis=0).tolist()
                 for a in APPROACHES if any(d.approach == a for d in demos)}
        key = jax.random.PRNGKey(config.seed)
        k_cell, k_head, k_noise = jax.random.split(key, 3)
        params = _skeleton(eqx, config, k_cell, k_head)
        nd = {k: jnp.asarray(v) for k, v in norm.to_dict().items()}
        x = jnp.asarray(local)
        n_seq, n_in = x.shape[0], x.shape[1] - 1
        a = jnp.asarray(onehot)
        prog = _progress(jnp, jnp.arange(n_in), config)
        weights = jnp.asarray(_weights(config.focus))
        drift = jnp.asarray(_drift_matrix(n_in) * config.drift * np.sqrt(1 - _DRIFT_DECAY**2))
        arm = np.array([k * 7 + i for k in _HAND for i in range(3)])
        opt = optax.adam(optax.cosine_decay_schedule(config.learning_rate, config.steps, 0.05))

        def loss_fn(p: Any, white: Any, offset: Any) -> Any:
            moved = x[:, :-1].at[:, :, arm].add(offset)
            pred = jax.vmap(lambda seq, ap: _run(jax, jnp, p, _features(
                jnp, seq, nd, ap[None].repeat(len(seq), 0), config.inputs, prog), config.hidden))(moved + white, a)
            target = (x[:, 1:] - moved) / nd["delta_std"]  # the arm back to the demonstration from where it drifted
            return jnp.sum(jnp.mean((pred - target) ** 2, axis=(0, 1)) * weights) / jnp.sum(weights)

        @eqx.filter_jit  # type: ignore[untyped-decorator]
        def step(p: Any, state: Any, k: Any) -> Any:
            k_white, k_drift = jax.random.split(k)
            white = config.noise * jax.random.normal(k_white, x[:, :-1].shape) * nd["std"]
            offset = jnp.einsum("ts,bsd->btd", drift, jax.random.normal(k_drift, (n_seq, n_in, 3)))
            loss, grads = eqx.filter_value_and_grad(loss_fn)(p, white, jnp.tile(offset, (1, 1, len(_HAND))))
            updates, state = opt.update(grads, state, p)
            return eqx.apply_updates(p, updates), state, loss

        state = opt.init(eqx.filter(params, eqx.is_array))
        losses = []
        for i in range(config.steps):
            params, state, loss = step(params, state, jax.random.fold_in(k_noise, i))
            if i % 50 == 0 or i == config.steps - 1:
                losses.append(float(loss))
        return cls(params, norm, length, start, config, tuple(sorted(d.tag for d in demos)), losses)

    # --- generation ------------------------------------------------------------------------

    def generate(self, box_pose: Sequence[float], approach: str, start: Sequence[float] | None = None,
                 steps: int | None = None, time: float = 0.0) -> np.ndarray:
        """Frames (steps + 1, 147) from the start posture (default: the training mean for ``approach``)
        with the box at ``box_pose``, closed loop; ``time`` (s) is how far into the motion ``start`` is
        (the clock input starts there)."""
        return generate_closed_loop([self], box_pose, approach, start, steps, time)

    # --- storage ---------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The model as plain numbers and names."""
        jax, _, eqx, _ = _jax()
        leaves = jax.tree_util.tree_leaves(eqx.filter(self.params, eqx.is_array))
        return {"config": self.config.__dict__, "normaliser": self.norm.to_dict(), "length": self.length,
                "start": self.start, "losses": self.losses,
                "leaves": [{"shape": list(l.shape), "values": np.asarray(l).ravel().tolist()} for l in leaves]}

    @classmethod
    def from_dict(cls, d: dict[str, Any], episodes: Sequence[str] = ()) -> MotionModel:
        """A model from :meth:`to_dict`'s output; answers exactly as the saved one."""
        jax, jnp, eqx, _ = _jax()
        config = TrainConfig(**{"drift": 0.0, "clock": 0.0, "focus": 1.0, **d["config"]})
        k = jax.random.PRNGKey(0)
        skeleton = _skeleton(eqx, config, k, k)
        arrays, treedef = jax.tree_util.tree_flatten(eqx.filter(skeleton, eqx.is_array))
        if len(arrays) != len(d["leaves"]):
            raise ValueError(f"expected {len(arrays)} parameter arrays, got {len(d['leaves'])}")
        leaves = [jnp.asarray(np.asarray(l["values"], dtype=np.float32).reshape(l["shape"])) for l in d["leaves"]]
        params = eqx.combine(jax.tree_util.tree_unflatten(treedef, leaves), skeleton)
        return cls(params, Normaliser.from_dict(d["normaliser"]), int(d["length"]), dict(d["start"]), config,
                   tuple(episodes), list(d.get("losses", [])))


def generate_closed_loop(models: Sequence[MotionModel], box_pose: Sequence[float], approach: str,
                         start: Sequence[float] | None = None, steps: int | None = None,
                         time: float = 0.0) -> np.ndarray:
    """:meth:`MotionModel.generate` with every model of ``models`` stepped side by side: at each step
    each one's LSTM sees the same frame and the next frame is the frame plus the mean of their
    predicted changes. The models share the first one's normaliser, start postures, length and
    configuration (all but the seed); one model is its own generation."""
    jax, jnp, eqx, _ = _jax()
    first_model = models[0]
    if approach not in first_model.start:
        raise ValueError(f"expected an approach of {sorted(first_model.start)}, got {approach!r}")
    first = np.array(first_model.start[approach] if start is None else start, dtype=float)
    first[_BOX:] = np.asarray(box_pose, dtype=float)
    n = first_model.length - 1 if steps is None else int(steps)
    norm = first_model.norm
    out = _generate_jit()(tuple(m.params for m in models), {k: jnp.asarray(v) for k, v in norm.to_dict().items()},
                          jnp.asarray(_local(first[None], norm.origin)[0]), jnp.asarray(_onehot(approach)),
                          jnp.asarray(float(time) * FRAME_HZ / first_model.config.stride), n, first_model.config)
    frames = np.asarray(out, dtype=float)
    frames[:, _POS] += np.tile(norm.origin, len(_POS) // 3)
    return np.vstack([np.asarray(first)[None], frames])


def _onehot(approach: str) -> np.ndarray:
    v = np.zeros(len(APPROACHES))
    v[APPROACHES.index(approach)] = 1.0
    return v


def _pad(frames: np.ndarray, length: int) -> np.ndarray:
    return np.vstack([frames, np.repeat(frames[-1:], length - len(frames), 0)])


def _run(jax: Any, jnp: Any, p: Any, feats: Any, hidden: int) -> Any:
    """The normalised changes predicted at every step of one sequence of features (T, n_in)."""
    def body(carry: Any, f: Any) -> Any:
        h, c = p["cell"](f, carry)
        return (h, c), p["head"](h)
    zero = (jnp.zeros(hidden), jnp.zeros(hidden))
    return jax.lax.scan(body, zero, feats)[1]


def _skeleton(eqx: Any, config: TrainConfig, k_cell: Any, k_head: Any) -> dict[str, Any]:
    return {"cell": eqx.nn.LSTMCell(_n_inputs(config.inputs, config.clock), config.hidden, key=k_cell),
            "head": eqx.nn.Linear(config.hidden, _N, key=k_head)}


def _progress(jnp: Any, step: Any, config: TrainConfig) -> Any:
    """The clock input at frame index ``step`` (..., 1): seconds since the start over ``config.clock``."""
    if config.clock <= 0:
        return None
    return (jnp.asarray(step, dtype=float) * (config.stride / FRAME_HZ) / config.clock)[..., None]


_GENERATE: Any = None


def _generate_jit() -> Any:
    """:func:`_generate` compiled once per (steps, config) (equinox's filter_jit: the int and the frozen
    config are static)."""
    global _GENERATE
    if _GENERATE is None:
        jax, jnp, eqx, _ = _jax()
        _GENERATE = eqx.filter_jit(lambda p, nd, first, approach, step0, n, config: _generate(
            jax, jnp, p, nd, first, approach, step0, n, config))
    return _GENERATE


def _generate(jax: Any, jnp: Any, ps: Any, nd: Any, first: Any, approach: Any, step0: Any, n: int,
              config: TrainConfig) -> Any:
    """The closed loop of the networks ``ps`` (a tuple of parameters): the mean of their changes per step."""
    def body(carry: Any, i: Any) -> Any:
        states, frame = carry
        feats = _features(jnp, frame, nd, approach, config.inputs, _progress(jnp, i, config))
        states = tuple(p["cell"](feats, hc) for p, hc in zip(ps, states))
        change = sum(p["head"](h) for p, (h, _) in zip(ps, states)) / len(ps)
        nxt = frame + change * nd["delta_std"]
        return (states, nxt), nxt
    zero = tuple((jnp.zeros(config.hidden), jnp.zeros(config.hidden)) for _ in ps)
    return jax.lax.scan(body, (zero, first), step0 + jnp.arange(n))[1]
