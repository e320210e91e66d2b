#!/usr/bin/env python3
"""Tests scripts/make-report.py on a small fake run folder: a full one, one with only eval_keypoints.csv, and
one with a malformed CSV. Run from the repository root:
    /usr/bin/python3 -m unittest test/report/test_make_report.py   or   /usr/bin/python3 test/report/test_make_report.py
"""
import importlib.util
import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "make-report.py"
EVAL_HEADER = "policy,conditioning,metric,mean,low,high,count,network_calls,ms_median"
ROLLOUT_HEADER = "policy,who,metric,state,mean,low,high,count"
METRICS = ["next_frame"] + [f"{m}@{h}" for h in ("0.5s", "1.0s")
                            for m in ("ade", "fde", "mean_ade", "mean_fde", "best_ade", "best_fde", "apd")]
BASELINES = ["no_motion", "constant_velocity", "nearest_chunk", "random_chunk"]
FIGURES = ["fig3_time_vs_mpjpe.png", "error_vs_horizon.png", "motion_strip.png"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FRAMES = 40


def interval(mean, low, high, digits=2):
    """How the report prints 'mean [low, high]'."""
    return f"{mean:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def eval_csv(path, cond, offset, with_mse, prefix=""):
    """An evaluate_policy CSV; every value differs per file (offset) so a probe names one file. `prefix`
    names the policies as a shuffled-observation run does ("shuffled:").

    Returns the probe: the diffusion policy's next_frame 'mean [low, high]'."""
    names = [prefix + name for name in
             [f"diffusion:policy_{cond}"] + (["mse:policy_keypoints_mse"] if with_mse else []) + BASELINES]
    lines = [EVAL_HEADER]
    for p, policy in enumerate(names):
        calls, ms = (46, 42.0) if p == 0 else (1 if policy.startswith("mse") else 0, 0.8 if p == 1 else 0.0)
        for m, metric in enumerate(METRICS):
            mean = offset + 3.0 * p + 0.5 * m + 0.123
            lines.append(f"{policy},{cond},{metric},{mean:.5f},{mean - 0.4:.5f},{mean + 0.4:.5f},100,{calls},{ms}")
    write(path, "\n".join(lines) + "\n")
    mean = offset + 0.123
    return interval(mean, mean - 0.4, mean + 0.4)


def samples_csv(path, cond, with_mse, prefix="", shift=0.0):
    """Per-sample decision times: the diffusion policy's median is 42.7 ms; its best of K is `shift` higher
    than otherwise, and `prefix` names the policies (as in eval_csv)."""
    lines = ["frame,block,policy,ms,next_frame,best_fde@1.0s,mean_fde@1.0s"]
    # Three rows in two time blocks; on every row the diffusion policy's best of K is 2 px above the MSE
    # model's, so their paired difference is exactly 2 whatever blocks the bootstrap draws.
    for i, ms in enumerate((41.3, 42.7, 44.1)):
        block = 1 + i // 2
        lines.append(f"{90 + 8 * i},{block},{prefix}diffusion:policy_{cond},{ms},6.1,{7.0 + i + shift},9.0")
        if with_mse:
            lines.append(f"{90 + 8 * i},{block},{prefix}mse:policy_keypoints_mse,0.8,1.5,{5.0 + i},8.0")
        lines.append(f"{90 + 8 * i},{block},{prefix}no_motion,0.0,1.4,6.0,6.0")
        lines.append(f"{90 + 8 * i},{block},{prefix}random_chunk,0.0,2.0,{6.5 + i},7.0")
    write(path, "\n".join(lines) + "\n")


def checkpoint_yaml(path, cond, kind):
    write(path, f"""observation_spec:
  conditioning: {cond}
  execute_steps: 8
model:
  kind: {kind}
  diffusion_steps: 40
  extra_steps: 6
  sampler: diffusion_x
training:
  steps: 80
  seconds: 123.4
  epoch_losses: [0.78, 0.54]
""")


def rollout_csv(path, policy, offset):
    """A rollout_policy CSV. Returns the probe: the robot's wrist_w1 (all) 'mean [low, high]'."""
    w1 = 0.974 + offset
    rows = [f"{policy},robot,wrist_mean,all,{1.70 + offset:.3f},,,1798",
            f"{policy},robot,wrist_std,all,3.00,,,1798", f"{policy},robot,wrist_range,all,150.0,,,1798",
            f"{policy},human,wrist_mean,all,1.86,,,1798", f"{policy},human,wrist_std,all,4.03,,,1798",
            f"{policy},human,wrist_range,all,141.03,,,1798",
            f"{policy},human_gt,wrist_mean,all,1.61,,,1798", f"{policy},human_gt,wrist_std,all,2.35,,,1798",
            f"{policy},human_gt,wrist_range,all,24.87,,,1798",
            f"{policy},robot,wrist_still_share,all,0.12,,,1798", f"{policy},human_gt,wrist_still_share,all,0.68,,,1798",
            f"{policy},robot,wrist_w1_gt,all,0.512,0.401,0.634,1798",
            f"{policy},no_motion,wrist_w1_gt,all,0.743,0.645,0.852,1798",
            f"{policy},robot,wrist_w1,all,{w1:.3f},{w1 - 0.3:.3f},{w1 + 0.33:.3f},1798"]
    for state, value in (("speaking", 0.924), ("silence", 1.345)):
        rows.append(f"{policy},robot,wrist_w1,{state},{value},{value - 0.3},{value + 0.3},900")
    for state, value in (("all", 1.859), ("speaking", 1.810), ("silence", 2.225)):
        rows.append(f"{policy},no_motion,wrist_w1,{state},{value},{value - 0.3},{value + 0.3},900")
    for who, angle, share, approach in (("robot", 35.5, 0.62, 6.5), ("human", 20.1, 0.88, 24.0),
                                        ("no_motion", 70.2, 0.10, 0.0)):
        rows.append(f"{policy},{who},head_angle_deg,turn_onset,{angle},{angle - 5},{angle + 5},8")
        rows.append(f"{policy},{who},head_toward_share,turn_onset,{share},{share - 0.1},{share + 0.1},8")
        rows.append(f"{policy},{who},head_approach_deg,turn_onset,{approach},{approach - 4},{approach + 4},8")
        rows.append(f"{policy},{who},head_speaker_minus_decoy_deg,turn_onset,{approach / 2},{approach / 2 - 3},"
                    f"{approach / 2 + 3},8")
    for who, toward, control in (("robot", 0.57, 0.21), ("human", 0.94, 0.12), ("no_motion", 0.0, 0.0)):
        rows.append(f"{policy},{who},invite_toward_share,invitation,{toward},{max(0, toward - 0.2)},"
                    f"{min(1, toward + 0.2)},7")
        rows.append(f"{policy},{who},reach_share,control,{control},{max(0, control - 0.1)},{control + 0.1},30")
        lift = toward - control
        rows.append(f"{policy},{who},invite_reach_lift,invitation,{lift:.2f},{lift - 0.25:.2f},{lift + 0.25:.2f},37")
    write(path, ROLLOUT_HEADER + "\n" + "\n".join(rows) + "\n")
    return interval(w1, w1 - 0.3, w1 + 0.33, 3)


def session_folder(folder, seed, phase, frames=FRAMES, style="teacher"):
    """A session.yaml and `frames` OpenPose-like keypoint files: the facilitator (id 0) and one participant."""
    write(folder / "session.yaml", f"""style: {style}
fps: 29.97
image_width: 1920
image_height: 960
seed: {seed}
frame_count: {FRAMES}
facilitator_id: 0
simulator:
  style: {style}
  duration_s: 60
  seed: {seed}
""")
    for frame in range(frames):
        people = []
        for person in (1, 0):
            points = [960.0 + 40 * person, 480.0, 0.9] * 25
            points[12:15] = [900 + 20 * (frame % 7) + phase, 575 + 3 * frame, 0.0 if frame == 13 else 0.8]
            people.append({"person_id": [person], "pose_keypoints_2d": points})
        write(folder / "keypoints" / f"frame_{frame:012d}_keypoints.json",
              json.dumps({"image_width": 1920, "image_height": 960, "people": people}))


def full_run(run_dir):
    """Every input of a run folder; returns the strings each one should put in the report."""
    probes = {}
    for k, cond in enumerate(("keypoints", "plotted", "raw")):
        probes[f"eval_{cond}.csv"] = eval_csv(run_dir / f"eval_{cond}.csv", cond, 6.0 + 0.01 * k, cond == "keypoints")
        probes[f"eval_{cond}_gt.csv"] = eval_csv(run_dir / f"eval_{cond}_gt.csv", cond, 4.0 + 0.01 * k,
                                                 cond == "keypoints")
        samples_csv(run_dir / f"eval_{cond}_samples.csv", cond, cond == "keypoints")
        checkpoint_yaml(run_dir / f"policy_{cond}" / "checkpoint.yaml", cond, "diffusion")
    checkpoint_yaml(run_dir / "policy_keypoints_mse" / "checkpoint.yaml", "keypoints", "mse")
    probes["eval_keypoints_samples.csv"] = "| 42.7 |"
    probes["paired difference"] = "paired difference (a - b) 2.00 [2.00, 2.00]: a higher"
    probes["checkpoint.yaml"] = "| 123.4 | 80 | 46 |"
    for k, policy in enumerate(("keypoints", "plotted", "keypoints_mse", "random_chunk", "constant_velocity")):
        probes[f"rollout_{policy}.csv"] = rollout_csv(run_dir / f"rollout_{policy}.csv", policy, 0.01 * k)
        probes[f"rollout_{policy}_heldout.csv"] = rollout_csv(run_dir / f"rollout_{policy}_heldout.csv", policy,
                                                              0.1 + 0.01 * k)
    for k, style in enumerate(("teacher", "musician", "music_teacher")):
        probes[f"styles/{style}/eval.csv"] = eval_csv(run_dir / "styles" / style / "eval.csv", "keypoints",
                                                      8.0 + 0.01 * k, True)
        session_folder(run_dir / "styles" / style / "session_heldout", 2001 + k, 0, frames=0, style=style)
        probes[f"styles/{style}/session_heldout/session.yaml"] = f"`styles/{style}/session_heldout` | {style} |"
        for n in range(2):  # the training sessions
            session_folder(run_dir / "styles" / style / f"session_train_{n}", 11 + n, 0, frames=0, style=style)
        probes[f"styles/{style}/session_train_1/session.yaml"] = f"`styles/{style}/session_train_1` | {style} |"
        session_folder(run_dir / "styles" / style / "session_validation", 7011 + k, 0, frames=0, style=style)
        probes[f"styles/{style}/session_validation/session.yaml"] = f"`styles/{style}/session_validation` | {style} |"
        modes = 0.6 + 0.01 * k
        write(run_dir / "styles" / style / "modes.csv",
              "policy,metric,mean,low,high,count\n"
              f"diffusion:policy_keypoints,coverage,{modes},{modes - 0.1},{modes + 0.1},24\n"
              "diffusion:policy_keypoints,right_hand_share,0.5,0.4,0.6,24\n"
              "diffusion:policy_keypoints,between_share,0.3,0.2,0.4,24\n"
              "mse:policy_keypoints_mse,coverage,0.1,0.0,0.2,24\nrandom_chunk,coverage,0.3,0.2,0.4,24\n")
        probes[f"styles/{style}/modes.csv"] = interval(modes, modes - 0.1, modes + 0.1)
        if style == "musician":  # the sampler ablation of one style, open and closed loop
            probes["styles/musician/eval_ddpm.csv"] = eval_csv(run_dir / "styles" / style / "eval_ddpm.csv",
                                                               "keypoints", 3.0, False)
            probes["styles/musician/eval_shuffled.csv"] = eval_csv(run_dir / "styles" / style / "eval_shuffled.csv",
                                                                   "keypoints", 4.5, True, prefix="shuffled:")
            samples_csv(run_dir / "styles" / style / "eval_samples.csv", "keypoints", True)
            samples_csv(run_dir / "styles" / style / "eval_shuffled_samples.csv", "keypoints", True,
                        prefix="shuffled:", shift=1.5)
            probes["shuffled paired difference"] = "| 1.50 [1.50, 1.50] |"
            probes["styles/musician/rollout_keypoints_ddpm_heldout.csv"] = rollout_csv(
                run_dir / "styles" / style / "rollout_keypoints_ddpm_heldout.csv", "keypoints_ddpm", 0.7)
        probe_epochs = ("  validation:\n"
                        "    - {epoch: 1, held_out: 0.45, held_out_mean_head: 0.2, training: 0.5, training_mean_head: 0.25}\n"
                        "    - {epoch: 2, held_out: 0.5, held_out_mean_head: 0.3, training: 0.4, training_mean_head: 0.1}\n")
        if style == "teacher":  # loss probes, the held-out loss lowest at epoch 1, which is served
            write(run_dir / "styles" / style / "policy_keypoints" / "checkpoint.yaml",
                  "model:\n  kind: diffusion\n  mean_residual: true\ntraining:\n  best_epoch: {of: network, epoch: 1}\n"
                  + probe_epochs)
            probes["styles/teacher/policy_keypoints/checkpoint.yaml"] = (
                "| teacher/policy_keypoints | 2 | 0.5000 | 0.4000 | +0.1000 | 1 (0.4500) | 1 (network) | 0.3000 / 0.1000 |")
        if style == "musician":  # the same probes, the last epoch served
            write(run_dir / "styles" / style / "policy_keypoints_mse" / "checkpoint.yaml",
                  "model:\n  kind: mse\ntraining:\n" + probe_epochs)
            probes["styles/musician/policy_keypoints_mse/checkpoint.yaml"] = (
                "| musician/policy_keypoints_mse | 2 | 0.5000 | 0.4000 | +0.1000 | 1 (0.4500) | 2 (the last) | – |")
        probes[f"styles/{style}/rollout"] = rollout_csv(run_dir / "styles" / style / "rollout_keypoints_heldout.csv",
                                                        "keypoints", 0.5 + 0.01 * k)
    write(run_dir / "timing.csv", "stage,median_ms,p95_ms,note\ndecode,3.2,4.0,\"jpeg, whole\"\npose,12.4,15.0,\n"
                                  "plot,1.1,1.5,\nresize,0.6,0.9,\n")
    probes["timing.csv"] = "| 58.3 |"  # keypoints: decode 3.2 + pose 12.4 + decision median 42.7
    session_folder(run_dir / "session", 1, 0)
    session_folder(run_dir / "session_heldout", 1001, 0)
    session_folder(run_dir / "rollout_keypoints_heldout", 1001, 5)
    probes["session_heldout/session.yaml"] = "| 1001 |"
    return probes


def run_script(run_dir):
    return subprocess.run([sys.executable, str(SCRIPT), str(run_dir)], capture_output=True, text=True, timeout=60)


class DenoiserCallsTest(unittest.TestCase):
    """make-report.py's network calls per decision, as the C++ sampler counts them."""

    def setUp(self):
        spec = importlib.util.spec_from_file_location("make_report", SCRIPT)
        self.report = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(self.report)

    def test_samplers_and_guidance(self):
        calls = self.report.denoiser_calls
        model = {"kind": "diffusion", "diffusion_steps": 50, "extra_steps": 8, "ddim_steps": 10}
        self.assertEqual(calls({"model": model}), 58)
        self.assertEqual(calls({"model": {**model, "sampler": "ddpm"}}), 50)
        self.assertEqual(calls({"model": {**model, "sampler": "ddim"}}), 18)
        # Classifier-free guidance calls the network on the null observation too, at every step.
        self.assertEqual(calls({"model": {**model, "guidance_scale": 3.0}}), 116)
        self.assertEqual(calls({"model": {**model, "guidance_scale": 1}}), 58)
        self.assertEqual(calls({"model": {"kind": "mse"}}), 1)


class CompareSeedsTest(unittest.TestCase):
    """scripts/compare-seeds.py: per seed and for the seeds' mean, the paired difference to one policy."""

    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.dir = Path(self.folder.name)

    def tearDown(self):
        self.folder.cleanup()

    def compare(self, *args):
        script = SCRIPT.with_name("compare-seeds.py")
        return subprocess.run([sys.executable, str(script), *map(str, args)], capture_output=True, text=True,
                              timeout=60)

    def test_seeds_and_their_mean(self):
        # Best of K is 7 + i + shift on row i against the random chunk's 6.5 + i: the differences are exact.
        for seed, shift in ((0, 0.0), (1, 1.0)):
            samples_csv(self.dir / f"seed{seed}.csv", "keypoints", False, shift=shift)
        result = self.compare("--against", f"{self.dir / 'seed0.csv'}:random_chunk", self.dir / "seed0.csv",
                              self.dir / "seed1.csv")
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.splitlines()
        self.assertIn("seed0.csv: 8.00; minus random_chunk: 0.50 [0.50, 0.50] on 3 rows (higher)", lines[1])
        self.assertIn("seed1.csv: 9.00; minus random_chunk: 1.50 [1.50, 1.50] on 3 rows (higher)", lines[2])
        self.assertEqual("mean over the seeds: 8.50; minus random_chunk: 1.00 [1.00, 1.00] on 3 rows (higher)",
                         lines[3])

    def test_missing_policy_is_an_error(self):
        samples_csv(self.dir / "seed0.csv", "keypoints", False)
        result = self.compare("--against", f"{self.dir / 'seed0.csv'}:mse", self.dir / "seed0.csv")
        self.assertEqual(result.returncode, 2)
        self.assertIn("no policy 'mse'", result.stderr)
        result = self.compare("--against", f"{self.dir / 'seed0.csv'}:random_chunk", "--policy", "none",
                              self.dir / "seed0.csv")
        self.assertEqual(result.returncode, 2)
        self.assertIn("0 policies start with 'none'", result.stderr)


class MakeReportTest(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.run_dir = Path(self.folder.name) / "run"
        self.run_dir.mkdir()

    def tearDown(self):
        self.folder.cleanup()

    def assert_png(self, path):
        self.assertTrue(path.is_file(), f"{path} missing")
        data = path.read_bytes()
        self.assertGreater(len(data), len(PNG_MAGIC))
        self.assertEqual(data[:8], PNG_MAGIC, f"{path} is not a PNG")

    def test_full_run(self):
        probes = full_run(self.run_dir)
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        report = (self.run_dir / "report.md").read_text()
        for header in ("| policy | MPJPE px (estimator) |", "| policy | ade@0.5s | fde@0.5s |", "| best_fde@1.0s |",
                       "| robot mean | robot std |", "| robot W1 | no_motion W1 |", "| share robot |", "| approach robot |", "| specific robot |",
                       "| invitations | control moments | toward robot |", "invite_toward_share 0.57",
                       "| lift robot | lift human |", "invite_reach_lift 0.36 [0.11, 0.61] vs no_motion",
                       "head_approach_deg 6.50 [2.50, 10.50] vs no_motion",
                       "head_speaker_minus_decoy_deg 3.25 [0.25, 6.25] vs no_motion",
                       "| truth mean | truth std | truth range |", "| robot W1 to truth |", "| robot still | truth still |",
                       "| 12% | 68% |",
                       "wrist mean 1.70 vs truth 1.61 (106%): within 20%", "wrist_w1_gt robot 0.512 [0.401, 0.634]",
                       "| deciding frame ms (median) |", "## What the numbers say",
                       "## Mode coverage at invitations", "modes reached: diffusion:policy_keypoints",
                       "## Sampler ablation", "| musician | DDPM M=0 |", "## Does the policy use what it sees?",
                       "| musician | diffusion:policy_keypoints |"):
            self.assertIn(header.strip("| "), report)
        for source, probe in probes.items():
            self.assertIn(probe, report, f"no number from {source}")
        self.assertIn("intervals", report)
        for name in FIGURES:
            self.assert_png(self.run_dir / "figures" / name)
            self.assertIn(f"(figures/{name})", report)
        leftovers = list(self.run_dir.rglob("*.tmp"))
        self.assertEqual(leftovers, [], "temporary files left behind")

    def test_styles_only_run(self):
        """A run of part 2 only (parts: [styles]): no part 1 evaluation, the styles' tables still written."""
        probes = full_run(self.run_dir)
        for path in self.run_dir.glob("eval_*.csv"):
            path.unlink()
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        report = (self.run_dir / "report.md").read_text()
        self.assertIn("Conditionings evaluated: none.", report)
        self.assertIn("`eval_keypoints.csv` (its Table I and horizon rows)", report)
        for source in ("styles/teacher/eval.csv", "styles/musician/modes.csv",
                       "styles/musician/rollout_keypoints_ddpm_heldout.csv"):
            self.assertIn(probes[source], report, f"no number from {source}")
        self.assert_png(self.run_dir / "figures" / "error_vs_horizon.png")

    def test_only_keypoints_evaluation(self):
        eval_csv(self.run_dir / "eval_keypoints.csv", "keypoints", 6.0, True)
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        report = (self.run_dir / "report.md").read_text()
        self.assertIn("Missing inputs", report)
        for absent in ("eval_plotted.csv", "rollout_keypoints_heldout.csv", "timing.csv", "checkpoint.yaml"):
            self.assertIn(absent, report)
        self.assertIn("skipped", report)  # the motion strip has no session folders here

    def test_malformed_csv(self):
        eval_csv(self.run_dir / "eval_keypoints.csv", "keypoints", 6.0, True)
        lines = (self.run_dir / "eval_keypoints.csv").read_text().splitlines()
        fields = lines[3].split(",")
        fields[3] = "not-a-number"
        lines[3] = ",".join(fields)
        write(self.run_dir / "eval_keypoints.csv", "\n".join(lines) + "\n")
        result = run_script(self.run_dir)
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn("eval_keypoints.csv", result.stderr)
        self.assertIn("line 4", result.stderr)
        self.assertFalse((self.run_dir / "report.md").exists())


if __name__ == "__main__":
    unittest.main()
