"""Place recognition from camera frames (paper 001, section 3.1).

The pipeline of Kostavelis and Gasteratos:

1. **SIFT** features of every frame (OpenCV), the frame first scaled so its
   longer side is ``max_side`` pixels (speed; SIFT is scale invariant);
2. a **visual vocabulary** of N_Q words clustering the training features,
   by **Neural Gas** (Martinetz and Schulten, the paper's choice: every
   centre moves towards each sample by ``eps(t) * exp(-rank / lambda(t))``,
   a global update that avoids k-means' local minima) or by k-means
   (:class:`VocabularyMethod`, faster);
3. an N_Q-bin **histogram** per frame: each feature votes for its nearest
   word (L2).  The counts are divided by the number of features, so a
   histogram does not depend on how many features a frame has (the paper
   keeps raw counts; dividing keeps T_LSTM meaningful across frames);
4. **one-vs-all SVMs** (scikit-learn ``SVC``, RBF kernel, C = 100 as the
   paper found best): the margin ``g^j(h)`` of eq. (1) for each class j; the
   label is the class of the largest margin.

A trained :class:`PlaceModel` saves to one ``.npz`` file holding only arrays
(vocabulary, support vectors, dual coefficients, biases, kernel width): no
pickle, so loading a model never runs code.  The margins of a loaded model
are computed from eq. (1) directly.
"""

from __future__ import annotations

import enum
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import cv2
import numpy as np

from perception.camera import PerceptionError

__all__ = [
    "PlaceError",
    "VocabularyMethod",
    "SiftExtractor",
    "neural_gas",
    "kmeans_vocabulary",
    "Vocabulary",
    "PlaceClassifier",
    "PlaceModel",
    "Recognition",
]

_MODEL_FORMAT = "semmap-places-1"


class PlaceError(PerceptionError):
    """Bad input to place recognition or the place graph (a frame, a model, a trajectory)."""


class VocabularyMethod(enum.Enum):
    """How the visual vocabulary is learnt."""

    NEURAL_GAS = "neural-gas"
    """Martinetz and Schulten's Neural Gas, as paper 001 uses (slower, global update)."""
    KMEANS = "kmeans"
    """k-means (scikit-learn), a faster baseline."""


class SiftExtractor:
    """SIFT descriptors of a frame.

    Args:
        max_side: the frame is scaled so its longer side is at most this many
            pixels before detection (0 = never scale).
        n_features: keep at most this many strongest keypoints (0 = all).
    """

    def __init__(self, max_side: int = 320, n_features: int = 300):
        if max_side < 0 or n_features < 0:
            raise PlaceError(f"SIFT: max_side and n_features must be >= 0, got {max_side}, {n_features}")
        self.max_side = int(max_side)
        self.n_features = int(n_features)
        self._sift = cv2.SIFT_create(nfeatures=self.n_features)

    def __call__(self, image: np.ndarray) -> np.ndarray:
        """Descriptors (n, 128) float32 of ``image`` (grey or BGR uint8)."""
        if not isinstance(image, np.ndarray) or image.ndim not in (2, 3) or image.size == 0:
            raise PlaceError(f"frame must be a non-empty grey or colour image array, got {getattr(image, 'shape', type(image).__name__)}")
        grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        if grey.dtype != np.uint8:
            grey = np.clip(grey, 0, 255).astype(np.uint8)
        side = max(grey.shape)
        if self.max_side and side > self.max_side:
            f = self.max_side / side
            grey = cv2.resize(grey, (max(1, round(grey.shape[1] * f)), max(1, round(grey.shape[0] * f))), interpolation=cv2.INTER_AREA)
        _, desc = self._sift.detectAndCompute(grey, None)
        if desc is None:
            return np.zeros((0, 128), np.float32)
        return desc.astype(np.float32, copy=False)


def neural_gas(
    data: np.ndarray,
    n_words: int,
    t_max: int | None = None,
    eps: tuple[float, float] = (0.5, 0.005),
    lam: tuple[float, float] | None = None,
    seed: int = 0,
    progress: bool | None = None,
) -> np.ndarray:
    """Neural Gas vector quantisation (Martinetz and Schulten, 1991).

    For t = 0 .. t_max-1 a sample x is drawn; every centre w_k, ranked k = 0, 1,
    ... by its distance to x, moves by ``eps(t) * exp(-k / lambda(t)) * (x - w_k)``,
    with ``eps(t) = eps_i (eps_f / eps_i) ** (t / t_max)`` and lambda likewise.

    Args:
        data: samples (n, d).
        n_words: number of centres N_Q.
        t_max: number of adaptation steps (default ``max(20 * n_words, 2 * n)`` capped at 60,000).
        eps: initial and final step size.
        lam: initial and final neighbourhood range (default ``(n_words / 2, 0.01)``).
        seed: seeds the initial centres and the sample order.
        progress: show progress on stderr (default: when stderr is a terminal).

    Returns:
        the centres (n_words, d), float32.

    Raises:
        PlaceError: fewer samples than words, or bad parameters.
    """
    data = np.asarray(data, np.float32)
    if data.ndim != 2 or len(data) < n_words or n_words < 1:
        raise PlaceError(f"Neural Gas needs at least n_words={n_words} samples of shape (n, d), got {data.shape}")
    rng = np.random.default_rng(seed)
    if t_max is None:
        t_max = int(min(max(20 * n_words, 2 * len(data)), 60_000))
    if t_max < 1:
        raise PlaceError(f"Neural Gas: t_max must be >= 1, got {t_max}")
    eps_i, eps_f = eps
    lam_i, lam_f = lam if lam is not None else (n_words / 2.0, 0.01)
    w = data[rng.choice(len(data), n_words, replace=False)].astype(np.float64)
    order = rng.integers(0, len(data), size=t_max)
    ranks = np.empty(n_words, np.int64)
    show = sys.stderr.isatty() if progress is None else progress
    t0 = time.monotonic()
    for t in range(t_max):
        frac = t / t_max
        e = eps_i * (eps_f / eps_i) ** frac
        la = lam_i * (lam_f / lam_i) ** frac
        x = data[order[t]]
        diff = x - w
        d2 = np.einsum("ij,ij->i", diff, diff)
        ranks[np.argsort(d2)] = np.arange(n_words)
        w += (e * np.exp(-ranks / la))[:, None] * diff
        if show and (t % 2000 == 0 or t == t_max - 1):
            print(f"\rneural gas: {t + 1}/{t_max} ({time.monotonic() - t0:.0f} s)", end="", file=sys.stderr)
    if show:
        print(file=sys.stderr)
    return w.astype(np.float32)


def kmeans_vocabulary(data: np.ndarray, n_words: int, seed: int = 0) -> np.ndarray:
    """k-means centres (n_words, d) of ``data``, the faster alternative to :func:`neural_gas`."""
    from sklearn.cluster import KMeans

    data = np.asarray(data, np.float32)
    if data.ndim != 2 or len(data) < n_words or n_words < 1:
        raise PlaceError(f"k-means needs at least n_words={n_words} samples of shape (n, d), got {data.shape}")
    km = KMeans(n_clusters=n_words, n_init=1, random_state=seed, max_iter=100).fit(data)
    return km.cluster_centers_.astype(np.float32)


@dataclass(frozen=True)
class Vocabulary:
    """N_Q visual words; turns a frame's descriptors into its histogram.

    Attributes:
        words: array (N_Q, 128) float32.
    """

    words: np.ndarray

    def __post_init__(self) -> None:
        if self.words.ndim != 2 or len(self.words) == 0:
            raise PlaceError(f"vocabulary must be a non-empty (N_Q, d) array, got {self.words.shape}")
        object.__setattr__(self, "_sq", np.einsum("ij,ij->i", self.words, self.words))

    @property
    def size(self) -> int:
        """N_Q, the number of words (histogram bins)."""
        return int(self.words.shape[0])

    def histogram(self, descriptors: np.ndarray) -> np.ndarray:
        """The frame's N_Q-bin histogram: each descriptor votes for its nearest word (L2).

        Counts are divided by the number of descriptors; a frame without
        features gets an all-zero histogram.
        """
        h = np.zeros(self.size, np.float64)
        if len(descriptors) == 0:
            return h
        d = np.asarray(descriptors, np.float32)
        # argmin ||d - w||^2 = argmin (||w||^2 - 2 d.w): one matrix product.
        nearest = np.argmin(self._sq[None, :] - 2.0 * (d @ self.words.T), axis=1)
        h += np.bincount(nearest, minlength=self.size)
        return h / len(d)


class PlaceClassifier:
    """One-vs-all SVMs over histograms; the label of the largest margin.

    Args:
        C: the SVM penalty (paper 001: 100 was best).
        gamma: the RBF kernel width; ``None`` = scikit-learn's ``"scale"``
            rule, ``1 / (N_Q * var(H))``, fixed at training.

    The margins are eq. (1): ``g^j(h) = sum_k a_k^j K(h_k, h) + b^j`` with
    ``K(a, b) = exp(-gamma ||a - b||^2)``.
    """

    def __init__(self, C: float = 100.0, gamma: float | None = None):
        if not C > 0:
            raise PlaceError(f"SVM C must be > 0, got {C}")
        self.C = float(C)
        self.gamma = gamma
        self.classes: tuple[str, ...] = ()
        self._sv: list[np.ndarray] = []
        self._coef: list[np.ndarray] = []
        self._bias: np.ndarray = np.zeros(0)

    @property
    def trained(self) -> bool:
        """True once :meth:`fit` ran or parameters were loaded."""
        return bool(self.classes)

    def fit(self, histograms: np.ndarray, labels: Sequence[str]) -> "PlaceClassifier":
        """Train one SVM per class (that class +1, all others -1).

        Raises:
            PlaceError: fewer than two classes, or sizes that do not match.
        """
        from sklearn.svm import SVC

        X = np.asarray(histograms, np.float64)
        y = np.asarray(list(labels))
        if X.ndim != 2 or len(X) != len(y):
            raise PlaceError(f"SVM training: {len(y)} labels for histograms of shape {X.shape}")
        classes = tuple(sorted(set(y.tolist())))
        if len(classes) < 2:
            raise PlaceError(f"SVM training needs at least two place categories, got {list(classes)}")
        var = X.var()
        gamma = float(self.gamma) if self.gamma is not None else (1.0 / (X.shape[1] * var) if var > 0 else 1.0)
        svs, coefs, biases = [], [], []
        for c in classes:
            svm = SVC(C=self.C, kernel="rbf", gamma=gamma).fit(X, (y == c).astype(int))
            svs.append(svm.support_vectors_.copy())
            coefs.append(svm.dual_coef_[0].copy())
            biases.append(float(svm.intercept_[0]))
        self.gamma = gamma
        self.classes = classes
        self._sv, self._coef, self._bias = svs, coefs, np.asarray(biases)
        return self

    def margins(self, histograms: np.ndarray) -> np.ndarray:
        """The margins ``g^j`` (n, N_C) of histograms (n, N_Q) (or one (N_Q,) -> (N_C,))."""
        if not self.trained:
            raise PlaceError("the place classifier is not trained")
        H = np.asarray(histograms, np.float64)
        one = H.ndim == 1
        H = np.atleast_2d(H)
        if H.shape[1] != self._sv[0].shape[1]:
            raise PlaceError(f"histograms have {H.shape[1]} bins, the classifier expects {self._sv[0].shape[1]}")
        hh = np.einsum("ij,ij->i", H, H)[:, None]
        out = np.empty((len(H), len(self.classes)))
        for j, (sv, coef) in enumerate(zip(self._sv, self._coef)):
            d2 = hh - 2.0 * H @ sv.T + np.einsum("ij,ij->i", sv, sv)[None, :]
            out[:, j] = np.exp(-self.gamma * np.maximum(d2, 0.0)) @ coef + self._bias[j]
        return out[0] if one else out

    def predict(self, histograms: np.ndarray) -> list[str]:
        """The label of the largest margin for each histogram."""
        m = np.atleast_2d(self.margins(histograms))
        return [self.classes[j] for j in np.argmax(m, axis=1)]

    def arrays(self) -> dict[str, np.ndarray]:
        """The trained parameters as plain arrays (for saving)."""
        out = {
            "svm_classes": np.asarray(self.classes, dtype=str),
            "svm_C": np.float64(self.C),
            "svm_gamma": np.float64(self.gamma),
            "svm_bias": self._bias,
        }
        for j, (sv, coef) in enumerate(zip(self._sv, self._coef)):
            out[f"svm_sv_{j}"] = sv
            out[f"svm_coef_{j}"] = coef
        return out

    @classmethod
    def from_arrays(cls, arrays) -> "PlaceClassifier":
        """Rebuild a trained classifier from :meth:`arrays`."""
        clf = cls(C=float(arrays["svm_C"]), gamma=float(arrays["svm_gamma"]))
        clf.classes = tuple(str(c) for c in arrays["svm_classes"])
        clf._bias = np.asarray(arrays["svm_bias"], np.float64)
        clf._sv = [np.asarray(arrays[f"svm_sv_{j}"], np.float64) for j in range(len(clf.classes))]
        clf._coef = [np.asarray(arrays[f"svm_coef_{j}"], np.float64) for j in range(len(clf.classes))]
        return clf


@dataclass(frozen=True)
class Recognition:
    """What the model says about one frame.

    Attributes:
        label: the class of the largest margin.
        margins: ``g^j`` for each class, in the model's class order.
        histogram: the frame's N_Q-bin histogram.
    """

    label: str
    margins: np.ndarray
    histogram: np.ndarray


class PlaceModel:
    """A trained place recogniser: SIFT -> vocabulary histogram -> one-vs-all SVMs.

    Build one with :meth:`train`, or :meth:`load` a saved one.

    Examples:
        >>> # model = PlaceModel.train(frames, labels, n_words=100)
        >>> # model.recognise(frame).label
    """

    def __init__(self, vocabulary: Vocabulary, classifier: PlaceClassifier, extractor: SiftExtractor | None = None, method: VocabularyMethod = VocabularyMethod.NEURAL_GAS):
        self.vocabulary = vocabulary
        self.classifier = classifier
        self.extractor = extractor or SiftExtractor()
        self.method = method

    @property
    def classes(self) -> tuple[str, ...]:
        """The place categories, in margin order."""
        return self.classifier.classes

    @staticmethod
    def learn_vocabulary(
        descriptors: Iterable[np.ndarray],
        n_words: int = 100,
        method: VocabularyMethod = VocabularyMethod.NEURAL_GAS,
        max_samples: int = 20_000,
        seed: int = 0,
    ) -> Vocabulary:
        """Cluster the bag of features (at most ``max_samples``, drawn evenly) into N_Q words."""
        feats = [d for d in descriptors if len(d)]
        if not feats:
            raise PlaceError("no SIFT features in the training frames (are they blank?)")
        S = np.concatenate(feats)
        if len(S) > max_samples:
            S = S[np.random.default_rng(seed).choice(len(S), max_samples, replace=False)]
        if method is VocabularyMethod.NEURAL_GAS:
            return Vocabulary(neural_gas(S, n_words, seed=seed))
        return Vocabulary(kmeans_vocabulary(S, n_words, seed=seed))

    @classmethod
    def train(
        cls,
        frames: Iterable[np.ndarray],
        labels: Sequence[str],
        n_words: int = 100,
        method: VocabularyMethod = VocabularyMethod.NEURAL_GAS,
        C: float = 100.0,
        extractor: SiftExtractor | None = None,
        seed: int = 0,
    ) -> "PlaceModel":
        """The off-line phase: vocabulary and SVMs from labelled frames.

        Raises:
            PlaceError: frames and labels differ in number, or the frames hold no features.
        """
        extractor = extractor or SiftExtractor()
        descriptors = [extractor(f) for f in frames]
        if len(descriptors) != len(labels):
            raise PlaceError(f"{len(descriptors)} training frames but {len(labels)} labels")
        vocab = cls.learn_vocabulary(descriptors, n_words, method, seed=seed)
        H = np.stack([vocab.histogram(d) for d in descriptors])
        clf = PlaceClassifier(C=C).fit(H, labels)
        return cls(vocab, clf, extractor, method)

    def histogram(self, frame: np.ndarray) -> np.ndarray:
        """The frame's histogram over this model's vocabulary."""
        return self.vocabulary.histogram(self.extractor(frame))

    def recognise(self, frame: np.ndarray) -> Recognition:
        """The on-line phase for one frame: histogram, margins, label."""
        h = self.histogram(frame)
        m = self.classifier.margins(h)
        return Recognition(label=self.classes[int(np.argmax(m))], margins=m, histogram=h)

    def save(self, path: str | Path) -> Path:
        """Write the model as one ``.npz`` of arrays (written beside, then renamed)."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp.npz")
        np.savez_compressed(
            tmp,
            format=np.asarray(_MODEL_FORMAT),
            words=self.vocabulary.words,
            method=np.asarray(self.method.value),
            sift_max_side=np.int64(self.extractor.max_side),
            sift_n_features=np.int64(self.extractor.n_features),
            **self.classifier.arrays(),
        )
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path: str | Path) -> "PlaceModel":
        """Read a model written by :meth:`save`.

        Raises:
            PlaceError: the file is missing or is not a semmap place model.
        """
        path = Path(path)
        if not path.is_file():
            raise PlaceError(f"{path}: no such place model")
        try:
            with np.load(path, allow_pickle=False) as z:
                if "format" not in z or str(z["format"]) != _MODEL_FORMAT:
                    raise PlaceError(f"{path}: not a semmap place model (format {_MODEL_FORMAT!r} expected)")
                vocab = Vocabulary(np.asarray(z["words"], np.float32))
                clf = PlaceClassifier.from_arrays(z)
                ext = SiftExtractor(int(z["sift_max_side"]), int(z["sift_n_features"]))
                method = VocabularyMethod(str(z["method"]))
        except (OSError, ValueError, KeyError) as exc:
            raise PlaceError(f"{path}: unreadable place model ({exc})") from None
        return cls(vocab, clf, ext, method)
