"""The training losses of rag6d (models/losses.h): InfoNCE over query/key pairs (raw dot products,
the positive is class 0, negatives shared by an image's queries), the mask loss (L1 on the
sigmoid, or BCE on the logits) and the optional retrieval loss (train.retrieval_weight)."""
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


def retrieval_loss(respc, keys, f_i, f_pn, obj_ids, samples, crop):
    """The cross-attention's logits of each positive pixel's F_i cell over the KB points, against
    the KB point nearest to the pixel's ground-truth coordinate; mean over heads, pixels, images."""
    B, C, h, w = f_i.shape
    total = 0
    for b in range(B):
        s = samples[b]
        y, x = s["pixels"] // crop, s["pixels"] % crop
        cells = (y * h // crop) * w + x * w // crop
        pixels = f_i[b].reshape(C, h * w).t().index_select(0, cells)
        logits = respc.retrieval_logits(pixels.unsqueeze(0), f_pn[b:b + 1])[0]  # (heads, n, N_p)
        target = keys.nearest_kb_points(obj_ids[b], s["positive_coords"])
        heads = logits.shape[0]
        total = total + F.cross_entropy(logits.reshape(heads * len(cells), -1), target.repeat(heads))
    return total / B


def mask_loss(mask_logits, masks, kind="l1"):
    """masks in {0, 1}: the visible mask, or the whole silhouette with model.whole_mask."""
    if kind == "l1":
        return (torch.sigmoid(mask_logits) - masks).abs().mean()
    if kind == "bce":
        return F.binary_cross_entropy_with_logits(mask_logits, masks)
    raise ValueError(f"mask loss {kind!r} is not 'l1' or 'bce'")
