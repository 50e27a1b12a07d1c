"""The GCN training a Python user would write with PyTorch Geometric: three GCNConv layers on
one-hot node features over the pruned SRG, Adam, and the same weighted binary cross-entropy of
temperature x cosine against each pair's target. Reads the graph, pairs and settings srgnav's
harness wrote (`peer_bench train --inputs-out`), so both train on the same inputs; prints the
time per epoch and the embeddings as JSON."""
import json
import sys
import time

import torch
import torch.nn.functional as F
from torch_geometric.nn import GCNConv


class Gcn(torch.nn.Module):
    def __init__(self, nodes, hidden, out):
        super().__init__()
        self.layers = torch.nn.ModuleList([GCNConv(nodes, hidden), GCNConv(hidden, hidden), GCNConv(hidden, out)])

    def forward(self, x, edge_index, edge_weight):
        for i, layer in enumerate(self.layers):
            x = layer(x, edge_index, edge_weight)
            if i < len(self.layers) - 1:
                x = F.relu(x)
        return x


def pair_tensors(pairs):
    p = torch.tensor(pairs, dtype=torch.float64)
    return p[:, 0].long(), p[:, 1].long(), p[:, 2].float(), p[:, 3].float()


def loss_of(embeddings, pairs, temperature):
    a, b, target, weight = pairs
    unit = embeddings / embeddings.norm(dim=1, keepdim=True).clamp_min(1e-8)
    logits = (unit[a] * unit[b]).sum(dim=1) * temperature
    bce = -(target * F.logsigmoid(logits) + (1 - target) * F.logsigmoid(-logits))
    return (bce * weight).sum() / weight.sum()


def main(inputs_path, threads):
    torch.set_num_threads(threads)
    data = json.load(open(inputs_path))
    params, n = data["params"], data["nodes"]
    torch.manual_seed(params["seed"])
    edges = torch.tensor([[e[0], e[1]] for e in data["edges"]], dtype=torch.long).t()
    weights = torch.tensor([e[2] for e in data["edges"]], dtype=torch.float)
    features = torch.eye(n)
    model = Gcn(n, params["hidden_dim"], params["embedding_dim"])
    optimizer = torch.optim.Adam(model.parameters(), lr=params["learning_rate"])
    pairs = pair_tensors(data["train_pairs"])
    start = time.perf_counter()
    for _ in range(params["epochs"]):
        optimizer.zero_grad()
        loss = loss_of(model(features, edges, weights), pairs, params["temperature"])
        loss.backward()
        optimizer.step()
    seconds = time.perf_counter() - start
    with torch.no_grad():
        embeddings = model(features, edges, weights)
    print(json.dumps({"seconds": seconds, "ms_per_epoch": seconds * 1e3 / params["epochs"], "epochs": params["epochs"],
                      "final_loss": float(loss), "embeddings": embeddings.tolist(),
                      "versions": {"torch": torch.__version__, "torch_geometric": __import__("torch_geometric").__version__}}))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 2)
