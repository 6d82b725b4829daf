"""PointNet++ in torch: FPS, ball query, grouping, the exact rewrites, shapes and FLOPs."""
from __future__ import annotations

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from grasp.model.config import EncoderConfig, GCNGraspConfig, SAConfig
from grasp.model.pointnet2 import (PointNet2Encoder, SetAbstractionMSG, ball_query, encoder_flops,
                                   farthest_point_sample, gather_points, square_distance)


def _fps_numpy(x, k, start=0):
    idx, d = [start], np.full(len(x), np.inf)
    for _ in range(k - 1):
        d = np.minimum(d, ((x - x[idx[-1]]) ** 2).sum(1))
        idx.append(int(d.argmax()))
    return idx


def test_fps_matches_reference_and_is_deterministic():
    g = torch.Generator().manual_seed(0)
    x = torch.rand(3, 200, 3, generator=g)
    idx = farthest_point_sample(x, 20)
    assert idx.shape == (3, 20) and (idx[:, 0] == 0).all()
    for b in range(3):
        assert idx[b].tolist() == _fps_numpy(x[b].numpy().astype(np.float64), 20)
        assert len(set(idx[b].tolist())) == 20
    assert torch.equal(idx, farthest_point_sample(x, 20))


def test_fps_on_a_line_picks_the_ends_first():
    x = torch.zeros(1, 11, 3)
    x[0, :, 0] = torch.arange(11.0)
    assert farthest_point_sample(x, 3)[0].tolist() == [0, 10, 5]
    with pytest.raises(ValueError):
        farthest_point_sample(x, 12)


def test_square_distance():
    g = torch.Generator().manual_seed(0)
    a, b = torch.rand(2, 5, 3, generator=g), torch.rand(2, 7, 3, generator=g)
    torch.testing.assert_close(square_distance(a, b), torch.cdist(a, b) ** 2, atol=1e-5, rtol=1e-5)


def test_ball_query_against_brute_force():
    g = torch.Generator().manual_seed(0)
    x = torch.rand(2, 300, 3, generator=g)
    c = gather_points(x, farthest_point_sample(x, 16))
    radii, ns = (0.1, 0.25), (8, 32)
    out = ball_query(x, c, radii, ns)
    assert [o.shape for o in out] == [(2, 16, 8), (2, 16, 32)]
    d = torch.cdist(c, x)  # (2, 16, 300)
    for o, r, k in zip(out, radii, ns):
        dd = torch.gather(d, 2, o)
        assert (dd <= r + 1e-6).all()  # every neighbour is inside the ball
        assert (dd[..., 0] < 1e-3).all()  # the centroid (or a point within fp error of it) first
        eps = 1e-4  # the matmul form of |a - b|^2 is exact to ~1e-7; ignore points on the boundary
        for b in range(2):
            for s in range(16):
                ds = d[b, s]
                strict = set((ds <= r - eps).nonzero().flatten().tolist())
                loose = set((ds <= r + eps).nonzero().flatten().tolist())
                got = set(o[b, s].tolist())
                if len(loose) <= k:
                    assert strict <= got <= loose  # the whole ball (padded with the nearest)
                else:
                    kth = ds.sort().values[k - 1]
                    assert len(got) == k and ds[list(got)].max() <= kth + eps  # the k nearest


def test_gather_points():
    p = torch.arange(2 * 5 * 3.0).view(2, 5, 3)
    idx = torch.tensor([[[0, 4], [1, 1]], [[3, 2], [0, 0]]])
    out = gather_points(p, idx)
    assert out.shape == (2, 2, 2, 3)
    assert torch.equal(out[1, 0, 0], p[1, 3]) and torch.equal(out[0, 0, 1], p[0, 4])


def _naive_sa(sa: SetAbstractionMSG, xyz, feats):
    """Textbook MSG: group [x_j - c_i, f_j], then Linear -> BN -> ReLU per layer."""
    cidx = farthest_point_sample(xyz, sa.cfg.npoint)
    c = gather_points(xyz, cidx)
    outs = []
    for layers, idx in zip(sa.mlps, ball_query(xyz, c, sa.cfg.radii, sa.cfg.nsample)):
        h = torch.cat([gather_points(xyz, idx) - c.unsqueeze(2), gather_points(feats, idx)], -1)
        for layer in layers:
            shape = h.shape
            h = F.relu(layer.bn(F.linear(h.reshape(-1, shape[-1]), layer.linear.weight))).view(*shape[:-1], -1)
        outs.append(h.amax(2))
    return c, torch.cat(outs, -1)


@pytest.mark.parametrize("training,chunk", [(True, 8192), (False, 8192), (False, 40)])
def test_sa_rewrites_are_exact(training, chunk, monkeypatch):
    import grasp.model.pointnet2 as P

    monkeypatch.setattr(P, "CHUNK_ROWS", chunk)  # 40 rows: chunks of 5 / 2 centroids, ragged end
    torch.manual_seed(0)
    sa = SetAbstractionMSG(SAConfig(16, (0.2, 0.5), (8, 16), ((8, 16), (8, 12))), in_channels=5)
    for m in sa.modules():  # non-trivial BN statistics, so that folding is tested
        if isinstance(m, torch.nn.BatchNorm1d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
            m.weight.data.uniform_(0.5, 1.5)
            m.bias.data.uniform_(-0.2, 0.2)
    sa.train(training)
    xyz, feats = torch.rand(3, 100, 3), torch.randn(3, 100, 5)
    c1, f1 = sa(xyz, feats)
    c2, f2 = _naive_sa(sa, xyz, feats)
    assert f1.shape == (3, 16, 28)
    torch.testing.assert_close(c1, c2)
    torch.testing.assert_close(f1, f2, rtol=1e-4, atol=1e-5)


def _cloud(b, n, g):
    x = torch.rand(b, n, 4, generator=g) * 2 - 1
    x[..., :3] /= x[..., :3].norm(dim=-1, keepdim=True).amax(1, keepdim=True)
    x[..., 3] = 0
    x[:, -7:, 3] = 1
    return x


def test_tiny_encoder_trains_every_parameter():
    cfg = GCNGraspConfig.tiny().encoder
    enc = PointNet2Encoder(cfg, 10)
    x = _cloud(3, cfg.num_points + 7, torch.Generator().manual_seed(0))
    out = enc(x)
    assert out.shape == (3, 10)
    out.square().sum().backward()
    for name, p in enc.named_parameters():
        assert p.grad is not None and p.grad.abs().sum() > 0, name
    enc.eval()
    with torch.inference_mode():
        assert enc(x).shape == (3, 10)


def test_paper_size_encoder_forward_shape():
    cfg = EncoderConfig()
    assert (cfg.sa1.npoint, cfg.sa2.npoint, cfg.sa1.nsample, cfg.sa2.nsample) == (512, 128, (16, 32, 128), (32, 64, 128))
    enc = PointNet2Encoder(cfg, 300).eval()
    x = _cloud(1, 4103, torch.Generator().manual_seed(0))
    with torch.inference_mode():
        xyz, f = enc.sa1(x[..., :3].contiguous(), x[..., 3:].contiguous())
        assert xyz.shape == (1, 512, 3) and f.shape == (1, 512, 320)
        xyz, f = enc.sa2(xyz, f)
        assert xyz.shape == (1, 128, 3) and f.shape == (1, 128, 640)
        out = enc(x)
    assert out.shape == (1, 300) and torch.isfinite(out).all()


def test_flop_count_of_the_paper_size():
    cfg = EncoderConfig()
    textbook = encoder_flops(cfg, 300, precompute=False)
    assert 7.5e9 < textbook < 8.2e9  # "about 8 GFLOP per grasp"
    assert encoder_flops(cfg, 300) < 0.8 * textbook  # the first-layer rewrite saves > 20%
    assert encoder_flops(GCNGraspConfig.cpu().encoder, 384) < textbook / 15
