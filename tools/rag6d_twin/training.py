"""One training step as rag6d's trainer runs it (train/trainer.cpp): warm-up lr, forward, InfoNCE +
mask_weight * mask loss, backward, Adam (torch.optim.Adam has rag6d's update rule, nn/optim.h)."""
import torch

from rag6d_twin.losses import infonce_loss, mask_loss


def trainable_parameters(model):
    """(name, parameter) in rag6d's order (registration order, as Module::parameters())."""
    return [(n, p) for n, p in model.named_parameters() if p.requires_grad]


def make_adam(model, lr):
    return torch.optim.Adam([p for _, p in trainable_parameters(model)], lr=lr, betas=(0.9, 0.999), eps=1e-8)


def warmup_constant_factor(step, warmup_steps):
    """lr = base_lr * min(1, (step + 1) / warmup_steps); constant when warmup_steps <= 0."""
    return 1.0 if warmup_steps <= 0 else min(1.0, (step + 1) / warmup_steps)


def compute_losses(model, batch, train):
    """batch: {images, masks, obj_ids, samples}; train: the run config's "train" section (or the
    keys key_noise, mask_weight, mask_loss). -> (total, infonce, mask, queries, mask_logits)."""
    queries, mask_logits = model(batch["images"], batch["obj_ids"])
    infonce = infonce_loss(queries, model.keys, batch["obj_ids"], batch["samples"], train.get("key_noise", 0.0))
    mask = mask_loss(mask_logits, batch["masks"], train.get("mask_loss", "l1"))
    return infonce + train.get("mask_weight", 1.0) * mask, infonce, mask, queries, mask_logits


def train_step(model, adam, batch, train, step, base_lr):
    """One optimizer step at `step` (0-based, for the warm-up); returns the losses."""
    for group in adam.param_groups:
        group["lr"] = base_lr * warmup_constant_factor(step, train.get("warmup_steps", 0))
    adam.zero_grad(set_to_none=True)
    losses = compute_losses(model, batch, train)
    losses[0].backward()
    grad_clip = train.get("grad_clip", 0)
    if grad_clip > 0:
        torch.nn.utils.clip_grad_norm_([p for _, p in trainable_parameters(model)], grad_clip)
    adam.step()
    return losses
