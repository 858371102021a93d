"""Place recognition: SIFT, Neural Gas / k-means vocabulary, histograms, one-vs-all SVMs, save/load."""

from __future__ import annotations

import numpy as np
import pytest

from perception.places import PlaceClassifier, PlaceError, PlaceModel, SiftExtractor, Vocabulary, VocabularyMethod, kmeans_vocabulary, neural_gas
from sim.placesynth import SceneRenderer, plan_tour


def _blobs(seed=0, n=600):
    rng = np.random.default_rng(seed)
    centres = rng.normal(0, 10, (5, 8))
    return centres, np.concatenate([c + rng.normal(0, 0.5, (n // 5, 8)) for c in centres]).astype(np.float32)


def _quant_error(data, words):
    return np.min(((data[:, None, :] - words[None]) ** 2).sum(-1), axis=1).mean()


def test_neural_gas_quantises_no_worse_than_kmeans():
    _, data = _blobs(seed=2)
    ng = neural_gas(data, 10, t_max=5000, seed=0)
    km = kmeans_vocabulary(data, 10, seed=0)
    assert _quant_error(data, ng) <= 1.1 * _quant_error(data, km)


def test_neural_gas_needs_as_many_samples_as_words():
    with pytest.raises(PlaceError, match="n_words=10"):
        neural_gas(np.zeros((3, 4)), 10)


def test_histogram_votes_each_feature_for_its_nearest_word():
    voc = Vocabulary(np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]], np.float32))
    h = voc.histogram(np.array([[1, 1], [9, 1], [8, 0], [0, 12]], np.float32))
    assert h.tolist() == [0.25, 0.5, 0.25]


def test_frame_without_features_gets_empty_histogram():
    voc = Vocabulary(np.ones((4, 128), np.float32))
    ext = SiftExtractor()
    assert voc.histogram(ext(np.full((120, 160), 128, np.uint8))).sum() == 0


def test_sift_gives_128_dimensional_descriptors_on_a_rendered_frame(plan, tour):
    frame = SceneRenderer(plan, (320, 240)).render(tour.poses[10], tour.rooms[10])
    d = SiftExtractor(n_features=100)(frame)
    assert d.shape[1] == 128 and 10 <= len(d) <= 100


def test_sift_refuses_a_non_image():
    with pytest.raises(PlaceError, match="frame must be"):
        SiftExtractor()(np.zeros(0))


def test_margins_are_eq1_and_match_scikit_learn():
    from sklearn.svm import SVC

    rng = np.random.default_rng(0)
    X = np.concatenate([rng.normal(m, 0.3, (30, 4)) for m in (0, 1, 2)])
    y = np.repeat(["a", "b", "c"], 30)
    clf = PlaceClassifier(C=100).fit(X, y)
    ref = SVC(C=100, kernel="rbf", gamma=clf.gamma).fit(X, (y == "b").astype(int))
    assert np.allclose(clf.margins(X)[:, 1], ref.decision_function(X), atol=1e-6)
    assert np.mean(np.array(clf.predict(X)) == y) > 0.95


def test_classifier_needs_two_categories():
    with pytest.raises(PlaceError, match="at least two"):
        PlaceClassifier().fit(np.zeros((4, 3)), ["a"] * 4)


@pytest.fixture(scope="module")
def model(plan):
    tour = plan_tour(plan, step=0.5, seed=3)
    r = SceneRenderer(plan, (160, 120), seed=3)
    frames = [r.render(p, room, i) for i, (p, room) in enumerate(zip(tour.poses, tour.rooms))]
    labels = [plan.categories[int(room)] for room in tour.rooms]
    return PlaceModel.train(frames, labels, n_words=30, method=VocabularyMethod.KMEANS, extractor=SiftExtractor(n_features=150)), plan


def test_trained_model_recognises_new_frames_of_the_same_building(model, tour):
    m, plan = model
    r = SceneRenderer(plan, (160, 120), seed=11)
    idx = range(0, len(tour), 10)
    hits = [m.recognise(r.render(tour.poses[i], tour.rooms[i], i)).label == plan.categories[int(tour.rooms[i])] for i in idx]
    assert np.mean(hits) > 0.7


def test_saved_model_loads_and_gives_the_same_margins(model, tour, tmp_path):
    m, plan = model
    again = PlaceModel.load(m.save(tmp_path / "m.npz"))
    frame = SceneRenderer(plan, (160, 120), seed=5).render(tour.poses[0], tour.rooms[0])
    assert again.classes == m.classes
    assert np.allclose(again.recognise(frame).margins, m.recognise(frame).margins)


def test_loading_a_file_that_is_not_a_model_names_it(tmp_path):
    bad = tmp_path / "x.npz"
    np.savez(bad, a=np.zeros(2))
    with pytest.raises(PlaceError, match="x.npz: not a semmap place model"):
        PlaceModel.load(bad)
