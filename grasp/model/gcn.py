"""Graph convolution over the knowledge graph with one grasp node per sample (Kipf & Welling 2017).

Every layer is

    H^{l+1} = ReLU( Â H^l W^l + b^l ),        Â = D^{-1/2} (A + I) D^{-1/2},   D_ii = sum_j (A + I)_ij

over the graph G_b = knowledge graph (V nodes, shared) + grasp node g (index V) linked to the
sample's object class node c_b.  Node inputs are ``[text embedding | indicator]`` (D + 1), the
indicator being 1 on the task node t_b and the class node c_b; the grasp node carries the shape
embedding and indicator 1.

The public release builds the block-diagonal graph of B copies.  Here the graph is shared and
only the grasp node and two indicators differ per sample, so :class:`KnowledgeGCN` runs ONE shared
sparse Â_0 (the knowledge graph's own normalised adjacency) on all samples at once and corrects
exactly for the per-sample part.  Adding the edge g - c_b changes the degree of c_b from d_c to
d_c + 1 and adds the grasp row/column; with s = d^{-1/2}, s'_c = (d_c + 1)^{-1/2}, r_b = s'_c / s_c,
s_g = 2^{-1/2}, R_b = diag(1, .., r_b at c_b, .., 1):

    (Â_b H)_{V}  = R_b Â_0 R_b H_V  +  e_{c_b} s'_c s_g H_g        (knowledge-graph rows)
    (Â_b H)_g    = s_g s'_c H_{c_b} + H_g / 2                      (grasp row)

and the first layer shares ``X_0 W`` (embeddings times weights) across the batch, adding the
indicator row of W to two rows per sample.  :func:`replicated_forward` is the straightforward
block-diagonal implementation, kept as the reference the tests compare against.
"""
from __future__ import annotations

import warnings

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F


def normalize_adjacency(a: torch.Tensor) -> torch.Tensor:
    """Â = D^{-1/2} (A + I) D^{-1/2} with D the row sums of A + I (Kipf & Welling, eq. 2).

    ``a`` is a symmetric, non-negative adjacency without self-loops, dense or sparse COO; the
    result has the same layout (sparse COO, coalesced, when the input is sparse).

    Shapes:
        a: (N, N) -> (N, N)
    """
    n = a.shape[0]
    if a.is_sparse:
        a = a.coalesce()
        eye = torch.arange(n, device=a.device)
        idx = torch.cat([a.indices(), torch.stack([eye, eye])], dim=1)  # (2, nnz + N)
        val = torch.cat([a.values(), torch.ones(n, dtype=a.dtype, device=a.device)])  # (nnz + N,)
        at = torch.sparse_coo_tensor(idx, val, (n, n), check_invariants=False).coalesce()
        deg = torch.sparse.sum(at, dim=1).to_dense()  # (N,)
        s = deg.rsqrt()  # (N,)
        i, j = at.indices()
        return torch.sparse_coo_tensor(at.indices(), s[i] * at.values() * s[j], (n, n),
                                       check_invariants=False).coalesce()
    at = a + torch.eye(n, dtype=a.dtype, device=a.device)  # (N, N)
    s = at.sum(1).rsqrt()  # (N,)
    return s[:, None] * at * s[None, :]


def adjacency_matrix(adjacency, edge_weight: str = "binary") -> torch.Tensor:
    """Symmetric (V, V) float32 A from a :class:`kg.adjacency.Adjacency`, no self-loops.

    ``edge_weight="binary"``: 1 per edge (the paper); ``"score"``: the edge's ``edge_score``
    (the larger one when both directions exist).  Self-loops in the export are dropped (Â adds I).
    """
    v = adjacency.num_nodes
    ei = np.asarray(adjacency.edge_index, dtype=np.int64).reshape(2, -1)
    if edge_weight == "binary":
        w = np.ones(ei.shape[1], dtype=np.float32)
    elif edge_weight == "score":
        w = np.asarray(adjacency.edge_score, dtype=np.float32).reshape(-1)
    else:
        from .errors import ConfigError

        raise ConfigError(f"edge_weight must be 'binary' or 'score', not {edge_weight!r}")
    a = np.zeros((v, v), dtype=np.float32)
    np.maximum.at(a, (ei[0], ei[1]), w)
    a = np.maximum(a, a.T)
    np.fill_diagonal(a, 0.0)
    return torch.from_numpy(a)


class KnowledgeGCN(nn.Module):
    """L graph-convolution layers over knowledge graph + one grasp node per sample, batched.

    Args:
        a: (V, V) symmetric adjacency of the knowledge graph (no self-loops), see
           :func:`adjacency_matrix`.
        in_dim: D + 1 (node embedding + indicator).
        hidden: K, the width of every layer.
        layers: L.
        sparse: propagate with a sparse CSR Â_0 (else dense).

    Shapes:
        node_x: (V, D) node text embeddings (shared by the batch)
        grasp_x: (B, D) shape embeddings (grasp nodes)
        task_idx, class_idx: (B,) int64 node indices
        returns: (B, K) grasp-node outputs; with ``all_nodes=True`` (B, V + 1, K), grasp node last
    """

    def __init__(self, a: torch.Tensor, in_dim: int, hidden: int = 128, layers: int = 6,
                 bias: bool = True, sparse: bool = True):
        super().__init__()
        a = a.float()
        v = a.shape[0]
        self.num_nodes, self.in_dim, self.hidden, self.sparse = v, in_dim, hidden, sparse
        deg = a.sum(1) + 1.0  # (V,) degrees of A + I
        self.register_buffer("a", a, persistent=False)  # (V, V) kept for the replicated reference
        self.register_buffer("s", deg.rsqrt(), persistent=False)  # (V,)  d^{-1/2}
        self.register_buffer("s_plus", (deg + 1.0).rsqrt(), persistent=False)  # (V,) (d+1)^{-1/2}
        a_hat = normalize_adjacency(a)  # (V, V)
        if sparse:  # kept as three dense buffers: DDP can broadcast them, .to(device) moves them
            with warnings.catch_warnings():  # "sparse CSR support is in beta"
                warnings.simplefilter("ignore")
                csr = a_hat.to_sparse_csr()
            self.register_buffer("a_crow", csr.crow_indices(), persistent=False)  # (V+1,)
            self.register_buffer("a_col", csr.col_indices(), persistent=False)  # (nnz,)
            self.register_buffer("a_val", csr.values(), persistent=False)  # (nnz,)
        else:
            self.register_buffer("a_dense", a_hat, persistent=False)  # (V, V)
        dims = [in_dim] + [hidden] * layers
        self.weights = nn.ParameterList(
            [nn.Parameter(torch.empty(dims[i], dims[i + 1])) for i in range(layers)])
        self.biases = nn.ParameterList(
            [nn.Parameter(torch.zeros(hidden)) for _ in range(layers)] if bias else [])
        for w in self.weights:
            nn.init.xavier_uniform_(w)  # Glorot, as Kipf & Welling

    @property
    def a_hat(self) -> torch.Tensor:
        """Â_0 of the knowledge graph alone, (V, V), sparse CSR or dense."""
        if not self.sparse:
            return self.a_dense
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return torch.sparse_csr_tensor(self.a_crow, self.a_col, self.a_val,
                                           (self.num_nodes, self.num_nodes), check_invariants=False)

    def _propagate(self, hv: torch.Tensor, hg: torch.Tensor, c: torch.Tensor, rows: torch.Tensor):
        """One Â_b H for the whole batch, node-major layout.

        Shapes:
            hv: (V, B, K) knowledge-graph rows, hg: (B, K) grasp rows, c: (B,) class indices
            returns: (V, B, K), (B, K)
        """
        V, B, K = hv.shape
        r = (self.s_plus[c] / self.s[c]).unsqueeze(-1)  # (B, 1)
        sg_sc = (self.s_plus[c] * 0.5 ** 0.5).unsqueeze(-1)  # (B, 1) s_g s'_c
        scale = torch.ones(V, B, 1, dtype=hv.dtype, device=hv.device)
        scale[c, rows] = r  # R_b on the diagonal
        x = hv * scale  # (V, B, K) R_b H_V
        y = (self.a_hat @ x.reshape(V, B * K)).view(V, B, K)  # (V, B, K) Â_0 R_b H_V, shared matrix
        hc = hv[c, rows]  # (B, K) H_{c_b}
        out_v = y * scale  # (V, B, K) R_b Â_0 R_b H_V
        out_v = out_v.index_put((c, rows), sg_sc * hg, accumulate=True)  # + e_c s'_c s_g H_g
        out_g = sg_sc * hc + 0.5 * hg  # (B, K)
        return out_v, out_g

    def forward(self, node_x: torch.Tensor, grasp_x: torch.Tensor, task_idx: torch.Tensor,
                class_idx: torch.Tensor, all_nodes: bool = False) -> torch.Tensor:
        if torch.is_autocast_enabled(grasp_x.device.type):  # bf16 training (RunConfig.precision): the graph part
            with torch.autocast(grasp_x.device.type, enabled=False):  # stays float32 (index_put wants one dtype)
                return self.forward(node_x.float(), grasp_x.float(), task_idx, class_idx, all_nodes)
        B = grasp_x.shape[0]
        rows = torch.arange(B, device=grasp_x.device)
        w0 = self.weights[0]  # (D+1, K)
        base = node_x @ w0[:-1]  # (V, K)   X_0 W, shared by the batch
        hv = base.unsqueeze(1).expand(-1, B, -1)  # (V, B, K)
        ind = w0[-1].expand(B, -1)  # (B, K)   indicator row of W
        hv = hv.index_put((task_idx, rows), ind, accumulate=True)  # + W_ind on t_b
        hv = hv.index_put((class_idx, rows), ind, accumulate=True)  # + W_ind on c_b
        hg = grasp_x @ w0[:-1] + w0[-1]  # (B, K)  grasp node, indicator 1
        for l in range(len(self.weights)):
            if l > 0:
                hv = hv @ self.weights[l]  # (V, B, K)
                hg = hg @ self.weights[l]  # (B, K)
            hv, hg = self._propagate(hv, hg, class_idx, rows)
            if len(self.biases):
                hv, hg = hv + self.biases[l], hg + self.biases[l]
            hv, hg = F.relu(hv), F.relu(hg)
        if all_nodes:
            return torch.cat([hv.transpose(0, 1), hg.unsqueeze(1)], dim=1)  # (B, V+1, K)
        return hg


class NodeGCN(nn.Module):
    """Kipf-Welling GCN over the knowledge graph alone: ``H^{l+1} = ReLU(Â H^l W^l + b^l)``.

    Used by GCNGrasp's ``fusion="nodes"``: one pass per batch gives every node an embedding of
    its text and its graph neighbourhood (a held-out task is described by the classes it is used
    for and its Is-A / Used-For neighbours), which the evaluator reads for the sample's task and
    class.  Independent of the grasp, so it costs one (V, K) product per layer per step instead of
    one per (grasp, task) pair.

    Shapes:
        node_x: (V, D) -> (V, K)
    """

    def __init__(self, a: torch.Tensor, in_dim: int, hidden: int = 128, layers: int = 2):
        super().__init__()
        self.register_buffer("a_hat", normalize_adjacency(a.float()), persistent=False)  # (V, V) dense
        dims = [in_dim] + [hidden] * layers
        self.layers = nn.ModuleList([nn.Linear(dims[i], dims[i + 1]) for i in range(layers)])

    def forward(self, node_x: torch.Tensor) -> torch.Tensor:
        h = node_x
        for lin in self.layers:
            h = F.relu(self.a_hat @ lin(h))  # (V, K)
        return h


def replicated_forward(gcn: KnowledgeGCN, node_x: torch.Tensor, grasp_x: torch.Tensor,
                       task_idx: torch.Tensor, class_idx: torch.Tensor, all_nodes: bool = False,
                       sparse: bool = True) -> torch.Tensor:
    """Reference: the graph replicated B times as one block-diagonal graph (the release's way).

    Builds the (B(V+1), B(V+1)) adjacency with each copy's grasp node linked to its class node,
    normalises it with :func:`normalize_adjacency`, stacks ``[embedding | indicator]`` inputs and
    runs the same weights layer by layer.  Same shapes as :meth:`KnowledgeGCN.forward`.
    """
    V, B = gcn.num_nodes, grasp_x.shape[0]
    n = V + 1
    a = gcn.a
    ij = a.nonzero().t()  # (2, E2) symmetric edges of one copy
    blocks, vals = [], []
    for b in range(B):
        off = b * n
        g, c = off + V, off + int(class_idx[b])
        extra = torch.tensor([[g, c], [c, g]], device=a.device)  # (2, 2) grasp <-> class
        blocks.append(torch.cat([ij + off, extra], dim=1))
        vals.append(torch.cat([a[ij[0], ij[1]], torch.ones(2, device=a.device)]))
    idx, val = torch.cat(blocks, dim=1), torch.cat(vals)
    big = torch.sparse_coo_tensor(idx, val, (B * n, B * n), check_invariants=False)
    a_hat = normalize_adjacency(big if sparse else big.to_dense())  # (Bn, Bn)

    ind = torch.zeros(B, n, 1, dtype=grasp_x.dtype, device=grasp_x.device)  # (B, n, 1)
    rows = torch.arange(B, device=ind.device)
    ind[rows, task_idx, 0] = 1.0
    ind[rows, class_idx, 0] = 1.0
    ind[:, V, 0] = 1.0
    feats = torch.cat([node_x.unsqueeze(0).expand(B, -1, -1), grasp_x.unsqueeze(1)], dim=1)  # (B, n, D)
    h = torch.cat([feats, ind], dim=-1).reshape(B * n, -1)  # (Bn, D+1)
    for l, w in enumerate(gcn.weights):
        h = a_hat @ (h @ w)  # (Bn, K)
        if len(gcn.biases):
            h = h + gcn.biases[l]
        h = F.relu(h)
    h = h.view(B, n, -1)  # (B, n, K)
    return h if all_nodes else h[:, V]
