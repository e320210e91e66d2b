#!/usr/bin/env python3
"""Probes whether the discussion state that times an invitation is visible in the participants' keypoints.

Usage: probe-visible-state.py --train DATASET.h5 [...] --test DATASET.h5 [...] [--history-s 3] [--seed 0]
       [--turn-window-s A B]

The facilitator invites a quiet participant after a silence (docs/simulator.md); a policy can only time that
reach if the silence can be told from what the camera shows. This probe asks the question directly, apart
from any diffusion training: from the participants' estimator keypoints over the last --history-s seconds
(the facilitator left out, as on a robot), a logistic regression and a one-hidden-layer network are trained
on the --train datasets to tell three labels of each frame, read from the sessions' speaking timelines:
  silence       nobody has the floor;
  late_silence  a silence at least 2 s old (the simulated facilitator invites at 3 s);
  invite_soon   an invitation of the session's facilitator begins within the next 1 s;
  speaker_left  the participant who holds the floor sits to the facilitator's left (the side its head
                turns to), against the right; scored only on frames where a participant off straight
                across holds the floor (the head's cue, docs/experiment.md, "Contingency paired");
                with --turn-window-s A B only from A to B s into each turn, where the head must turn.
Printed per label and test dataset: the positives' share and the area under the ROC curve (0.5: the label
is not visible to this probe; 1: fully) with a 95% interval from a block bootstrap over 10 s blocks.
A low AUC says the probe found nothing, not that nothing is there; a high one says a policy could see it.
Datasets are build_dataset's HDF5 files (one row a frame, the sessions' folders in their attributes).
Exit status: 0 printed; 2 an input is missing or malformed.
"""
import argparse
import sys
from pathlib import Path

import h5py
import numpy as np
import yaml

# OpenPose BODY_25: nose, neck, shoulders, wrists, eyes, ears: the head's direction and the hands' motion.
JOINTS = [0, 1, 2, 5, 4, 7, 15, 16, 17, 18]
PARTICIPANT_ROLE = 1
LABELS = ("silence", "late_silence", "invite_soon", "speaker_left")
MIN_BEARING_RAD = 0.26  # a speaker within 15 degrees of straight across has no side (head_contingency.h)
LATE_SILENCE_S = 2.0
INVITE_WITHIN_S = 1.0
BLOCK_S = 10.0


class InputError(Exception):
    pass


def read_timeline(folder):
    """(turns as [start, end) pairs, invitation times) of one session folder's session.yaml."""
    path = Path(folder) / "session.yaml"
    if not path.is_file():
        raise InputError(f"{path}: missing (each dataset row's session must be a session folder)")
    with open(path) as f:
        session = yaml.safe_load(f)
    turns = [(float(t["start_s"]), float(t["end_s"])) for t in session.get("speaking_timeline") or []]
    invites = [float(i["time_s"]) for i in session.get("invitations") or []]
    return sorted(turns), sorted(invites)


def read_speaker_sides(folder):
    """[(start, end, side)] of the participants' turns of one session folder: side +1 where the speaker sits to
    the facilitator's left (bearing above MIN_BEARING_RAD), -1 to its right, 0 straight across; [] without
    seats or a facilitator seat."""
    with open(Path(folder) / "session.yaml") as f:
        session = yaml.safe_load(f)
    seats = {int(seat["id"]): float(seat["azimuth"]) for seat in session.get("seats") or []}
    facilitator = session.get("facilitator_id")
    if facilitator is None or int(facilitator) not in seats:
        return []
    out = []
    for t in session.get("speaking_timeline") or []:
        speaker = int(t["speaker"])
        if speaker == int(facilitator) or speaker not in seats:
            continue
        d = np.remainder(seats[speaker] - seats[int(facilitator)] + np.pi, 2 * np.pi) - np.pi
        bearing = np.sign(d) * (np.pi - abs(d)) / 2  # the inscribed angle, as seatBearing
        side = 0 if abs(bearing) < MIN_BEARING_RAD else int(np.sign(bearing))
        out.append((float(t["start_s"]), float(t["end_s"]), side))
    return out


def speaker_left_label(times, sides, window=None):
    """1.0 where a participant to the left holds the floor, 0.0 to the right, nan elsewhere (not scored). With
    `window` (a, b), only the frames from a to b seconds after each turn's start are scored."""
    label = np.full(len(times), np.nan)
    for start, end, side in sides:
        if side:
            first, last = (start, end) if window is None else (start + window[0], min(end, start + window[1]))
            label[(times >= first) & (times < last)] = 1.0 if side > 0 else 0.0
    return label


def frame_labels(times, turns, invites):
    """{label: bool array} at `times` (s) from one session's turns and invitations."""
    silence = np.ones(len(times), bool)
    last_end = np.zeros(len(times))  # a session opens in silence, as if a turn had ended at 0
    for start, end in turns:
        silence &= ~((times >= start) & (times < end))
        last_end = np.where(times >= end, end, last_end)
    soon = np.zeros(len(times), bool)
    for t in invites:
        soon |= (times <= t) & (t < times + INVITE_WITHIN_S)
    return {"silence": silence, "late_silence": silence & (times - last_end >= LATE_SILENCE_S),
            "invite_soon": soon}


def seam_offset(x, origin, width):
    """x - origin across the 360 degree seam, in (-width/2, width/2]."""
    return (x - origin + width / 2) % width - width / 2


def person_features(keypoints, width, scale):
    """Each participant's chosen joints relative to their own neck, with confidences: (frames, people * J * 3)."""
    neck = keypoints[:, :, 1:2, :]
    xy = keypoints[:, :, JOINTS, :2].copy()
    xy[..., 0] = seam_offset(xy[..., 0], neck[..., 0], width)
    xy[..., 1] = xy[..., 1] - neck[..., 1]
    conf = keypoints[:, :, JOINTS, 2:3]
    seen = (conf > 0.05) & (neck[..., 2:3] > 0.05)
    xy = np.where(seen, xy / scale, 0.0)
    return np.concatenate([xy, seen.astype(float)], axis=-1).reshape(len(keypoints), -1)


def read_dataset(path, history_s, stride, turn_window=None):
    """(features, {label: array}, block id per row) of one dataset, participants only, in seat order; the
    features are the frames of the last `history_s` seconds, `stride` frames apart. `turn_window`: as
    speaker_left_label's window."""
    if not Path(path).is_file():
        raise InputError(f"{path}: missing")
    with h5py.File(path, "r") as f:
        for name in ("keypoints", "person_id", "person_role", "session"):
            if name not in f:
                raise InputError(f"{path}: no '{name}' dataset (not a build_dataset file?)")
        for name in ("observation_spec", "session_folders"):
            if name not in f.attrs:
                raise InputError(f"{path}: no '{name}' attribute (not a build_dataset file?)")
        keypoints, ids, roles, session = (f[n][:] for n in ("keypoints", "person_id", "person_role", "session"))
        spec = yaml.safe_load(f.attrs["observation_spec"])
        listed = f.attrs["session_folders"]
        listed = listed.decode() if isinstance(listed, bytes) else str(listed)
        folders = [s.strip() for s in listed.strip("[]").split(",")]
    width, fps = float(spec["frame_width"]), float(spec["fps"])
    history_frames = max(1, int(round(history_s * fps / stride)))
    # Slots hold people in person_id order; keep the participants' slots, the same seats in every frame.
    slots = np.where(roles[0] == PARTICIPANT_ROLE)[0]
    if (ids != ids[0]).any() or (roles != roles[0]).any():
        raise InputError(f"{path}: people change slots between rows; the probe needs one seat a slot")
    per_frame = person_features(keypoints[:, slots], width, scale=width / 40)
    features, labels, blocks = [], {k: [] for k in LABELS}, []
    for s in np.unique(session):
        rows = np.where(session == s)[0]
        if s >= len(folders):
            raise InputError(f"{path}: session {s} has no folder in the attributes")
        frames = np.arange(len(rows))
        lags = [np.clip(frames - k * stride, 0, None) for k in range(history_frames)]
        features.append(np.concatenate([per_frame[rows][lag] for lag in lags], axis=1))
        turns, invites = read_timeline(folders[s])
        for k, v in frame_labels(frames / fps, turns, invites).items():
            labels[k].append(v.astype(float))
        labels["speaker_left"].append(speaker_left_label(frames / fps, read_speaker_sides(folders[s]), turn_window))
        blocks.append(s * 100000 + (frames / fps // BLOCK_S).astype(int))
    return np.concatenate(features), {k: np.concatenate(v) for k, v in labels.items()}, np.concatenate(blocks)


def auc(scores, positive):
    """Area under the ROC curve (ties count half); nan where one class is absent."""
    n_pos, n_neg = positive.sum(), (~positive).sum()
    if n_pos == 0 or n_neg == 0:
        return float("nan")
    order = np.argsort(scores, kind="mergesort")
    ranks = np.empty(len(scores))
    sorted_scores = scores[order]
    _, first, counts = np.unique(sorted_scores, return_index=True, return_counts=True)
    average = first + (counts + 1) / 2.0
    ranks[order] = np.repeat(average, counts)
    return float((ranks[positive].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def block_bootstrap_auc(scores, positive, blocks, resamples=1000, seed=0):
    """AUC with a 95% interval, whole blocks redrawn."""
    rng = np.random.default_rng(seed)
    names = np.unique(blocks)
    members = [np.where(blocks == b)[0] for b in names]
    draws = []
    for _ in range(resamples):
        rows = np.concatenate([members[i] for i in rng.integers(0, len(names), len(names))])
        a = auc(scores[rows], positive[rows])
        if not np.isnan(a):
            draws.append(a)
    low, high = np.percentile(draws, [2.5, 97.5]) if draws else (float("nan"),) * 2
    return auc(scores, positive), low, high


def train_classifier(x, y, hidden, seed, epochs=30, batch=256, rate=1e-3, decay=1e-4):
    """A logistic regression (hidden 0) or a one-hidden-layer ReLU network, Adam on the balanced log loss."""
    rng = np.random.default_rng(seed)
    sizes = [x.shape[1]] + ([hidden] if hidden else []) + [1]
    params = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        params += [rng.normal(0, np.sqrt(2.0 / a), (a, b)), np.zeros(b)]
    moments = [[np.zeros_like(p), np.zeros_like(p)] for p in params]
    weight = np.where(y, 0.5 / max(y.mean(), 1e-9), 0.5 / max(1 - y.mean(), 1e-9))  # each class half the loss
    step = 0
    for _ in range(epochs):
        for rows in np.array_split(rng.permutation(len(x)), max(1, len(x) // batch)):
            h, acts = x[rows], [x[rows]]
            for i in range(0, len(params) - 2, 2):
                h = np.maximum(h @ params[i] + params[i + 1], 0)
                acts.append(h)
            logit = (h @ params[-2] + params[-1])[:, 0]
            grad = ((1 / (1 + np.exp(-logit)) - y[rows]) * weight[rows] / len(rows))[:, None]
            grads = [None] * len(params)
            for i in range(len(params) - 2, -1, -2):
                grads[i], grads[i + 1] = acts[i // 2].T @ grad + decay * params[i], grad.sum(0)
                if i:
                    grad = (grad @ params[i].T) * (acts[i // 2] > 0)
            step += 1
            for p, g, m in zip(params, grads, moments):
                m[0] = 0.9 * m[0] + 0.1 * g
                m[1] = 0.999 * m[1] + 0.001 * g * g
                p -= rate * (m[0] / (1 - 0.9 ** step)) / (np.sqrt(m[1] / (1 - 0.999 ** step)) + 1e-8)

    def score(z):
        h = z
        for i in range(0, len(params) - 2, 2):
            h = np.maximum(h @ params[i] + params[i + 1], 0)
        return (h @ params[-2] + params[-1])[:, 0]
    return score


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--train", nargs="+", required=True)
    parser.add_argument("--test", nargs="+", required=True)
    parser.add_argument("--history-s", type=float, default=3.0)
    parser.add_argument("--stride-frames", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--turn-window-s", type=float, nargs=2, metavar=("A", "B"),
                        help="score speaker_left only from A to B s after each turn's start (training and test), "
                             "where a robot must turn: the listeners' cue is still growing there")
    args = parser.parse_args(argv)
    try:
        window = args.turn_window_s
        if window is not None and not 0 <= window[0] < window[1]:
            raise InputError(f"--turn-window-s {window[0]:g} {window[1]:g}: needs 0 <= A < B")
        parts = [read_dataset(p, args.history_s, args.stride_frames, window) for p in args.train]
        tests = [(p, read_dataset(p, args.history_s, args.stride_frames, window)) for p in args.test]
        if len({p[0].shape[1] for p in parts + [t for _, t in tests]}) != 1:
            raise InputError("the datasets differ in people or frame rate: their features do not line up")
        x = np.concatenate([p[0] for p in parts])
        labels = {k: np.concatenate([p[1][k] for p in parts]) for k in LABELS}
    except (InputError, OSError, KeyError, yaml.YAMLError) as e:
        print(f"probe-visible-state: {e}", file=sys.stderr)
        return 2
    mean, std = x.mean(0), x.std(0) + 1e-6
    print(f"{len(x)} training frames, {x.shape[1]} features (the last {args.history_s:g} s, {args.stride_frames} "
          f"frames apart); "
          f"AUC [95% interval over {BLOCK_S:.0f} s blocks]")
    print("| label | test | positives | logistic AUC | network AUC |")
    print("|---|---|---|---|---|")
    for label in LABELS:
        scored = np.isfinite(labels[label])  # speaker_left is scored on some frames only
        y = labels[label][scored]
        if len(np.unique(y)) < 2:
            print(f"| {label} | (training) | {y.mean() if len(y) else float('nan'):.3f} | no two classes to tell "
                  "| |")
            continue
        models = [train_classifier((x[scored] - mean) / std, y, hidden, args.seed) for hidden in (0, 64)]
        for path, (tx, tl, tb) in tests:
            rows = np.isfinite(tl[label])
            positive = tl[label][rows] == 1.0
            cells = []
            for model in models:
                a, low, high = block_bootstrap_auc(model((tx[rows] - mean) / std), positive, tb[rows], seed=args.seed)
                cells.append(f"{a:.2f} [{low:.2f}, {high:.2f}]")
            print(f"| {label} | {path} | {positive.mean() if len(positive) else float('nan'):.3f} | {cells[0]} | "
                  f"{cells[1]} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
