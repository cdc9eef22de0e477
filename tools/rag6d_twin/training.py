"""One training step as rag6d's trainer runs it (train/trainer.cpp): warm-up lr, forward, InfoNCE +
mask_weight * mask loss (+ retrieval_weight * retrieval loss), backward, Adam (torch.optim.Adam has
rag6d's update rule, nn/optim.h)."""
import torch

from rag6d_twin.losses import infonce_loss, mask_loss, retrieval_loss


def trainable_parameters(model):
    """(name, parameter) in rag6d's order (registration order, as Module::parameters())."""
    return [(n, p) for n, p in model.named_parameters() if p.requires_grad]


def make_adam(model, lr):
    return torch.optim.Adam([p for _, p in trainable_parameters(model)], lr=lr, betas=(0.9, 0.999), eps=1e-8)


def lr_factor(step, train):
    """Warm-up, constant, then linear decay (train.warmup_steps, steps, decay_steps): the factor
    min(1, (step + 1) / warmup_steps), times max(steps - step, 1) / decay_steps over the last
    decay_steps steps before steps."""
    warmup, decay = train.get("warmup_steps", 0), train.get("decay_steps", 0)
    f = 1.0 if warmup <= 0 else min(1.0, (step + 1) / warmup)
    remaining = train.get("steps", 0) - step
    if decay > 0 and remaining < decay:
        f *= max(remaining, 1) / decay
    return f


def compute_losses(model, batch, train):
    """batch: {images, masks, obj_ids, samples} (+ whole_masks with model.whole_mask); train: the run
    config's "train" section (or the keys key_noise, mask_weight, mask_loss, retrieval_weight). ->
    {total, infonce, mask, whole_mask (None without), retrieval (None without), queries, mask_logits,
    whole_mask_logits}; the whole silhouette's loss is weighted as the visible mask's
    (train/training_run.cpp)."""
    out = model.outputs(batch["images"], batch["obj_ids"])
    queries, mask_logits, whole_mask_logits = out["queries"], out["mask_logits"], out["whole_mask_logits"]
    kind = train.get("mask_loss", "l1")
    infonce = infonce_loss(queries, model.keys, batch["obj_ids"], batch["samples"], train.get("key_noise", 0.0))
    mask = masks = mask_loss(mask_logits, batch["masks"], kind)
    whole_mask = None
    if whole_mask_logits is not None:
        whole_mask = mask_loss(whole_mask_logits, batch["whole_masks"], kind)
        masks = mask + whole_mask
    total = infonce + train.get("mask_weight", 1.0) * masks
    retrieval = None
    if train.get("retrieval_weight", 0) > 0:
        retrieval = retrieval_loss(model.respc, model.keys, out["image_features"], out["point_features"],
                                   batch["obj_ids"], batch["samples"], model.crop)
        total = total + train["retrieval_weight"] * retrieval
    return {"total": total, "infonce": infonce, "mask": mask, "whole_mask": whole_mask, "retrieval": retrieval,
            "queries": queries, "mask_logits": mask_logits, "whole_mask_logits": whole_mask_logits}


def train_step(model, adam, batch, train, step, base_lr):
    """One optimizer step at `step` (0-based, for the lr schedule); returns the losses."""
    for group in adam.param_groups:
        group["lr"] = base_lr * lr_factor(step, train)
    adam.zero_grad(set_to_none=True)
    losses = compute_losses(model, batch, train)
    losses["total"].backward()
    grad_clip = train.get("grad_clip", 0)
    if grad_clip > 0:
        torch.nn.utils.clip_grad_norm_([p for _, p in trainable_parameters(model)], grad_clip)
    adam.step()
    return losses
