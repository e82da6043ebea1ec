"""The object class from its RGB views (and its cloud's size): HOG-like features + logistic regression.

Each view (a PNG crop of the object, resized to 64 × 64) gives one feature vector:

* the view downsampled to 8 × 8 pixels, RGB in [0, 1] (192 values: colour and coarse layout);
* a HOG-like descriptor of its grey levels: gradients by central differences, 4 × 4 cells of
  16 × 16 pixels, 9 unsigned orientation bins weighted by gradient magnitude, each cell
  L2-normalised (144 values: shape, insensitive to brightness);
* the size of the object's cloud (:func:`cloud_size`: its extent and standard deviation along
  its three principal axes, metres), which a crop resized to 64 × 64 has lost: without it a
  hammer and a screwdriver look alike. After standardisation these 6 values are multiplied by
  :data:`SIZE_WEIGHT`, so that they weigh against the 336 view values (chosen by the
  leave-one-demonstration-out accuracy over the lab's first 32 demonstrations: 0.81 without the
  size, 0.94 with it).

Features are standardised (training mean and standard deviation) and a multinomial logistic
regression (scikit-learn ``LogisticRegression``, L2, ``C``) is fitted on every view of every
demonstration. A query's views are classified one by one and their probabilities averaged.
The fitted parameters are plain arrays, so prediction needs numpy alone and the model is
stored as JSON (:mod:`learners.shape_grasp.model_file`).
"""
from __future__ import annotations

import io
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from learners.shape_grasp._libs import need

__all__ = ["VIEW_SIZE", "SIZE_WEIGHT", "ViewClassifier", "view_from_png", "view_features", "cloud_size"]

#: Side of a view in pixels.
VIEW_SIZE = 64
#: Factor of the standardised cloud-size features.
SIZE_WEIGHT = 10 ** 0.5
_CELL = 16
_BINS = 9


def view_from_png(data: bytes) -> np.ndarray:
    """The RGB pixels of a PNG (bytes), resized to VIEW_SIZE², shape (64, 64, 3), float in [0, 1].

    Raises
    ------
    ValueError
        The bytes are not a decodable image.
    """
    image = need("PIL.Image", "decoding PNG views")
    try:
        with image.open(io.BytesIO(data)) as im:
            im.load()
            rgb = im.convert("RGB")
            if rgb.size != (VIEW_SIZE, VIEW_SIZE):
                rgb = rgb.resize((VIEW_SIZE, VIEW_SIZE))
            return np.asarray(rgb, dtype=float) / 255.0
    except (OSError, SyntaxError, ValueError) as e:  # Pillow raises these for broken data
        raise ValueError(f"expected a PNG image, got bytes Pillow cannot decode: {e}") from None


def _hog(grey: np.ndarray) -> np.ndarray:
    gx = np.zeros_like(grey)
    gy = np.zeros_like(grey)
    gx[:, 1:-1] = grey[:, 2:] - grey[:, :-2]
    gy[1:-1, :] = grey[2:, :] - grey[:-2, :]
    mag = np.hypot(gx, gy)
    ang = np.mod(np.arctan2(gy, gx), np.pi)
    bins = np.minimum((ang / np.pi * _BINS).astype(int), _BINS - 1)
    n = VIEW_SIZE // _CELL
    out = np.zeros((n, n, _BINS))
    cell_r = np.arange(VIEW_SIZE) // _CELL
    rows, cols = np.meshgrid(cell_r, cell_r, indexing="ij")
    np.add.at(out, (rows, cols, bins), mag)
    norm = np.linalg.norm(out, axis=2, keepdims=True) + 1e-6
    return (out / norm).ravel()


def view_features(view: np.ndarray) -> np.ndarray:
    """The feature vector (336,) of a view (64, 64, 3), values in [0, 1]."""
    small = view.reshape(8, VIEW_SIZE // 8, 8, VIEW_SIZE // 8, 3).mean(axis=(1, 3)).ravel()
    grey = view @ np.array([0.299, 0.587, 0.114])
    return np.concatenate([small, _hog(grey)])


def cloud_size(points: np.ndarray) -> np.ndarray:
    """Extent (3,) and standard deviation (3,) of a cloud (N, 3) along its principal axes, largest first, metres."""
    pts = np.asarray(points, dtype=float)
    c = pts.mean(axis=0)
    _, vecs = np.linalg.eigh(np.cov((pts - c).T))
    p = (pts - c) @ vecs[:, ::-1]
    return np.concatenate([p.max(axis=0) - p.min(axis=0), p.std(axis=0)])


def _rows(views: Sequence[np.ndarray], size: np.ndarray) -> np.ndarray:
    return np.asarray([np.concatenate([view_features(v), size]) for v in views])


@dataclass
class ViewClassifier:
    """A fitted view classifier: standardisation, weights (C, F) and intercepts (C,) per class."""

    classes: list[str]
    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: np.ndarray

    @classmethod
    def fit(cls, views: Sequence[np.ndarray], labels: Sequence[str], sizes: Sequence[np.ndarray],
            c: float = 1.0) -> "ViewClassifier":
        """Fit on views (each (64, 64, 3)) with their class names (at least two distinct) and clouds' sizes (6,)."""
        if len(set(labels)) < 2:
            raise ValueError(f"expected views of at least two classes, got {sorted(set(labels))!r}")
        x = np.asarray([np.concatenate([view_features(v), s]) for v, s in zip(views, sizes)])
        mean, scale = x.mean(axis=0), x.std(axis=0) + 1e-6
        scale[-6:] /= SIZE_WEIGHT
        lm = need("sklearn.linear_model", "training the view classifier")
        model = lm.LogisticRegression(C=c, max_iter=3000).fit((x - mean) / scale, list(labels))
        return cls([str(k) for k in model.classes_], mean, scale, np.asarray(model.coef_), np.asarray(model.intercept_))

    def probabilities(self, views: Sequence[np.ndarray], size: np.ndarray) -> dict[str, float]:
        """Class -> probability, the views' softmax probabilities averaged (``size``: :func:`cloud_size`)."""
        x = (_rows(views, size) - self.mean) / self.scale
        z = x @ self.coef.T + self.intercept
        if len(self.classes) == 2 and self.coef.shape[0] == 1:
            z = np.hstack([-z / 2, z / 2])
        z -= z.max(axis=1, keepdims=True)
        p = np.exp(z)
        p /= p.sum(axis=1, keepdims=True)
        mean = p.mean(axis=0)
        return {k: float(v) for k, v in zip(self.classes, mean)}

    def predict(self, views: Sequence[np.ndarray], size: np.ndarray) -> tuple[str, float]:
        """The most probable class of the views of a cloud of ``size`` and its probability."""
        probs = self.probabilities(views, size)
        best = max(probs, key=lambda k: (probs[k], k))
        return best, probs[best]

    def to_dict(self) -> dict[str, Any]:
        """The parameters as plain lists (JSON)."""
        return {"classes": self.classes, "mean": self.mean.tolist(), "scale": self.scale.tolist(),
                "coef": self.coef.tolist(), "intercept": self.intercept.tolist()}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "ViewClassifier":
        """The classifier of :meth:`to_dict`'s output."""
        return cls([str(k) for k in d["classes"]], np.asarray(d["mean"], dtype=float),
                   np.asarray(d["scale"], dtype=float), np.asarray(d["coef"], dtype=float),
                   np.asarray(d["intercept"], dtype=float))
