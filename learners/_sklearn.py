"""The one adapter to scikit-learn: fits models and returns their parameters as plain arrays.

Only training needs scikit-learn; prediction, persistence and loading use the returned numbers
with numpy alone, so a stored model answers without scikit-learn installed. The import happens
at the first fit and raises :class:`~learners.errors.MissingDependency` when the package is absent.
"""
from __future__ import annotations

import importlib
from collections.abc import Sequence
from types import ModuleType
from typing import Any

import numpy as np

from learners.errors import MissingDependency

__all__ = ["fit_gaussian_nb", "fit_logistic_regression"]


def _import(module: str) -> ModuleType:
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependency("scikit-learn", "training the learned models") from exc


def fit_gaussian_nb(
    x: np.ndarray, y: np.ndarray, var_smoothing: float
) -> tuple[list[Any], np.ndarray, np.ndarray, np.ndarray]:
    """Fit ``sklearn.naive_bayes.GaussianNB`` and return its parameters.

    Parameters
    ----------
    x : ndarray, shape (n, d), the features
    y : ndarray, shape (n,), the class labels
    var_smoothing : float
        Added to every variance: ``var_smoothing`` times the largest per-feature variance of ``x``.

    Returns
    -------
    (classes, priors, means, variances) : the sorted class labels, shape (k,) priors
        (the class frequencies), shape (k, d) means and shape (k, d) smoothed variances.
    """
    naive_bayes = _import("sklearn.naive_bayes")
    model = naive_bayes.GaussianNB(var_smoothing=var_smoothing).fit(x, y)
    return (
        [c.item() if hasattr(c, "item") else c for c in model.classes_],
        np.asarray(model.class_prior_, dtype=np.float64),
        np.asarray(model.theta_, dtype=np.float64),
        np.asarray(model.var_, dtype=np.float64),
    )


def fit_logistic_regression(
    x: np.ndarray, y: Sequence[str], sample_weight: np.ndarray, c: float
) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Fit an L2-regularised multinomial ``sklearn.linear_model.LogisticRegression``.

    Parameters
    ----------
    x : ndarray, shape (n, f), the features
    y : sequence of n class labels, at least two distinct
    sample_weight : ndarray, shape (n,), non-negative
    c : float
        Inverse regularisation strength (scikit-learn's ``C``); the intercepts are not penalised.

    Returns
    -------
    (classes, coef, intercept) : the sorted labels, shape (k, f) weights and shape (k,)
        intercepts with ``P(class i | x) = softmax(coef @ x + intercept)[i]``. A two-class fit
        (one weight row in scikit-learn) is returned as the equivalent symmetric pair of rows
        ``-w/2, +w/2``, so every class has its own readable weights.
    """
    linear_model = _import("sklearn.linear_model")
    model = linear_model.LogisticRegression(C=c, max_iter=5000, tol=1e-8).fit(
        x, np.asarray(y), sample_weight=sample_weight
    )
    classes = [str(c_) for c_ in model.classes_]
    coef = np.asarray(model.coef_, dtype=np.float64)
    intercept = np.asarray(model.intercept_, dtype=np.float64)
    if len(classes) == 2 and coef.shape[0] == 1:
        coef = np.vstack([-coef[0] / 2.0, coef[0] / 2.0])
        intercept = np.array([-intercept[0] / 2.0, intercept[0] / 2.0])
    return classes, coef, intercept
