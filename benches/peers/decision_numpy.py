"""The decision step written the way a Python user would: Algorithm 1 (each object with its k
nearest objects within d, p(R | objects) from the SRG's `includes` counts, argmax) and cosine
ranking of the visible regions, in numpy, vectorised. Reads srgnav's model file, so its numbers
are the same as srgnav's; `same_as` checks that labels and ranking agree."""
import json
import time

import numpy as np


class NumpyDecision:
    def __init__(self, model_path, k=4, max_distance=10.0, smoothing=1.0):
        model = json.load(open(model_path))["model"]
        srg = model["srg"]
        self.k, self.max_distance = k, max_distance
        self.region_labels = sorted(r for r, n in srg["region_instances"].items() if n > 0)
        self.object_labels = sorted({o for m in srg["regions_containing"].values() for o in m})
        self.object_index = {o: i for i, o in enumerate(self.object_labels)}
        n = np.array([srg["region_instances"][r] for r in self.region_labels], dtype=float)
        c = np.array([[srg["regions_containing"].get(r, {}).get(o, 0) for r in self.region_labels] for o in self.object_labels], dtype=float)
        background = c.sum(axis=1, keepdims=True) / n.sum()
        self.log_likelihood = np.log((c + smoothing * background) / (n + smoothing))  # (objects, regions)
        by_label = dict(zip(model["region_labels"], model["region_embeddings"]))
        regions = np.array([by_label.get(r, [0.0] * model["embedding_dim"]) for r in self.region_labels], dtype=np.float32)
        self.region_units = regions / np.maximum(np.linalg.norm(regions, axis=1, keepdims=True), 1e-30)
        self.object_embeddings = dict(zip(model["object_labels"], model["object_embeddings"]))

    def target_scores(self, target):
        t = np.array(self.object_embeddings[target], dtype=np.float32)
        t /= np.linalg.norm(t)
        return (self.region_units * t).astype(np.float64).sum(axis=1)

    def estimate_per_object(self, labels, positions):
        """Most probable region class of each detection, object by object as Algorithm 1 reads."""
        rows = [self.object_index[l] for l in labels]
        region = np.empty(len(rows), dtype=np.int64)
        for i, row in enumerate(rows):
            distance = np.linalg.norm(positions - positions[i], axis=1)
            distance[i] = np.inf
            nearest = np.argsort(distance, kind="stable")[: self.k]
            nearest = nearest[distance[nearest] <= self.max_distance]
            log_posterior = self.log_likelihood[row] + self.log_likelihood[[rows[j] for j in nearest]].sum(axis=0)
            region[i] = np.argmax(log_posterior)
        return region

    def estimate(self, labels, positions):
        """Most probable region class of each detection, all at once: one distance matrix, one
        sort, one matrix product."""
        rows = np.fromiter((self.object_index[l] for l in labels), dtype=np.int64, count=len(labels))
        n = len(rows)
        d2 = ((positions[:, None, :] - positions[None, :, :]) ** 2).sum(axis=2)
        np.fill_diagonal(d2, np.inf)  # an object is its own evidence, not its neighbour
        nearest = np.argsort(d2, axis=1, kind="stable")[:, : self.k]
        within = np.take_along_axis(d2, nearest, axis=1) <= self.max_distance ** 2
        evidence = np.eye(n)
        np.put_along_axis(evidence, nearest, within.astype(float), axis=1)
        evidence[np.arange(n), np.arange(n)] = 1.0
        log_posterior = evidence @ self.log_likelihood[rows]
        return np.argmax(log_posterior, axis=1)

    def decide(self, labels, positions, scores, vectorised=True):
        """Labels per detection and the visible regions, best first: [(region label, score)]."""
        region = (self.estimate if vectorised else self.estimate_per_object)(labels, positions)
        visible = np.unique(region)
        order = np.argsort(-scores[visible], kind="stable")
        return region, [(self.region_labels[visible[i]], float(scores[visible[i]])) for i in order]


def median_us(reps, f):
    times = []
    for _ in range(reps):
        start = time.perf_counter_ns()
        f()
        times.append((time.perf_counter_ns() - start) / 1e3)
    return sorted(times)[len(times) // 2]


def run(model_path, frames_path, rust_figures):
    """Times the numpy decision on srgnav's frames and checks it against srgnav's outputs."""
    frames = json.load(open(frames_path))
    peer = NumpyDecision(model_path)
    scores = peer.target_scores(frames["target"])
    labels_all = [d["label"] for d in frames["detections"]]
    positions_all = np.array([d["position"] for d in frames["detections"]], dtype=float)
    rows = []
    for rust in rust_figures["decision"]:
        n = rust["objects"]
        labels, positions = labels_all[:n], positions_all[:n]
        row = {"objects": n, "srgnav_us": rust["median_us"], "srgnav_neighbours_us": rust["neighbours_us"]}
        for name, vectorised in [("loop", False), ("vectorised", True)]:
            region, ranking = peer.decide(labels, positions, scores, vectorised)
            row[f"{name}_same_labels"] = int(sum(peer.region_labels[r] == l for r, l in zip(region, rust["labels"])))
            row[f"{name}_same_ranking"] = [r[0] for r in ranking] == [r[0] for r in rust["ranking"]] and all(
                abs(a[1] - b[1]) < 1e-5 for a, b in zip(ranking, rust["ranking"]))
            reps = max(20, (20_000 if vectorised else 5_000) // n)
            row[f"{name}_us"] = median_us(reps, lambda: peer.decide(labels, positions, scores, vectorised))
        rows.append(row)
    return rows


if __name__ == "__main__":
    import sys
    print(json.dumps(run(sys.argv[1], sys.argv[2], json.load(open(sys.argv[3])))))
