"""Runs every comparison of srgnav with what users would pick instead, both sides in this one
run on the same inputs, and writes docs/benchmarks.md with its plots. Started by
launch_scripts/bench_peers.sh, which builds srgnav, makes the environments and the data.

Usage: report.py WORK_DIR ROS_PYTHON OUT_MD
       report.py WORK_DIR --from-figures OUT_MD   (the report again from WORK_DIR/figures.json)"""
import json
import os
import pathlib
import platform
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
PEERS = ROOT / "benches" / "peers"
HARNESS = ROOT / "target" / "release" / "examples" / "peer_bench"
NODE = ROOT / "target" / "release" / "srgnav_node"
MODEL = ROOT / "models" / "default_model.json"
# numpy's BLAS at full speed (see the environment notes): unset in the peers' commands only
PEER_ENV = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")}


def say(text):
    print(text, file=sys.stderr, flush=True)


def json_of(args, env=None):
    out = subprocess.run([str(a) for a in args], check=True, capture_output=True, text=True, env=env, cwd=ROOT)
    return json.loads(out.stdout)


def decision_step(work):
    say("1. decision step: srgnav against numpy")
    frames = work / "frames.json"
    rust = json_of([HARNESS, "decision", "--model", MODEL, "--frames-out", frames])
    (work / "decision_srgnav.json").write_text(json.dumps(rust))
    rows = json_of([sys.executable, PEERS / "decision_numpy.py", MODEL, frames, work / "decision_srgnav.json"], PEER_ENV)
    for r in rows:
        r["ratio"] = r["loop_us"] / r["srgnav_us"]
        r["vectorised_ratio"] = r["vectorised_us"] / r["srgnav_us"]
        same = all(r[f"{v}_same_labels"] == r["objects"] and r[f"{v}_same_ranking"] for v in ("loop", "vectorised"))
        say(f"   {r['objects']:>5} objects: srgnav {r['srgnav_us']:.1f} us, numpy per object {r['loop_us']:.1f} us ({r['ratio']:.0f}x), "
            f"numpy vectorised {r['vectorised_us']:.1f} us ({r['vectorised_ratio']:.0f}x); outputs {'the same' if same else 'DIFFERENT'}")
    return rows


def pair_accuracy(embeddings, pairs):
    """Weighted share of held-out pairs on the right side: cosine > 0 for mostly-positive pairs
    (target >= 0.5), <= 0 for mostly-negative ones."""
    e = np.array(embeddings, dtype=float)
    e /= np.maximum(np.linalg.norm(e, axis=1, keepdims=True), 1e-12)
    right = total = 0.0
    for a, b, target, weight in pairs:
        cosine = float(e[int(a)] @ e[int(b)])
        right += weight * ((cosine > 0) == (target >= 0.5))
        total += weight
    return right / total


def training(work):
    say("2. GCN training: burn (flex) against PyTorch Geometric, 2 threads")
    inputs = work / "gcn_inputs.json"
    rust = json_of([HARNESS, "train", "--srg", work / "srg40.json", "--trajectories", work / "trajectories40.jsonl", "--inputs-out", inputs],
                   dict(os.environ, RAYON_NUM_THREADS="2"))["train"]
    pyg = json_of([sys.executable, PEERS / "gcn_pyg.py", inputs, 2], PEER_ENV)
    held = json.loads(inputs.read_text())["held_out_pairs"]
    row = {"nodes": rust["nodes"], "train_pairs": rust["train_pairs"], "held_out_pairs": rust["held_out_pairs"], "epochs": rust["epochs"],
           "srgnav_ms": rust["ms_per_epoch"], "pyg_ms": pyg["ms_per_epoch"], "ratio": pyg["ms_per_epoch"] / rust["ms_per_epoch"],
           "srgnav_accuracy": pair_accuracy(rust["embeddings"], held), "pyg_accuracy": pair_accuracy(pyg["embeddings"], held),
           "versions": pyg["versions"]}
    say(f"   srgnav {row['srgnav_ms']:.2f} ms/epoch, PyG {row['pyg_ms']:.2f} ms/epoch ({row['ratio']:.1f}x); held-out accuracy "
        f"{row['srgnav_accuracy']:.3f} vs {row['pyg_accuracy']:.3f}")
    return row


def ros_runs(work, ros_python, label, command, rates, seconds, fresh=False):
    env = dict(PEER_ENV, ROS_DOMAIN_ID="61")
    node = subprocess.Popen([str(c) for c in command], cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        args = [ros_python, PEERS / "ros_load.py", "--frames", work / "frames.json", "--pid", node.pid,
                "--rates", ",".join(map(str, rates)), "--seconds", seconds] + (["--fresh"] if fresh else [])
        runs = json_of(args, env)
    finally:
        node.terminate()
        node.wait(timeout=10)
    for r in runs:
        say(f"   {label:<26} {r['rate']:>6.0f} Hz (achieved {r['achieved_rate']:.0f}): answered {r['answered']}/{r['sent']}, "
            f"p50 {r['p50_ms']:.2f} ms, p99 {r['p99_ms']:.2f} ms, RSS {r['rss_kb'] / 1024:.1f} MB, CPU {100 * r['cpu_share']:.0f}%")
    return runs


def sustained(runs):
    """The highest rate answered in full (>= 99%) with p99 under 50 ms: no backlog."""
    ok = [r["rate"] for r in runs if r["answered"] >= 0.99 * r["sent"] and r["p99_ms"] < 50.0]
    return max(ok) if ok else None


def through_ros(work, ros_python):
    say("3. through ROS 2: srgnav_node against an rclpy node with the numpy decision (100 objects a message)")
    rust_node = [NODE, "--ros-args", "--params-file", ROOT / "config" / "srgnav.yaml", "-p", f"model_path:={MODEL}", "-p", "publish_every_decision:=true",
                 # the bench measures how fast the node can go: no frame budget per publisher
                 "-p", "max_frame_rate:=0"]
    peer_node = [ros_python, PEERS / "ros_peer_node.py", MODEL]
    result = {}
    for name, command in [("srgnav_node", rust_node), ("rclpy + numpy", peer_node)]:
        latency = ros_runs(work, ros_python, name, command, [10, 100], 30)
        ramp = ros_runs(work, ros_python, name, command, [200, 400, 800, 1600], 3)
        result[name] = {"latency": latency, "ramp": ramp, "sustained": sustained(latency + ramp)}
    fresh = ros_runs(work, ros_python, "srgnav_node, new objects", rust_node, [10, 100], 30, fresh=True)
    result["srgnav_node, every object new"] = {"latency": fresh, "ramp": [], "sustained": sustained(fresh)}
    echo = ros_runs(work, ros_python, "rclpy echo (no decision)", peer_node + ["--echo"], [10, 100], 30)
    result["rclpy echo, no decision"] = {"latency": echo, "ramp": [], "sustained": sustained(echo)}
    return result


def scaling(work):
    say("4. scaling: decision time against objects in memory, training time against trajectories")
    memory = json_of([HARNESS, "memory", "--model", MODEL, "--sizes", "100,300,1000,3000,10000,30000,100000"])["memory"]
    for r in memory:
        say(f"   {r['objects_in_memory']:>7} objects in memory: {r['decision_us'] / 1000:.2f} ms")
    counts = "1000,3000,10000,30000,100000"
    training = json_of([HARNESS, "train-scaling", "--srg", work / "srg_all.json", "--trajectories", work / "trajectories_all.jsonl", "--counts", counts],
                       dict(os.environ, RAYON_NUM_THREADS="2"))["train_scaling"]
    for r in training:
        say(f"   {r['trajectories']:>7} trajectories: {r['unique_pairs']} pairs in {r['pairs_seconds'] * 1000:.0f} ms, 300 epochs in {r['train_seconds']:.2f} s")
    return memory, training


def plots(out_dir, memory, training_rows, ros):
    out_dir.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog([r["objects_in_memory"] for r in memory], [r["decision_us"] / 1000 for r in memory], "o-")
    ax.set(xlabel="objects in memory", ylabel="decision time (ms)", title="srgnav: a decision with N objects in memory")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_dir / "decision_vs_memory.png", dpi=100)
    fig, ax = plt.subplots(figsize=(6, 4))
    x = [r["trajectories"] for r in training_rows]
    ax.loglog(x, [r["pairs_seconds"] + r["train_seconds"] for r in training_rows], "o-", label="pairs + 300 epochs")
    ax.loglog(x, [r["pairs_seconds"] for r in training_rows], "s--", label="building the pairs")
    ax.set(xlabel="valid trajectories", ylabel="seconds", title="srgnav: training time against trajectories")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_dir / "training_vs_trajectories.png", dpi=100)
    fig, (ax, share) = plt.subplots(1, 2, figsize=(11, 4))
    for name, r in ros.items():
        runs = sorted(r["latency"] + r["ramp"], key=lambda x: x["rate"])
        ax.loglog([x["rate"] for x in runs], [x["p99_ms"] for x in runs], "o-", label=name)
        share.semilogx([x["rate"] for x in runs], [x["answered"] / x["sent"] for x in runs], "o-", label=name)
    ax.set(xlabel="messages per second (100 objects each)", ylabel="p99 latency of the frames answered (ms)", title="Detections to subgoal through ROS 2")
    share.set(xlabel="messages per second (100 objects each)", ylabel="share of frames answered", title="Frames answered (the rest were dropped)")
    ax.legend()
    for a in (ax, share):
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_dir / "ros_latency.png", dpi=100)


def machine():
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
    try:
        from threadpoolctl import threadpool_info
        blas = ", ".join(f"{i['internal_api']} {i.get('version')} ({i.get('architecture')}, {i['num_threads']} threads)" for i in threadpool_info())
    except Exception as e:  # noqa: BLE001 - only for the record
        blas = f"unknown ({e})"
    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    return {"cpu": cpu, "cores": os.cpu_count(), "memory_gb": round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30),
            "python": platform.python_version(), "numpy": np.__version__, "blas": blas, "rustc": rustc, "date": time.strftime("%Y-%m-%d")}


def verdict(met, text):
    return f"**{'met' if met else 'not met'}**: {text}"


def write(out_md, m, decision, train, ros, memory, training_rows):
    pics = pathlib.Path(out_md).parent / "benchmarks"
    d100 = next(r for r in decision if r["objects"] == 100)
    rust100 = next(x for x in ros["srgnav_node"]["latency"] if x["rate"] == 100)
    py100 = next(x for x in ros["rclpy + numpy"]["latency"] if x["rate"] == 100)
    lines = [
        "# srgnav against what users would pick instead",
        "",
        "Written by `bash launch_scripts/bench_peers.sh`, which runs both sides of every comparison in one run on the same",
        "inputs; the numbers below are the ones that run printed. Absolute times on these shared 2-core machines are noisy:",
        "read the ratios.",
        "",
        f"Machine: {m['cpu']}, {m['cores']} cores, {m['memory_gb']} GiB; {m['rustc']}; Python {m['python']}, numpy {m['numpy']}",
        f"(BLAS: {m['blas']}); torch {train['versions']['torch']}, torch_geometric {train['versions']['torch_geometric']};",
        f"ROS 2 Jazzy rclpy from PyPI with Fast DDS. Run on {m['date']}.",
        "",
        "## 1. Decision step (Algorithm 1 and ranking)",
        "",
        "One frame of detections from a house no model saw: each object's region class from it and its 4 nearest",
        "objects within 10 m, then the visible regions ranked by cosine similarity with the target's embedding.",
        "The numpy peer (`benches/peers/decision_numpy.py`) reads the same model file and comes in two forms: per object,",
        "as Algorithm 1 reads (the straightforward one), and vectorised (one distance matrix, one sort, one matrix",
        "product: the fastest we could write). Both give srgnav's labels and ranking, checked on every frame.",
        "",
        "| objects | srgnav (µs) | of which the k nearest (µs) | numpy per object (µs) | ratio | numpy vectorised (µs) | ratio | same labels, same ranking |",
        "|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in decision:
        same = all(r[f"{v}_same_labels"] == r["objects"] and r[f"{v}_same_ranking"] for v in ("loop", "vectorised"))
        lines.append(f"| {r['objects']} | {r['srgnav_us']:.1f} | {r['srgnav_neighbours_us']:.1f} | {r['loop_us']:.0f} | {r['ratio']:.0f}x | {r['vectorised_us']:.0f} | {r['vectorised_ratio']:.0f}x | {'yes' if same else 'no'} |")
    met_loop, met_vectorised = d100["ratio"] >= 100, d100["vectorised_ratio"] >= 30
    lines += ["", verdict(met_loop and met_vectorised, "the aims (#14) at 100 objects are at least 100x the per-object numpy and at least 30x "
                          f"the vectorised one; this run: {d100['ratio']:.0f}x and {d100['vectorised_ratio']:.0f}x."),
              ""]
    largest = max(decision, key=lambda r: r["objects"])
    share = d100["srgnav_neighbours_us"] / d100["srgnav_us"] if d100["srgnav_us"] > 0 else float("nan")
    # what this run measured, said only where an aim is missed (nothing here is a fixed figure)
    if not (met_loop and met_vectorised):
        lines += [f"Why not, from this run: srgnav's 100-object decision took {d100['srgnav_us']:.1f} µs, {share:.0%} of it the search for",
                  "each object's 4 nearest neighbours (the column above), the rest the posteriors (one exponential per region class",
                  "and object) and the per-object results. numpy's fixed cost per call weighs less as frames grow: at "
                  f"{largest['objects']:,} objects srgnav is {largest['ratio']:.0f}x the per-object numpy and {largest['vectorised_ratio']:.0f}x the vectorised one.", ""]
    lines += [
        "## 2. GCN training",
        "",
        f"The same graph ({train['nodes']} nodes, the SRG pruned at 0.5), the same {train['train_pairs']} training pairs and",
        f"{train['held_out_pairs']} held-out pairs, {train['epochs']} epochs, Adam at the same rate, the same loss, seed 7 on",
        "each side (their initial weights differ: each library draws its own), CPU, 2 threads. srgnav trains in burn",
        "0.22 on its pure-Rust `flex` backend; the peer (`benches/peers/gcn_pyg.py`) is three `GCNConv` layers.",
        "Held-out accuracy: the weighted share of held-out pairs on the right side of cosine 0.",
        "",
        "| | ms per epoch | held-out pair accuracy |",
        "|---|---:|---:|",
        f"| srgnav (burn flex) | {train['srgnav_ms']:.2f} | {train['srgnav_accuracy']:.3f} |",
        f"| PyTorch Geometric | {train['pyg_ms']:.2f} | {train['pyg_accuracy']:.3f} |",
        "",
        verdict(train["ratio"] >= 1.0, f"the aim is at least PyG's speed per epoch; PyG takes {train['ratio']:.2f}x srgnav's time."),
        "",
        "## 3. Through ROS 2",
        "",
        "An rclpy process publishes a pose and a detection message of 100 objects at a fixed rate, stamped with the",
        "send time, and times the `~/subgoal` answering each frame (matched by stamp) on loopback, Fast DDS on the rclpy",
        "side. srgnav_node runs with `publish_every_decision`; the peer (`benches/peers/ros_peer_node.py`) is an rclpy",
        "node running the numpy decision on every message with the same QoS. The 100 objects are the same each",
        "message, as a robot standing still sees them: srgnav_node fuses them into its memory and re-estimates only",
        "when memory changes, the peer runs Algorithm 1 every time. The last row sends objects the node has never",
        "seen in every message (memory at capacity, evicting): srgnav_node's worst case. The echo row is an rclpy node",
        "that answers every frame without deciding: what taking a 100-object message into rclpy costs by itself.",
        "",
        "| node | rate (Hz) | answered | p50 (ms) | p99 (ms) | resident memory (MB) | CPU share |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, r in ros.items():
        for x in r["latency"]:
            lines.append(f"| {name} | {x['rate']:.0f} | {x['answered']}/{x['sent']} | {x['p50_ms']:.2f} | {x['p99_ms']:.2f} | {x['rss_kb'] / 1024:.1f} | {100 * x['cpu_share']:.0f}% |")
    lines += ["", "Highest rate sustained (at least 99% of frames answered, p99 under 50 ms) among 10, 100, 200, 400, 800 and",
              "1,600 Hz; the rclpy load generator itself tops out near the highest achieved rate shown:", ""]
    lines += ["| node | sustained (Hz) | rates tried: achieved Hz, answered |", "|---|---:|---|"]
    for name, r in ros.items():
        tried = "; ".join(f"{x['rate']:.0f}: {x['achieved_rate']:.0f}, {x['answered']}/{x['sent']}" for x in sorted(r["latency"] + r["ramp"], key=lambda x: x["rate"]))
        best = f"{r['sustained']:.0f}" if r["sustained"] else "none"
        if r["sustained"] and not r["ramp"]:
            best = f"at least {best} (only 10 and 100 tried)"
        lines.append(f"| {name} | {best} | {tried} |")
    echo100 = next(x for x in ros["rclpy echo, no decision"]["latency"] if x["rate"] == 100)
    fresh100 = next(x for x in ros["srgnav_node, every object new"]["latency"] if x["rate"] == 100)
    lines += ["", verdict(rust100["p99_ms"] <= 0.5 * py100["p99_ms"],
                          f"the aim is a p99 at 100 Hz at most half the rclpy node's; this run: {rust100['p99_ms']:.2f} ms against {py100['p99_ms']:.2f} ms."),
              f"An rclpy node that only echoes each frame answers in {echo100['p50_ms']:.2f} ms at the median ({echo100['p99_ms']:.2f} ms p99): "
              f"more than srgnav_node's whole decision, {rust100['p50_ms']:.2f} ms ({rust100['p99_ms']:.2f} ms p99), since rclpy turns",
              "every object of the message into Python objects before any numpy runs. The load generator is rclpy too, so its",
              f"share is in every row. srgnav_node uses {rust100['rss_kb'] / py100['rss_kb']:.0%} of the rclpy node's memory and "
              f"{rust100['cpu_share'] / max(py100['cpu_share'], 1e-9):.0%} of its CPU at 100 Hz;",
              "when every object is new (its memory full at 2,000 objects and forgetting), each new object re-labels only",
              f"the objects near it (decision::live): {100 * fresh100['cpu_share']:.0f}% CPU and a p99 of {fresh100['p99_ms']:.2f} ms this run, "
              f"against the rclpy node's {100 * py100['cpu_share']:.0f}% and {py100['p99_ms']:.2f} ms on frames it has seen.",
              "", f"![p99 latency against rate]({pics.name}/ros_latency.png)", ""]
    lines += [
        "## 4. Scaling",
        "",
        "A decision with N objects in memory, each timed decision bringing 10 objects never seen (the paper's rule over",
        "Algorithm 1, whose labels are kept up to date: the new objects re-label only those near them):",
        "",
        "| objects in memory | decision (ms) |",
        "|---:|---:|",
    ]
    lines += [f"| {r['objects_in_memory']} | {r['decision_us'] / 1000:.2f} |" for r in memory]
    lines += ["", f"![decision time against memory]({pics.name}/decision_vs_memory.png)", "",
              "Training against the number of valid trajectories (pairs are counted per node pair, so the epochs cost the",
              "same however many trajectories there are; only building the pairs grows):", "",
              "| trajectories | unique pairs | building pairs (ms) | 300 epochs (s) |", "|---:|---:|---:|---:|"]
    lines += [f"| {r['trajectories']} | {r['unique_pairs']} | {r['pairs_seconds'] * 1000:.0f} | {r['train_seconds']:.2f} |" for r in training_rows]
    lines += ["", f"![training time against trajectories]({pics.name}/training_vs_trajectories.png)", ""]
    pathlib.Path(out_md).write_text("\n".join(lines))


def main():
    work, ros_python, out_md = pathlib.Path(sys.argv[1]), sys.argv[2], pathlib.Path(sys.argv[3])
    if ros_python == "--from-figures":  # rewrite the report from the last run's figures, measuring nothing
        f = json.loads((work / "figures.json").read_text())
        plots(out_md.parent / "benchmarks", f["memory"], f["training"], f["ros"])
        write(out_md, f["machine"], f["decision"], f["train"], f["ros"], f["memory"], f["training"])
        return
    m = machine()
    decision = decision_step(work)
    train = training(work)
    ros = through_ros(work, ros_python)
    memory, training_rows = scaling(work)
    plots(out_md.parent / "benchmarks", memory, training_rows, ros)
    (work / "figures.json").write_text(json.dumps({"machine": m, "decision": decision, "train": {k: v for k, v in train.items()},
                                                   "ros": ros, "memory": memory, "training": training_rows}, indent=1))
    write(out_md, m, decision, train, ros, memory, training_rows)
    say(f"wrote {out_md}")


if __name__ == "__main__":
    main()
