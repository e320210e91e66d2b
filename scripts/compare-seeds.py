#!/usr/bin/env python3
"""Compares policies trained with several seeds against one policy, on the same held-out rows.

Usage: compare-seeds.py --against SAMPLES.csv:POLICY [--metric best_fde@1.0s] SEED_SAMPLES.csv ...

Each SEED_SAMPLES.csv is an evaluate_policy per-sample CSV (--output P writes P_samples.csv) of one training
seed's checkpoint, scored on the same rows as --against (the same dataset, evaluation.split,
evaluation.max_samples); its learned policy is the one whose name starts with --policy (default
"diffusion:"). Prints, per seed, its mean and the paired difference to the --against policy with a 95% block-
bootstrap interval (whole time blocks redrawn, as in the report); then the same for the mean over the seeds
of each row's error, on the rows every seed was scored on. A seed spread as large as a gap is what a single
seed's interval does not show: training runs are not bit-reproducible (docs/experiment.md).
Exit status: 0 printed; 2 an input is malformed or a policy is missing or ambiguous.
"""
import argparse
import importlib.util
import sys
from pathlib import Path

import numpy as np

_spec = importlib.util.spec_from_file_location("make_report", Path(__file__).with_name("make-report.py"))
report = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(report)


def learned(samples, prefix, path):
    """The one policy of `samples` whose name starts with `prefix`."""
    names = [p for p in samples if p.startswith(prefix)]
    if len(names) != 1:
        raise report.InputError(f"{path}: {len(names)} policies start with {prefix!r} "
                                f"(found {', '.join(samples) or 'none'}); name one with --policy")
    return names[0]


def seed_mean(seeds, metric):
    """{column: array} of the rows every seed has (by frame), `metric` averaged over the seeds."""
    common = set(seeds[0]["frame"])
    for s in seeds[1:]:
        common &= set(s["frame"])
    frames = sorted(common)
    rows = [{f: k for k, f in enumerate(s["frame"])} for s in seeds]
    values = np.array([[s[metric][r[f]] for s, r in zip(seeds, rows)] for f in frames]).reshape(len(frames), -1)
    return {"frame": np.array(frames), "block": np.array([seeds[0]["block"][rows[0][f]] for f in frames]),
            metric: values.mean(axis=1)}


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("seeds", nargs="+", help="per-sample CSVs, one per training seed")
    parser.add_argument("--against", required=True, help="SAMPLES.csv:POLICY, e.g. eval_samples.csv:random_chunk")
    parser.add_argument("--metric", default="best_fde@1.0s", choices=report.PAIRED_METRICS)
    parser.add_argument("--policy", default="diffusion:", help="name prefix of each seed file's learned policy")
    args = parser.parse_args(argv)
    try:
        path, sep, other = args.against.partition(":")
        if not sep or not other:
            raise report.InputError(f"--against {args.against!r}: expected SAMPLES.csv:POLICY")
        baseline = report.read_samples(path)
        if other not in baseline:
            raise report.InputError(f"{path}: no policy {other!r} (found {', '.join(baseline)})")
        seeds = []
        for seed_path in args.seeds:
            samples = report.read_samples(seed_path)
            seeds.append((seed_path, samples[learned(samples, args.policy, seed_path)]))
    except (report.InputError, OSError) as error:
        print(f"compare-seeds.py: {error}", file=sys.stderr)
        return 2
    print(f"{args.metric}, paired against {other} ({path}); 95% block-bootstrap intervals")
    for name, policy in seeds + [("mean over the seeds", seed_mean([s for _, s in seeds], args.metric))]:
        d = report.paired_difference({"a": policy, "b": baseline[other]}, "a", "b", args.metric)
        if d is None:
            print(f"{name}: no rows in common with {other}")
            continue
        own = float(np.nanmean(policy[args.metric]))
        verdict = "lower" if d["high"] < 0 else "higher" if d["low"] > 0 else "no difference shown"
        print(f"{name}: {own:.2f}; minus {other}: {report.fmt(d)} on {d['count']} rows ({verdict})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
