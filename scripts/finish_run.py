#!/usr/bin/env python3
"""Finish a training run: a config whose learning rate falls linearly to 0 over the next MINUTES.

  scripts/finish_run.py CONFIG MINUTES [--steps N] [--out FILE]
  rag6d train --config FILE --resume --minutes MINUTES

A long run trains best at a constant learning rate and then decays it (docs/results.md, session
15: a decay over the last third of a run, from the same checkpoint and at equal time, gave +0.05
real AR_MSSD). The schedule is by steps (docs/configuration.md: the lr falls over the last
train.decay_steps steps before train.steps), so finishing a run in a given time means choosing
those two numbers: N = the run's recent step rate (the fastest of its last three logged stretches of
at least a minute in train.out/log.jsonl: a stretch slowed by a benchmark or a CI run beside it says
little about the run's own core) x MINUTES, less 5 % so that the decay ends inside the time box; train.steps =
the checkpoint's step + N, train.decay_steps = N. --steps N gives N directly.

The new config is written beside CONFIG (default CONFIG_finish.json), so that its relative paths,
the run folder among them, resolve to the same places; run it with --resume. A kill and the same
command again continue the same decay.
"""
import argparse
import json
import os
import struct
import sys
import tempfile

RATE_MARGIN = 0.95      # the decay should end before the time box does
MIN_STRETCH_SECONDS = 60
RECENT_STRETCHES = 3


def fail(message):
    sys.exit(f"finish_run.py: {message}")


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        fail(f"{path}: {e.strerror}")
    except json.JSONDecodeError as e:
        fail(f"{path}: not JSON ({e})")


def checkpoint_step(path):
    """The step recorded in a rag6d checkpoint's safetensors metadata."""
    try:
        with open(path, "rb") as f:
            size = struct.unpack("<Q", f.read(8))[0]
            header = json.loads(f.read(size))
    except OSError as e:
        fail(f"{path}: {e.strerror} (no checkpoint: train the run first)")
    except (struct.error, ValueError) as e:
        fail(f"{path}: not a safetensors file ({e})")
    try:
        return int(header["__metadata__"]["step"])
    except (KeyError, TypeError, ValueError):
        fail(f"{path}: no training step in its metadata (not a rag6d checkpoint)")


def recent_step_rate(log_path):
    """Steps per second: the fastest of the last RECENT_STRETCHES logged stretches of at least
    MIN_STRETCH_SECONDS (a resumed run restarts its clock, so each stretch is one process's run)."""
    stretches, previous = [], None
    try:
        with open(log_path) as f:
            for number, line in enumerate(f, 1):
                try:
                    entry = json.loads(line)
                except json.JSONDecodeError:
                    fail(f"{log_path}: line {number} is not JSON")
                if "seconds" not in entry or "step" not in entry:
                    continue  # the data line each start writes
                if previous is None or entry["seconds"] < previous:
                    stretches.append([])
                stretches[-1].append((entry["step"], entry["seconds"]))
                previous = entry["seconds"]
    except OSError as e:
        fail(f"{log_path}: {e.strerror}")
    rates = []
    for stretch in reversed(stretches):
        (first_step, first_seconds), (last_step, last_seconds) = stretch[0], stretch[-1]
        if last_seconds - first_seconds >= MIN_STRETCH_SECONDS and last_step > first_step:
            rates.append((last_step - first_step) / (last_seconds - first_seconds))
        if len(rates) == RECENT_STRETCHES:
            break
    if rates:
        return max(rates)
    fail(f"{log_path}: no logged stretch of {MIN_STRETCH_SECONDS} s or more to take the step rate from; "
         "pass --steps N")


def write_atomically(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".finish_run.")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("config")
    p.add_argument("minutes", type=float, help="the training time the decay is to fill")
    p.add_argument("--steps", type=int, help="decay over N steps instead of the estimate from the log")
    p.add_argument("--out", help="the new config (default: CONFIG_finish.json beside CONFIG)")
    a = p.parse_args()
    if not a.minutes > 0:
        fail(f"MINUTES must be positive, not {a.minutes:g}")
    if a.steps is not None and a.steps < 1:
        fail(f"--steps must be at least 1, not {a.steps}")

    config = read_json(a.config)
    train = config.get("train")
    if not isinstance(train, dict) or not isinstance(train.get("out"), str):
        fail(f"{a.config}: no train.out (the run folder)")
    base = os.path.dirname(os.path.abspath(a.config))
    run = os.path.join(base, train["out"])
    step = checkpoint_step(os.path.join(run, "checkpoint.safetensors"))
    if a.steps is not None:
        count, how = a.steps, "as given"
    else:
        rate = recent_step_rate(os.path.join(run, "log.jsonl"))
        count = int(rate * a.minutes * 60 * RATE_MARGIN)
        how = (f"{rate:.2f} steps/s, the fastest of the run's last {RECENT_STRETCHES} logged stretches, "
               f"x {a.minutes:g} min x {RATE_MARGIN}")
        if count < 1:
            fail(f"{a.minutes:g} minutes at {rate:.3f} steps/s is less than one step")
    train["steps"] = step + count
    train["decay_steps"] = count

    out = a.out or os.path.splitext(a.config)[0] + "_finish.json"
    if os.path.dirname(os.path.abspath(out)) != base:
        fail(f"{out}: write the new config beside {a.config}, so that its relative paths resolve the same")
    write_atomically(out, json.dumps(config, indent=2) + "\n")
    print(f"{out}: the lr falls linearly to 0 over steps {step}..{step + count} ({count} steps: {how})")
    print(f"run: rag6d train --config {out} --resume --minutes {a.minutes:g}")


if __name__ == "__main__":
    main()
