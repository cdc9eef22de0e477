"""The training losses of rag6d (models/losses.h): InfoNCE over query/key pairs (raw dot products,
the positive is class 0, negatives shared by an image's queries) and the mask loss (L1 on the
sigmoid, or BCE on the logits)."""
import torch
import torch.nn.functional as F


def infonce_loss(queries, keys, obj_ids, samples, key_noise=0.0, generator=None):
    """queries (B, E, H, W); samples[b] = {pixels (n_pos,) flat indices, positive_coords (n_pos, 3),
    negative_coords (n_neg, 3)}; mean over the batch of each image's mean cross-entropy."""
    def noisy(c):
        return c + key_noise * torch.randn(c.shape, generator=generator, dtype=c.dtype) if key_noise > 0 else c

    B, E = queries.shape[:2]
    total = 0
    for b in range(B):
        s = samples[b]
        q = queries[b].reshape(E, -1).t().index_select(0, s["pixels"])
        k_pos = keys(obj_ids[b], noisy(s["positive_coords"]))
        k_neg = keys(obj_ids[b], noisy(s["negative_coords"]))
        logits = torch.cat([(q * k_pos).sum(1, keepdim=True), q @ k_neg.t()], 1)
        total = total + F.cross_entropy(logits, torch.zeros(len(q), dtype=torch.long))
    return total / B


def mask_loss(mask_logits, masks, kind="l1"):
    """masks in {0, 1}: the visible mask, or the whole silhouette with model.whole_mask."""
    if kind == "l1":
        return (torch.sigmoid(mask_logits) - masks).abs().mean()
    if kind == "bce":
        return F.binary_cross_entropy_with_logits(mask_logits, masks)
    raise ValueError(f"mask loss {kind!r} is not 'l1' or 'bce'")
