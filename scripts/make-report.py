#!/usr/bin/env python3
"""Writes RUN_DIR/report.md and RUN_DIR/figures/*.png from the outputs of scripts/run-experiment.sh.

Usage: make-report.py RUN_DIR [--output RUN_DIR/report.md]. Reads the evaluation (evaluate_policy), closed-loop
(rollout_policy), checkpoint (train_policy) and timing (pose_benchmark) files of one run folder. Every input is
optional except one eval_<conditioning>.csv; a missing one is named in the report instead of its rows.
Exit status: 0 written; 2 an input is malformed (the message names file and line) or no eval_*.csv exists.
"""
import argparse
import csv
import datetime
import json
import math
import os
import sys
from pathlib import Path

import numpy as np
import yaml

FRAME_WIDTH = 1920  # pixels of the equirectangular frame every px value is measured in
CONDITIONINGS = ("keypoints", "plotted", "raw")
STYLES = ("teacher", "musician", "music_teacher")
# keypoints_ddpm: the keypoints diffusion policy sampled by plain DDPM (the sampler ablation, per style).
ROLLOUT_POLICIES = ("keypoints", "keypoints_ddpm", "plotted", "keypoints_mse", "random_chunk", "constant_velocity")
LEARNED_KEYPOINTS = ("keypoints", "keypoints_ddpm")  # the rollouts compared with the MSE model and the controls
SPLITS = (("", "training"), ("_heldout", "held-out"))  # rollout file suffix, label
HORIZONS = ("0.5s", "1.0s")
HORIZON_METRICS = ("ade", "fde", "mean_ade", "mean_fde", "best_ade", "best_fde", "apd")
EVAL_HEADER = ["policy", "conditioning", "metric", "mean", "low", "high", "count", "network_calls", "ms_median"]
ROLLOUT_HEADER = ["policy", "who", "metric", "state", "mean", "low", "high", "count"]
TIMING_HEADER = ["stage", "median_ms", "p95_ms", "note"]
MODES_HEADER = ["policy", "metric", "mean", "low", "high", "count"]
MODE_METRICS = (("coverage", "modes reached (share of 4)"), ("right_hand_share", "right-hand share"),
                ("between_share", "samples between modes"))
SAMPLES_HEADER_START = ["frame", "block", "policy", "ms", "next_frame"]
# Stages between the camera frame and the observation, per conditioning (stage names of timing.csv).
PREPROCESSING = {"raw": ("decode", "resize"), "plotted": ("decode", "pose", "plot"), "keypoints": ("decode", "pose")}
RIGHT_WRIST = 4  # BODY_25 index
STRIP_SECONDS = 30.0
# The paper's published numbers, set beside ours (Table I's units are not stated; they look like px / width).
PAPER_TABLE1 = {"teacher": {"raw": 0.0112, "plotted": 0.0101}, "musician": {"raw": 0.0406, "plotted": 0.0186},
                "music_teacher": {"raw": 0.0128, "plotted": 0.0064}}
PAPER_TABLE2 = {"teacher": (1.71, 3.24, 176.67), "musician": (2.11, 3.45, 91.24),
                "music_teacher": (3.18, 5.52, 114.21)}
PAPER_TABLE3 = {"teacher": {"raw": 857.9, "plotted": 927.4}, "musician": {"raw": 589.5, "plotted": 646.0},
                "music_teacher": {"raw": 534.3, "plotted": 635.1}}
BY = "run by scripts/run-experiment.sh"
NO_ROLLOUTS = ["No `rollout_*.csv`: skipped.", ""]

class InputError(Exception):
    """A malformed or unusable input; the message names the file (and the line, for CSV)."""

def parse_number(text, path, line, column, required):
    """One CSV cell as a float. An empty cell is None where allowed: Table II statistics carry no interval."""
    if text.strip() == "":
        if required:
            raise InputError(f"{path}, line {line}: column '{column}' is empty")
        return None
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{path}, line {line}: column '{column}' is not a number: {text!r}") from None

def read_csv(path, header, numeric, optional=(), header_is_prefix=False):
    """Rows of a CSV file as dicts, after checking its header and that the numeric columns hold numbers."""
    with open(path, newline="") as stream:
        reader = csv.reader(stream)
        first = next(reader, None) or []
        if (first[:len(header)] if header_is_prefix else first) != header:
            wanted = "a header beginning" if header_is_prefix else "the header"
            raise InputError(f"{path}, line 1: expected {wanted} {','.join(header)}, found {','.join(first)!r}")
        absent = [column for column in numeric if column not in first]
        if absent:
            raise InputError(f"{path}, line 1: no column {', '.join(absent)}")
        rows = []
        for fields in reader:
            if not any(field.strip() for field in fields):
                continue  # a trailing blank line is harmless
            if len(fields) != len(first):
                raise InputError(f"{path}, line {reader.line_num}: {len(fields)} fields, the header has {len(first)}")
            row = dict(zip(first, fields))
            for column in numeric:
                row[column] = parse_number(row[column], path, reader.line_num, column, column not in optional)
            rows.append(row)
    return rows

def read_eval(path):
    """{(policy, metric): row} of an evaluate_policy CSV; dict order keeps the file's policy order."""
    return {(r["policy"], r["metric"]): r for r in read_csv(path, EVAL_HEADER, EVAL_HEADER[3:])}

def read_rollout(path):
    """{(who, metric, state): row} of a rollout_policy CSV (whole-session statistics have no interval)."""
    rows = read_csv(path, ROLLOUT_HEADER, ROLLOUT_HEADER[4:], optional=("low", "high"))
    return {(r["who"], r["metric"], r["state"]): r for r in rows}

def read_modes(path):
    """{(policy, metric): row} of an evaluate_modes CSV (mode coverage at invitations)."""
    return {(r["policy"], r["metric"]): r for r in read_csv(path, MODES_HEADER, MODES_HEADER[2:])}

# The per-sample metrics the findings compare pairwise (the same rows for every policy).
PAIRED_METRICS = ("best_fde@1.0s", "mean_fde@1.0s")

def read_samples(path):
    """{policy: {column: array}} of an evaluate_policy per-sample CSV: the decision wall times ('ms'), the
    rows' frame and time block, and the PAIRED_METRICS, in the file's row order."""
    columns = ("frame", "block", "ms") + PAIRED_METRICS
    table = {}
    for row in read_csv(path, SAMPLES_HEADER_START, columns, header_is_prefix=True):
        policy = table.setdefault(row["policy"], {c: [] for c in columns})
        for c in columns:
            policy[c].append(row[c])
    return {p: {c: np.array(v) for c, v in cols.items()} for p, cols in table.items()}

def paired_difference(samples, a, b, metric, resamples=2000, seed=0):
    """Mean of a - b over the rows both policies were scored on, with a 95% block-bootstrap interval that
    redraws whole time blocks (the same resampling for both policies, so a row's difficulty cancels out);
    None where either policy or the metric is absent."""
    if a not in samples or b not in samples:
        return None
    rows_b = {frame: k for k, frame in enumerate(samples[b]["frame"])}
    pairs = [(k, rows_b[f]) for k, f in enumerate(samples[a]["frame"]) if f in rows_b]
    diff = np.array([samples[a][metric][i] - samples[b][metric][j] for i, j in pairs])
    blocks = np.array([samples[a]["block"][i] for i, _ in pairs])
    keep = np.isfinite(diff)
    diff, blocks = diff[keep], blocks[keep]
    if diff.size == 0:
        return None
    ids = np.unique(blocks)
    members = [np.flatnonzero(blocks == i) for i in ids]
    rng = np.random.default_rng(seed)
    means = [diff[np.concatenate([members[i] for i in rng.integers(0, len(ids), len(ids))])].mean()
             for _ in range(resamples)]
    return {"mean": float(diff.mean()), "low": float(np.percentile(means, 2.5)),
            "high": float(np.percentile(means, 97.5)), "count": int(diff.size)}

def read_timing(path):
    """{stage: row} of the pose_benchmark timing CSV."""
    return {row["stage"]: row for row in read_csv(path, TIMING_HEADER, ("median_ms", "p95_ms"))}

def read_yaml(path):
    """A YAML mapping; a parse error is an InputError naming the file."""
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except yaml.YAMLError as error:
        raise InputError(f"{path}: not valid YAML: {error}") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a YAML mapping")
    return data

def optional_input(run_dir, relative, reader, missing, purpose):
    """reader(file) if RUN_DIR/relative exists; otherwise None, noting what the report goes without."""
    if (run_dir / relative).is_file():
        return reader(run_dir / relative)
    if missing is not None:
        missing.append(f"`{relative}` ({purpose})")
    return None

def present(pairs):
    """{key: value} of the (key, value) pairs whose input was there (absent inputs read as None)."""
    return {key: value for key, value in pairs if value is not None}

def load_rollouts(run_dir, missing):
    """The closed-loop CSVs: the main run's (both splits) and each style's held-out ones."""
    # The runner rolls out part 1's three policies on the held-out session; other main-run rollouts (the
    # training session's participants, the controls) are read where a run made them, unnoted otherwise.
    expected = {(p, "_heldout") for p in ("keypoints", "plotted", "keypoints_mse")}
    found = [dict(run="main", policy=p, split=split, rows=optional_input(
        run_dir, f"rollout_{p}{suffix}.csv", read_rollout, missing if (p, suffix) in expected else None,
        "closed loop"))
        for p in ROLLOUT_POLICIES for suffix, split in SPLITS]
    # Not every policy is rolled out per style, so an absent per-style rollout goes unnoted.
    found += [dict(run=s, policy=p, split="held-out", rows=optional_input(
        run_dir, f"styles/{s}/rollout_{p}_heldout.csv", read_rollout, None, ""))
        for s in STYLES for p in ROLLOUT_POLICIES]
    return [rollout for rollout in found if rollout["rows"] is not None]

def load_run(run_dir):
    """Everything the report uses, as one dict; 'missing' lists the absent optional inputs."""
    missing = []
    run = {"missing": missing}
    for key, suffix, reader, purpose in (("evals", "", read_eval, "its Table I and horizon rows"),
                                         ("evals_gt", "_gt", read_eval, "clean ground-truth column of Table I"),
                                         ("samples", "_samples", read_samples, "decision times of Table III")):
        run[key] = present((c, optional_input(run_dir, f"eval_{c}{suffix}.csv", reader, missing, purpose))
                           for c in CONDITIONINGS)
    run["style_evals"] = present((s, optional_input(run_dir, f"styles/{s}/eval.csv", read_eval, missing,
                                                    "per-style offline rows")) for s in STYLES)
    run["ablation_evals"] = present((s, optional_input(run_dir, f"styles/{s}/eval_ddpm.csv", read_eval, None, ""))
                                    for s in STYLES)
    run["ablation_modes"] = present((s, optional_input(run_dir, f"styles/{s}/modes_ddpm.csv", read_modes, None, ""))
                                    for s in STYLES)
    run["style_samples"] = present((s, optional_input(run_dir, f"styles/{s}/eval_samples.csv", read_samples, None,
                                                      "")) for s in STYLES)
    # The shuffled-observation control (evaluation.shuffled_observations), where the run made it.
    run["shuffled_evals"] = present((s, optional_input(run_dir, f"styles/{s}/eval_shuffled.csv", read_eval, None,
                                                       "")) for s in STYLES)
    run["shuffled_samples"] = present((s, optional_input(run_dir, f"styles/{s}/eval_shuffled_samples.csv",
                                                         read_samples, None, "")) for s in STYLES)
    run["style_modes"] = present((s, optional_input(run_dir, f"styles/{s}/modes.csv", read_modes, missing,
                                                    "mode coverage at invitations")) for s in STYLES)
    run["rollouts"] = load_rollouts(run_dir, missing)
    run["checkpoints"] = {p.parent.name: read_yaml(p) for p in sorted(run_dir.glob("policy_*/checkpoint.yaml"))}
    if not run["checkpoints"]:
        missing.append("`policy_*/checkpoint.yaml` (training time, steps and denoiser calls of Table III)")
    # The per-style checkpoints, for their loss probes (training.validation_rows).
    run["style_checkpoints"] = {f"{s}/{p.parent.name}": read_yaml(p) for s in STYLES
                                for p in sorted((run_dir / "styles" / s).glob("policy_*/checkpoint.yaml"))}
    run["timing"] = optional_input(run_dir, "timing.csv", read_timing, missing, "pre-processing time of Table III")
    run["sessions"] = present((name, optional_input(run_dir, f"{name}/session.yaml", read_yaml, missing,
                                                    "what was run")) for name in ("session", "session_heldout"))
    # The per-style runs' sessions, where that run made them (not every run folder has styles/).
    run["sessions"].update(present(
        (f"styles/{s}/{n}", optional_input(run_dir, f"styles/{s}/{n}/session.yaml", read_yaml, None, ""))
        for s in STYLES
        for n in [p.parent.name for p in sorted((run_dir / "styles" / s).glob("session_train*/session.yaml"))]
        + ["session_heldout", "session_validation"]))
    main_session = run["sessions"].get("session", {})  # its style picks the paper's column
    run["style"] = main_session.get("style") or nested(main_session, "simulator.style")
    return run

def nested(mapping, dotted, default=None):
    """mapping['a']['b'] for 'a.b', or default where a level is absent."""
    for key in dotted.split("."):
        mapping = mapping.get(key) if isinstance(mapping, dict) else None
    return default if mapping is None else mapping

def fmt(row, digits=2, scale=1.0):
    """A row's 'mean [low, high]' (scaled, e.g. px -> fraction of the width); just the mean without interval."""
    if row is None or row.get("mean") is None:
        return "–"
    text = f"{row['mean'] * scale:.{digits}f}"
    if row.get("low") is not None and row.get("high") is not None:
        text += f" [{row['low'] * scale:.{digits}f}, {row['high'] * scale:.{digits}f}]"
    return text

def number(value, digits=1):
    """A plain number, or a dash where it is unknown."""
    return "–" if value is None else f"{value:.{digits}f}"

def table(header, rows):
    """Markdown table lines."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    return lines + ["| " + " | ".join(str(cell) for cell in row) + " |" for row in rows] + [""]

def policies(evaluation):
    """The policies of an evaluation, in file order."""
    return list(dict.fromkeys(policy for policy, _ in evaluation))

def learned_policy(evaluation, kind):
    """The first policy of the given kind ('diffusion' or 'mse') in an evaluation, or None."""
    return next((p for p in policies(evaluation) if p.startswith(kind + ":")), None)

def preprocessing_ms(timing, cond, column):
    """Sum of the conditioning's pre-processing stages in timing.csv, or None where a stage is absent.

    The stages run one after another, so their sum is what a frame waits for; summing medians (p95s)
    approximates the pipeline's median (p95)."""
    if timing is None or any(stage not in timing for stage in PREPROCESSING[cond]):
        return None
    return sum(timing[stage][column] for stage in PREPROCESSING[cond])

def plus(a, b):
    """a + b, unknown where either is unknown."""
    return None if a is None or b is None else a + b

def frame_latency(run, cond, policy):
    """Decision and per-frame times (ms) of one policy; decisions from the samples CSV, else the eval CSV."""
    times = run["samples"].get(cond, {}).get(policy, {}).get("ms")
    if times is not None and len(times):
        decision = {"median": float(np.median(times)), "p95": float(np.percentile(times, 95)),
                    "mean": float(np.mean(times))}
    else:
        ms = next((r["ms_median"] for (p, _), r in run["evals"].get(cond, {}).items() if p == policy), None)
        decision = {"median": ms, "p95": None, "mean": ms}  # the eval CSV gives only the median
    steps = nested(run["checkpoints"].get(policy.split(":", 1)[-1], {}), "observation_spec.execute_steps")
    pre = preprocessing_ms(run["timing"], cond, "median_ms")
    # Only one frame in execute_steps runs a decision; the others only pre-process: the amortised mean.
    amortised = None if not steps or decision["mean"] is None else decision["mean"] / steps
    return {"decision": decision, "execute_steps": steps, "pre_median": pre, "per_frame_mean": plus(pre, amortised),
            "frame_median": plus(pre, decision["median"]),
            "frame_p95": plus(preprocessing_ms(run["timing"], cond, "p95_ms"), decision["p95"])}

def denoiser_calls(checkpoint):
    """Network calls per decision implied by the checkpoint's sampler (as the C++ sampler counts them)."""
    model = checkpoint.get("model", {})
    if model.get("kind") == "mse":
        return 1
    steps, extra, ddim = model.get("diffusion_steps"), model.get("extra_steps", 0), model.get("ddim_steps")
    calls = {"diffusion_x": plus(steps, extra), "ddpm": steps, "ddim": plus(ddim, extra)}
    calls = calls.get(model.get("sampler", "diffusion_x"))
    # Classifier-free guidance calls the network on the null observation as well, at every step.
    guided = model.get("guidance_scale", 1) not in (1, 1.0)
    return 2 * calls if guided and calls is not None else calls

def cpu_model():
    """The CPU model named by /proc/cpuinfo (Linux), or 'unknown CPU'."""
    info = Path("/proc/cpuinfo")
    lines = info.read_text().splitlines() if info.is_file() else []
    return next((line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")), "unknown CPU")

def section_header(run, run_dir):
    """What was run, where and when, and which inputs are missing."""
    lines = [f"# Experiment report: `{run_dir}`", "",
             f"Made {datetime.datetime.now():%Y-%m-%d %H:%M} by scripts/make-report.py on {cpu_model()}, "
             f"{os.cpu_count()} cores (the machine that made this report; the timings are those of the machine "
             "that ran scripts/run-experiment.sh).", ""]
    rows = []
    for name, session in run["sessions"].items():
        sim = session.get("simulator", {})
        rows.append([f"`{name}`", session.get("style", sim.get("style", "?")), number(sim.get("duration_s")),
                     session.get("frame_count", "?"), number(session.get("fps", sim.get("fps")), 2),
                     session.get("seed", sim.get("seed", "?")), session.get("facilitator_id", "?")])
    if rows:
        lines += table(["session", "style", "duration (s)", "frames", "fps", "seed", "facilitator id"], rows)
    styles = ", ".join(run["style_evals"]) or "none"
    lines += [f"Conditionings evaluated: {', '.join(run['evals']) or 'none'}. Per-style runs (`styles/`): {styles}.", ""]
    if run["missing"]:
        lines += ["## Missing inputs (their rows are skipped)", ""] + [f"- {item}" for item in run["missing"]] + [""]
    return lines

def table1_rows(evaluation, gt, paper):
    """Per policy: next-frame MPJPE in px and px/width, against the estimator and the clean ground truth."""
    rows = []
    for policy in policies(evaluation):
        est, truth = evaluation.get((policy, "next_frame")), (gt or {}).get((policy, "next_frame"))
        beside = number(paper, 4) if paper is not None and policy.startswith("diffusion:") else ""
        rows.append([policy] + [f(x) for x in (est, truth) for f in (fmt, lambda r: fmt(r, 4, 1 / FRAME_WIDTH))]
                    + [beside])
    return rows

def section_table1(run):
    """The paper's Table I measure per conditioning (and per style), beside its published values."""
    lines = ["## Table I analogue: next-frame MPJPE", "",
             f"From evaluate_policy ({BY}); px of the 1920x960 frame and as a fraction of its width (px/1920), "
             "mean [95% block-bootstrap interval] over held-out time blocks.", ""]
    style = run["style"]
    sources = [(f"eval_{c}.csv", c, e, run["evals_gt"].get(c), style) for c, e in run["evals"].items()]
    sources += [(f"styles/{s}/eval.csv", "keypoints", e, None, s) for s, e in run["style_evals"].items()]
    for name, cond, evaluation, gt, source_style in sources:
        lines += [f"### `{name}` ({cond})", ""]
        lines += table(["policy", "MPJPE px (estimator)", "/ width (estimator)", "MPJPE px (clean GT)",
                        "/ width (clean GT)", f"paper Table I ({source_style or '?'})"],
                       table1_rows(evaluation, gt, PAPER_TABLE1.get(source_style, {}).get(cond)))
    lines += ["Paper Table I (units not stated; they look like fractions of the width):", ""]
    return lines + table(["style", "raw", "plotted"], [[s, v["raw"], v["plotted"]] for s, v in PAPER_TABLE1.items()])

def section_horizon(run):
    """ADE/FDE of one sample, the mean and the best of K, and diversity, per horizon and policy."""
    lines = ["## Error against horizon", "",
             f"From evaluate_policy ({BY}); px. ade/fde: one sample; mean_: mean of K samples; best_: best of K; "
             "apd: average pairwise distance of the K samples (diversity).", ""]
    sources = [("eval_keypoints.csv", run["evals"].get("keypoints"))]
    sources += [(f"styles/{style}/eval.csv", data) for style, data in run["style_evals"].items()]
    for name, evaluation in (source for source in sources if source[1] is not None):
        for h in HORIZONS:
            rows = [[p] + [fmt(evaluation.get((p, f"{m}@{h}"))) for m in HORIZON_METRICS] for p in policies(evaluation)]
            lines += [f"### `{name}`, {h}", ""] + table(["policy"] + [f"{m}@{h}" for m in HORIZON_METRICS], rows)
    return lines

def stat(rollout, who, metric, state="all"):
    """One statistic (row) of a rollout CSV, or None."""
    return rollout["rows"].get((who, metric, state))

def ratio(robot, human):
    """robot / human of one statistic, or None where either is unknown."""
    return None if robot is None or human is None or not human["mean"] else robot["mean"] / human["mean"]

def section_table2(run):
    """Right-wrist displacement statistics of the generated facilitator beside the human's and the paper's."""
    lines = ["## Table II analogue: right-wrist displacement (px/frame)", "",
             f"From rollout_policy ({BY}); whole-session statistics, no interval. training = the training "
             "session's participants; held-out = a session of another seed. human = the human facilitator's "
             "estimator keypoints (what the policy was trained on, with the estimator's jitter); truth = the "
             "same facilitator's clean simulated pose, the like of the robot's generated one (a command "
             "without estimator noise). still = the share of frames in which the wrist moved less than 0.3 px "
             "(at rest; kStillPxPerFrame in core/session/displacement_stats.h).", ""]
    rows = []
    percent = lambda x: "–" if x is None else f"{100 * x:.0f}%"  # noqa: E731
    for r in run["rollouts"]:
        robot, human, truth = ([stat(r, who, f"wrist_{s}") for s in ("mean", "std", "range")]
                               for who in ("robot", "human", "human_gt"))
        shares = [ratio(robot[i], ref[i]) for ref in (human, truth) for i in (0, 1)]
        # Older rollout CSVs have no still share: a dash.
        still = [stat(r, who, "wrist_still_share") for who in ("robot", "human_gt")]
        rows.append([r["run"], r["policy"], r["split"]] + [fmt(x) for x in robot + human + truth]
                    + [percent(x) for x in shares] + [percent(x and x["mean"]) for x in still])
    header = ["run", "policy", "split", "robot mean", "robot std", "robot range", "human mean", "human std",
              "human range", "truth mean", "truth std", "truth range", "robot mean / human", "robot std / human",
              "robot mean / truth", "robot std / truth", "robot still", "truth still"]
    lines += table(header, rows) if rows else NO_ROLLOUTS
    return lines + ["Paper Table II (human facilitators):", ""] + table(
        ["style", "mean", "std", "range"], [[s, *v] for s, v in PAPER_TABLE2.items()])

def section_distribution(run):
    """Wasserstein-1 distance of the wrist displacement distribution to the human's, beside standing still."""
    lines = ["## Wrist displacement distribution: Wasserstein-1 to the human's (px/frame)", "",
             f"From rollout_policy ({BY}); mean [95% interval over 1 s blocks]; lower is closer. W1 is to the "
             "human's estimator keypoints, \"to truth\" to their clean simulated motion.", ""]
    rows = [[r["run"], r["policy"], r["split"], state] +
            [fmt(stat(r, who, metric, state), 3) for metric in ("wrist_w1", "wrist_w1_gt") for who in
             ("robot", "no_motion")]
            for r in run["rollouts"] for state in ("all", "speaking", "silence")]
    header = ["run", "policy", "split", "state", "robot W1", "no_motion W1", "robot W1 to truth",
              "no_motion W1 to truth"]
    return lines + (table(header, rows) if rows else NO_ROLLOUTS)

CONTINGENCY_WHOS = ("robot", "human", "no_motion")

def contingency_stats(run, *keys):
    """(rollout, [first key's stat of each of CONTINGENCY_WHOS], [second key's], ...) for every rollout that has
    any; each key is (metric, state)."""
    out = []
    for r in run["rollouts"]:
        found = [[stat(r, who, *key) for who in CONTINGENCY_WHOS] for key in keys]
        if any(x is not None for stats in found for x in stats):
            out.append((r, *found))
    return out

def count_of(stats):
    """The count of the first statistic present, or '–'."""
    return next((int(x["count"]) for x in stats if x is not None), "–")

def section_contingency(run):
    """Whether the head turns toward the participant who has just taken the floor."""
    lines = ["## Contingency: head toward the new speaker at turn onsets", "",
             f"From rollout_policy ({BY}); angle = mean absolute angle (deg) between the head direction and the "
             "new speaker over the first second of each turn (lower is better); share = share of turns on which "
             "the head was turned to the new speaker's side (higher is better, but a head held turned to one side "
             "or wandering at random scores about half); approach = how far the head turned toward the new "
             "speaker over that second, deg (its pan over the last 0.15 s minus that over the first, + toward the "
             "speaker's side; 0 for a still head, 0 on average for one that moves at random; higher is better); "
             "specific = that approach minus the same head's toward the other participants (a head that only "
             "swings away from the previous speaker scores 0; higher is better).", ""]
    rows = [[r["run"], r["policy"], r["split"], count_of(angle + share)] + [fmt(x, 1) for x in angle] +
            [fmt(x) for x in share] + [fmt(x, 1) for x in approach + specific]
            for r, angle, share, approach, specific in contingency_stats(
                run, ("head_angle_deg", "turn_onset"), ("head_toward_share", "turn_onset"),
                ("head_approach_deg", "turn_onset"), ("head_speaker_minus_decoy_deg", "turn_onset"))]
    header = ["run", "policy", "split", "turns"] + [f"{what} {who}" for what in
                                                    ("angle", "share", "approach", "specific")
                                                    for who in CONTINGENCY_WHOS]
    return lines + (table(header, rows) if rows else NO_ROLLOUTS)

def section_invitation_reach(run):
    """Whether the closed-loop robot reaches toward a quiet candidate where the session's facilitator invited."""
    lines = ["## Contingency: reach toward the invited candidates", "",
             f"From rollout_policy ({BY}); at each invitation of the session's (unseen) facilitator, whether a "
             "wrist moved at least 1.5% of the image width within 1.5 s, to the side of one of the two quietest "
             "participants (share of invitations, higher is better); beside it the share of control moments "
             "(1.5 s windows at least 1.5 s away from any invitation) at which it reached at all (a policy that "
             "follows the invitations reaches more at them than there); lift = toward - control, the two sets of "
             "windows resampled independently (above 0 with its interval: reaches that follow the invitations).",
             ""]
    lift_whos = ("robot", "human")
    rows = [[r["run"], r["policy"], r["split"], count_of(toward), count_of(control)] + [fmt(x) for x in toward] +
            [fmt(x) for x in control] + [fmt(stat(r, who, "invite_reach_lift", "invitation")) for who in lift_whos]
            for r, toward, control in contingency_stats(run, ("invite_toward_share", "invitation"),
                                                        ("reach_share", "control"))]
    header = ["run", "policy", "split", "invitations", "control moments"] + \
        [f"{what} {who}" for what in ("toward", "control") for who in CONTINGENCY_WHOS] + \
        [f"lift {who}" for who in lift_whos]
    return lines + (table(header, rows) if rows else NO_ROLLOUTS)

def section_modes(run):
    """Mode coverage at invitations (evaluate_modes): K samples against the four counterfactual futures."""
    lines = ["## Mode coverage at invitations", "",
             f"From evaluate_modes ({BY}): at each invitation of simulated held-out sessions (invitation rate "
             "raised), the four counterfactual futures (which of the two quietest candidates, which hand) are "
             "simulated; each policy's K samples on the observation before it are assigned to the nearest mode "
             "when inside half the distance to the next mode, else counted between modes.", ""]
    rows = []
    for style, modes in run["style_modes"].items():
        for policy in dict.fromkeys(key[0] for key in modes):
            cells = [modes.get((policy, metric)) for metric, _ in MODE_METRICS]
            count = next((int(c["count"]) for c in cells if c is not None), "–")
            rows.append([style, policy, count] + [fmt(c) for c in cells])
    header = ["style", "policy", "invitations"] + [label for _, label in MODE_METRICS]
    return lines + (table(header, rows) if rows else ["No `styles/*/modes.csv`: skipped.", ""])

SHUFFLED_METRICS = ("next_frame", "fde@1.0s", "mean_fde@1.0s", "best_fde@1.0s")

def section_shuffled(run):
    """Each learned policy on its own observation against another moment's, on the same rows and futures."""
    lines = ["## Does the policy use what it sees? Own observation against another moment's", "",
             f"From evaluate_policy ({BY}) with `evaluation.shuffled_observations=true`: every row is shown the "
             "observation of the row half the held-out rows away (another time block) and scored against its own "
             "future. A policy that uses what it sees is worse shuffled; paired = shuffled minus own on the same "
             "rows (95% block bootstrap).", ""]
    rows = []
    for style, shuffled in run["shuffled_evals"].items():
        own = run["style_evals"].get(style, {})
        samples = {**run["style_samples"].get(style, {}), **run["shuffled_samples"].get(style, {})}
        for kind in ("diffusion", "mse"):
            policy = learned_policy(own, kind)
            if policy is None or ("shuffled:" + policy, "next_frame") not in shuffled:
                continue
            cells = [f"{fmt(own.get((policy, m)))} / {fmt(shuffled.get(('shuffled:' + policy, m)))}"
                     for m in SHUFFLED_METRICS]
            paired = [paired_difference(samples, "shuffled:" + policy, policy, m) for m in PAIRED_METRICS]
            rows.append([style, policy] + cells + [fmt(d) for d in paired])
    header = (["style", "policy"] + [f"{m} own / shuffled" for m in SHUFFLED_METRICS]
              + [f"paired {m}" for m in PAIRED_METRICS])
    return lines + (table(header, rows) if rows else ["No `styles/*/eval_shuffled.csv`: skipped.", ""])

def section_loss_probe(run):
    """The training loss on held-out rows beside the same loss on training rows, per epoch (the overfit gap)."""
    lines = ["## Does the model fit what it will not see again? The loss on held-out and training rows", "",
             f"From train_policy's checkpoint.yaml ({BY}): after every epoch the training loss of the saved weights "
             "(eval mode, the same noise and lags drawn every epoch) on up to `training.validation_rows` rows of "
             "the validation session (`--held-out-dataset`; a session no table scores) and on as many training "
             "rows. A held-out loss that rises while the training loss falls is overfitting; the epoch of the "
             "lowest held-out loss is where to stop, and the one served where `training.best_epoch` is set "
             "(`styles.best_epoch`).", ""]
    rows = []
    for name, checkpoint in run["style_checkpoints"].items():
        probes = nested(checkpoint, "training.validation") or []
        if not probes:
            continue
        last = probes[-1]
        best = min(probes, key=lambda probe: probe["held_out"])
        mean_head = nested(checkpoint, "model.mean_residual")
        served = nested(checkpoint, "training.best_epoch")
        rows.append([name, last["epoch"], f"{last['held_out']:.4f}", f"{last['training']:.4f}",
                     f"{last['held_out'] - last['training']:+.4f}", f"{best['epoch']} ({best['held_out']:.4f})",
                     f"{served['epoch']} ({served['of']})" if served else f"{last['epoch']} (the last)",
                     f"{last['held_out_mean_head']:.4f} / {last['training_mean_head']:.4f}" if mean_head else "–"])
    header = ["style/policy", "epoch", "held-out loss", "training loss", "gap", "lowest held-out at epoch",
              "served epoch", "mean head held-out / training"]
    return lines + (table(header, rows) if rows else ["No checkpoint with a loss probe: skipped.", ""])

ABLATION_METRICS = ("next_frame", "fde@1.0s", "mean_fde@1.0s", "best_fde@1.0s", "apd@1.0s")

def section_sampler_ablation(run):
    """The same checkpoints sampled with Diffusion-X (T = 50, M = 8) and with plain DDPM (M = 0)."""
    lines = ["## Sampler ablation: Diffusion-X (M = 8) against DDPM (M = 0)", "",
             f"From evaluate_policy and evaluate_modes ({BY}) with `evaluation.sampler=ddpm`: the per-style "
             "keypoints diffusion policy, same checkpoint, same held-out rows and invitations. Its closed loop "
             "with DDPM (rollout_policy --sampler ddpm) is the policy `keypoints_ddpm` of the closed-loop tables.",
             ""]
    rows = []
    for style, ddpm in run["ablation_evals"].items():
        x = run["style_evals"].get(style, {})
        modes_x, modes_d = run["style_modes"].get(style, {}), run["ablation_modes"].get(style, {})
        for label, evaluation, modes in (("Diffusion-X M=8", x, modes_x), ("DDPM M=0", ddpm, modes_d)):
            policy = learned_policy(evaluation, "diffusion")
            if policy is None:
                continue
            cells = [fmt(evaluation.get((policy, m))) for m in ABLATION_METRICS]
            cells += [fmt(modes.get((policy, m))) for m in ("coverage", "between_share")]
            rows.append([style, label] + cells)
    header = ["style", "sampler"] + list(ABLATION_METRICS) + ["modes reached", "between modes"]
    return lines + (table(header, rows) if rows else ["No `styles/*/eval_ddpm.csv`: skipped.", ""])

def modes_findings(style, modes):
    """Coverage of the diffusion policy against the MSE model and the random-chunk control."""
    learned = next((p for p, m in modes if p.startswith("diffusion:") and m == "coverage"), None)
    if learned is None:
        return []
    found = []
    for other in [p for p, m in modes if m == "coverage" and (p.startswith("mse:") or p == "random_chunk")]:
        line = compare(f"{style} modes reached: {learned}", modes[(learned, "coverage")], other,
                       modes[(other, "coverage")])
        if line:
            found.append(f"- {line}")
    return found

def section_table3(run):
    """Time from the raw frame to the action, training time and denoiser calls, per conditioning."""
    style = run["style"]
    lines = ["## Table III analogue: processing and training time", "",
             f"Decision times from evaluate_policy's per-sample CSV, pre-processing from pose_benchmark (timing.csv), "
             f"training from train_policy's checkpoint.yaml ({BY}). Per frame = decode + (raw: resize; plotted: "
             "pose + plot; keypoints: pose) + the decision, stage medians (p95s) summed. A decision runs once per "
             "execute_steps frames: 'deciding frame' is the latency of the frame that decides, 'mean per frame' "
             "spreads the mean decision time over execute_steps frames.", ""]
    rows = []
    for cond, evaluation in run["evals"].items():
        for policy in filter(None, (learned_policy(evaluation, "diffusion"), learned_policy(evaluation, "mse"))):
            t = frame_latency(run, cond, policy)
            checkpoint = run["checkpoints"].get(policy.split(":", 1)[1], {})
            paper = PAPER_TABLE3.get(style, {}).get(cond) if policy.startswith("diffusion:") else None
            rows.append([cond, policy, number(t["decision"]["median"]), number(t["decision"]["p95"]),
                         number(t["pre_median"]), number(t["frame_median"]), number(t["frame_p95"]),
                         t["execute_steps"] or "–", number(t["per_frame_mean"]),
                         number(nested(checkpoint, "training.seconds")), nested(checkpoint, "training.steps", "–"),
                         (checkpoint and denoiser_calls(checkpoint)) or "–", number(paper)])
    lines += table(["conditioning", "policy", "decision ms (median)", "decision ms (p95)", "pre-processing ms",
                    "deciding frame ms (median)", "deciding frame ms (p95)", "execute_steps", "mean per frame ms",
                    "training s", "training steps", "denoiser calls / decision", f"paper A100 ms ({style or '?'})"],
                   rows)
    return lines + ["Paper Table III (A100, ms per frame):", ""] + table(
        ["style", "raw", "plotted"], [[s, v["raw"], v["plotted"]] for s, v in PAPER_TABLE3.items()])

def compare(name_a, a, name_b, b, digits=2):
    """'a vs b: lower/higher, intervals apart/overlap', or None where either side is absent."""
    if a is None or b is None:
        return None
    direction = "lower" if a["mean"] < b["mean"] else "higher" if a["mean"] > b["mean"] else "equal"
    if None in (a["low"], a["high"], b["low"], b["high"]):
        verdict = "no interval"
    else:
        verdict = "intervals overlap" if a["low"] <= b["high"] and b["low"] <= a["high"] else "intervals apart"
    return f"{name_a} {fmt(a, digits)} vs {name_b} {fmt(b, digits)}: {direction}, {verdict}"

def paired_verdict(samples, a, b, metric):
    """'; paired difference d [low, high]: ...' from the per-sample rows, or '' without them."""
    d = paired_difference(samples or {}, a, b, metric)
    if d is None:
        return ""
    verdict = "a lower" if d["high"] < 0 else "a higher" if d["low"] > 0 else "no difference shown"
    return f"; paired difference (a - b) {fmt(d)}: {verdict}"

def offline_findings(name, evaluation, samples=None):
    """Diffusion against the regression model and the baselines on the held-out blocks, per policy and, where
    the per-sample rows are there, as a paired difference on the same rows."""
    diffusion = learned_policy(evaluation, "diffusion")
    if diffusion is None:
        return []
    pairs = [("best_fde@1.0s", other) for other in filter(None, (learned_policy(evaluation, "mse"), "random_chunk"))]
    pairs.append(("mean_fde@1.0s", "no_motion"))
    found = []
    for metric, other in pairs:
        line = compare(f"{diffusion} {metric}", evaluation.get((diffusion, metric)), other,
                       evaluation.get((other, metric)))
        if line:
            found.append(line + paired_verdict(samples, diffusion, other, metric))
    return [f"- `{name}`: {line}" for line in found]

def within_20_percent(robot, human, what, name="human"):
    """Whether the robot's Table II statistic is within 20% of the human's (`name`: whose)."""
    share = ratio(robot, human)
    if share is None:
        return None
    verdict = "within 20%" if abs(share - 1) <= 0.2 else "not within 20%"
    return f"wrist {what} {robot['mean']:.2f} vs {name} {human['mean']:.2f} ({100 * share:.0f}%): {verdict}"

def rollout_findings(r, by_key):
    """One rollout's comparisons: distribution distance, Table II closeness, and (keypoints) head contingency."""
    w1 = stat(r, "robot", "wrist_w1")
    found = [compare("wrist_w1 robot", w1, "no_motion", stat(r, "no_motion", "wrist_w1"), 3)]
    partner = lambda policy: by_key.get((r["run"], policy, r["split"]))  # noqa: E731  (same run and split)
    if r["policy"] in LEARNED_KEYPOINTS and partner("keypoints_mse"):
        found.append(compare("wrist_w1 robot", w1, "keypoints_mse rollout", stat(partner("keypoints_mse"),
                                                                                  "robot", "wrist_w1"), 3))
    found += [within_20_percent(stat(r, "robot", f"wrist_{s}"), stat(r, who, f"wrist_{s}"), s, name)
              for who, name in (("human", "human"), ("human_gt", "truth")) for s in ("mean", "std")]
    w1_gt = stat(r, "robot", "wrist_w1_gt")
    found.append(compare("wrist_w1_gt robot", w1_gt, "no_motion", stat(r, "no_motion", "wrist_w1_gt"), 3))
    if r["policy"] in LEARNED_KEYPOINTS and partner("keypoints_mse"):
        found.append(compare("wrist_w1_gt robot", w1_gt, "keypoints_mse rollout",
                             stat(partner("keypoints_mse"), "robot", "wrist_w1_gt"), 3))
    if r["policy"] in LEARNED_KEYPOINTS:
        for metric, state in (("head_toward_share", "turn_onset"), ("head_approach_deg", "turn_onset"),
                              ("head_speaker_minus_decoy_deg", "turn_onset"),
                              ("invite_toward_share", "invitation"),
                              ("invite_reach_lift", "invitation")):
            found += against_controls(r, partner, metric, state)
    return [f"- {r['policy']} rollout ({r['run']}, {r['split']}): {line}" for line in found if line]

def against_controls(r, partner, metric, state):
    """A contingency statistic of rollout r's robot against no motion on the same session and against the
    constant-velocity and random-chunk rollouts of the same run and split (none where r lacks it)."""
    mine = stat(r, "robot", metric, state)
    if mine is None:
        return []
    return [compare(metric, mine, "no_motion", stat(r, "no_motion", metric, state))] + \
        [compare(metric, mine, f"{other} rollout", stat(partner(other), "robot", metric, state))
         for other in ("constant_velocity", "random_chunk") if partner(other)]

def section_findings(run):
    """What the numbers say, computed from the tables above."""
    found = [line for cond, e in run["evals"].items()
             for line in offline_findings(f"eval_{cond}.csv", e, run["samples"].get(cond))]
    found += [line for s, e in run["style_evals"].items()
              for line in offline_findings(f"styles/{s}/eval.csv", e, run["style_samples"].get(s))]
    by_key = {(r["run"], r["policy"], r["split"]): r for r in run["rollouts"]}
    found += [line for r in run["rollouts"] for line in rollout_findings(r, by_key)]
    found += [line for s, m in run["style_modes"].items() for line in modes_findings(s, m)]
    lines = ["## What the numbers say", "",
             "Computed from the tables above: which side is lower, and whether the 95% intervals overlap "
             "(overlapping intervals: no difference shown).", ""]
    return lines + (found or ["Nothing to compare: the inputs for these comparisons are missing."]) + [""]

def figure_time_vs_mpjpe(run, plt):
    """The paper's Fig. 3: deciding-frame latency against next-frame MPJPE, one point per conditioning."""
    points = []
    for cond, evaluation in run["evals"].items():
        policy = learned_policy(evaluation, "diffusion")
        times = frame_latency(run, cond, policy) if policy else {"frame_median": None, "decision": {}}
        # Without timing.csv the deciding frame's latency is unknown; its decision time is the best we have.
        latency = times["frame_median"] if times["frame_median"] is not None else times["decision"].get("median")
        if latency is not None and (policy, "next_frame") in evaluation:
            points.append((cond, latency, evaluation[(policy, "next_frame")]))
    if not points:
        return None
    figure, axis = plt.subplots(figsize=(6, 4))
    for cond, latency, row in points:
        axis.errorbar([latency], [row["mean"]], yerr=[[row["mean"] - row["low"]], [row["high"] - row["mean"]]],
                      fmt="o", capsize=4)
        axis.annotate(cond, (latency, row["mean"]), textcoords="offset points", xytext=(6, 6))
    baseline = next((e[("no_motion", "next_frame")] for e in run["evals"].values() if ("no_motion", "next_frame") in e),
                    None)
    if baseline:
        axis.axhline(baseline["mean"], linestyle="--", color="gray", label="no_motion")
        axis.legend()
    pre = "" if run["timing"] else " (no timing.csv: decision only)"
    axis.set(xlabel=f"time per frame, deciding frame (ms){pre}", ylabel="next-frame MPJPE (px)",
             title="Diffusion policy per conditioning")
    return figure

def figure_error_vs_horizon(run, plt):
    """ADE and FDE against horizon per policy: one sample solid, best of K dashed."""
    # Part 1's keypoints evaluation, else the first style's (a run of part 2 only).
    evaluation = (run["evals"].get("keypoints") or next(iter(run["evals"].values()), None)
                  or next(iter(run["style_evals"].values()), None))
    if evaluation is None:
        return None
    seconds = [float(h.rstrip("s")) for h in HORIZONS]
    figure, axes = plt.subplots(1, 2, figsize=(11, 4))
    for axis, error in zip(axes, ("ade", "fde")):
        for index, policy in enumerate(policies(evaluation)):
            for prefix, line in (("", "-"), ("best_", "--")):
                rows = [evaluation.get((policy, f"{prefix}{error}@{h}")) for h in HORIZONS]
                if None in rows:
                    continue
                means = np.array([row["mean"] for row in rows])
                spread = [means - [row["low"] for row in rows], [row["high"] for row in rows] - means]
                axis.errorbar(seconds, means, yerr=spread, linestyle=line, marker="o", capsize=3,
                              color=f"C{index % 10}", label=policy + (" best of K" if prefix else ""))
        axis.set(xlabel="horizon (s)", ylabel=f"{error.upper()} (px)", xticks=seconds)
    axes[1].legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.02, 1))  # outside: many policies
    figure.tight_layout()
    return figure

def facilitator_wrist(frame, facilitator_id):
    """(x, y) of the facilitator's right wrist in one OpenPose-like frame; NaN where missing (confidence 0)."""
    for person in frame.get("people", []):
        if (person.get("person_id") or [None])[0] == facilitator_id:
            points = person.get("pose_keypoints_2d", [])
            if len(points) >= 3 * RIGHT_WRIST + 3 and points[3 * RIGHT_WRIST + 2] > 0:
                return points[3 * RIGHT_WRIST], points[3 * RIGHT_WRIST + 1]
    return math.nan, math.nan

def read_wrist_track(folder):
    """(frame indices, seconds, Nx2 wrist positions) of a session folder's facilitator, or None if absent."""
    files = sorted((folder / "keypoints").glob("frame_*_keypoints.json"))
    if not files or not (folder / "session.yaml").is_file():
        return None
    info = read_yaml(folder / "session.yaml")
    indices, wrists = [], []
    for path in files:
        try:
            frame = json.loads(path.read_text())
        except ValueError as error:
            raise InputError(f"{path}: not valid JSON: {error}") from None
        if not isinstance(frame, dict):
            raise InputError(f"{path}: expected a JSON object with a 'people' list")
        indices.append(int(path.name.split("_")[1]))
        wrists.append(facilitator_wrist(frame, info.get("facilitator_id", 0)))
    indices = np.array(indices)
    return indices, indices / float(info.get("fps", 30.0)), np.array(wrists, dtype=float)

def displacements(indices, wrists):
    """Per-frame wrist displacement (px) between consecutive frames where both are detected."""
    step = np.hypot(*np.diff(wrists, axis=0).T)
    return step[(np.diff(indices) == 1) & np.isfinite(step)]

def figure_motion_strip(run_dir, plt):
    """Right-wrist x and y over the first 30 s, human vs generated facilitator, and displacement histograms."""
    # Part 1's held-out session, else the first style's (a run of part 2 only).
    folder = next((f for f in [run_dir] + [run_dir / "styles" / style for style in STYLES]
                   if (f / "rollout_keypoints_heldout").is_dir()), run_dir)
    where = "" if folder == run_dir else f"styles/{folder.name}/"
    tracks = {f"human ({where}session_heldout)": read_wrist_track(folder / "session_heldout"),
              f"generated ({where}rollout_keypoints_heldout)": read_wrist_track(folder / "rollout_keypoints_heldout")}
    tracks = {name: track for name, track in tracks.items() if track is not None}
    if not tracks:
        return None
    steps = {name: displacements(frames, wrists) for name, (frames, _, wrists) in tracks.items()}
    # Shared bins up to the 99th percentile: a few estimator outliers (100+ px) would squash the rest into one bin.
    pooled = np.concatenate(list(steps.values()))
    bins = np.linspace(0.0, max(float(np.percentile(pooled, 99)) if len(pooled) else 1.0, 1e-3), 41)
    figure, axes = plt.subplots(3, 1, figsize=(10, 9))
    for index, (name, (frames, seconds, wrists)) in enumerate(tracks.items()):
        shown = seconds < STRIP_SECONDS
        for axis, column in zip(axes[:2], (0, 1)):
            axis.plot(seconds[shown], wrists[shown, column], color=f"C{index}", label=name, linewidth=1)
        axes[2].hist(steps[name], bins=bins, density=True, alpha=0.5, color=f"C{index}", label=name)
    axes[0].set(ylabel="right wrist x (px)")
    axes[1].set(ylabel="right wrist y (px)", xlabel=f"time (s), first {STRIP_SECONDS:.0f} s")
    axes[2].set(xlabel="per-frame displacement (px/frame), whole session, up to the 99th percentile",
                ylabel="density")
    for axis in axes:
        axis.legend(fontsize="small")
    figure.tight_layout()
    return figure

def make_figures(run, run_dir, report_dir):
    """Draw every figure its inputs allow; returns report lines linking each one or saying what it lacks."""
    try:
        import matplotlib
        matplotlib.use("Agg")  # no display on the experiment machines
        import matplotlib.pyplot as plt
    except ImportError:
        return ["## Figures", "", "Skipped: matplotlib is not installed (Debian: python3-matplotlib).", ""]
    folder = run_dir / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    lines = ["## Figures", ""]
    drawings = (("fig3_time_vs_mpjpe.png", "Time per frame against next-frame MPJPE (the paper's Fig. 3)",
                 lambda: figure_time_vs_mpjpe(run, plt)),
                ("error_vs_horizon.png", "ADE/FDE against horizon", lambda: figure_error_vs_horizon(run, plt)),
                ("motion_strip.png", "Right wrist, human vs generated facilitator (session_heldout/ and "
                 "rollout_keypoints_heldout/ keypoints; part 1's, else the first style's)",
                 lambda: figure_motion_strip(run_dir, plt)))
    for name, title, draw in drawings:
        figure = draw()
        if figure is None:
            lines += [f"{title}: skipped, its inputs are missing.", ""]
            continue
        write_atomic(folder / name, lambda tmp: figure.savefig(tmp, format="png", dpi=100, bbox_inches="tight"))
        plt.close(figure)
        lines += [f"![{title}]({os.path.relpath(folder / name, report_dir)})", ""]
    return lines

def write_atomic(path, write):
    """write(name.tmp) in the same folder, then rename: a reader never sees half a file, a crash leaves the old."""
    temporary = path.with_name(path.name + ".tmp")
    write(temporary)
    os.replace(temporary, path)

def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path, help="the run folder of scripts/run-experiment.sh")
    parser.add_argument("--output", type=Path, help="the report to write (default RUN_DIR/report.md)")
    args = parser.parse_args(argv)
    output = args.output or args.run_dir / "report.md"
    try:
        run = load_run(args.run_dir)
        if not run["evals"] and not run["style_evals"]:
            # A run of part 2 only (parts: [styles]) has no eval_<conditioning>.csv but its styles' evals.
            raise InputError(f"{args.run_dir}: no eval_<conditioning>.csv ({', '.join(CONDITIONINGS)}) and no "
                             "styles/<style>/eval.csv: nothing to report")
        lines = section_header(run, args.run_dir)
        for section in (section_table1, section_horizon, section_table2, section_distribution, section_contingency,
                        section_invitation_reach, section_modes, section_shuffled, section_sampler_ablation, section_loss_probe,
                        section_table3,
                        section_findings):
            lines += section(run)
        # The report is written last, so a malformed session JSON (read for the figures) leaves no report.
        lines += make_figures(run, args.run_dir, output.parent.resolve())
    except InputError as error:
        print(f"make-report.py: {error}", file=sys.stderr)
        return 2
    output.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(output, lambda temporary: temporary.write_text("\n".join(lines)))
    print(f"make-report.py: wrote {output}")
    return 0

if __name__ == "__main__":
    sys.exit(main())
