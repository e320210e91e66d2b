#!/usr/bin/env python3
"""Tests scripts/probe-visible-state.py: the labels read from a speaking timeline, the AUC, the seam, and a
whole run on small hand-made datasets in which the silence is visible (the participants lean while nobody
speaks) against ones in which it is not. Run from the repository root:
    /usr/bin/python3 test/report/test_probe_visible_state.py
"""
import importlib.util
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import h5py
import numpy as np

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "probe-visible-state.py"
_spec = importlib.util.spec_from_file_location("probe", SCRIPT)
probe = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(probe)

FPS = 10.0
WIDTH = 1920.0


def session_folder(folder, seconds, turns, invites):
    """A session.yaml with `turns` [(start, end)] and invitations at `invites` (s)."""
    folder.mkdir(parents=True)
    lines = ["name: probe", "speaking_timeline:"]
    lines += [f"  - {{speaker: 1, start_s: {a}, end_s: {b}, invited: false}}" for a, b in turns]
    lines += ["invitations:"] + [f"  - {{time_s: {t}, target: 2, candidates: [1, 2], hand: right}}" for t in invites]
    (folder / "session.yaml").write_text("\n".join(lines) + "\n")
    return folder


def dataset(path, folders, seconds, lean_in_silence, seed):
    """A build_dataset-like file: one facilitator (slot 0) and five participants. Where `lean_in_silence`,
    every participant's nose sits 20 px to the side while nobody speaks; otherwise the nose ignores it."""
    rng = np.random.default_rng(seed)
    frames = int(seconds * FPS)
    keypoints, sessions = [], []
    for s, folder in enumerate(folders):
        turns, _ = probe.read_timeline(folder)
        labels = probe.frame_labels(np.arange(frames) / FPS, turns, [])
        k = np.zeros((frames, 6, 25, 3), np.float32)
        k[:, :, :, 2] = 0.9
        k[:, :, :, 0] = (np.arange(6) * WIDTH / 6)[None, :, None] + rng.normal(0, 3, (frames, 6, 25))
        k[:, :, :, 1] = 400 + rng.normal(0, 3, (frames, 6, 25))
        if lean_in_silence:
            k[labels["silence"], :, 0, 0] += 20
        keypoints.append(k)
        sessions.append(np.full(frames, s, np.int32))
    n = frames * len(folders)
    spec = f"conditioning: keypoints\nframe_width: {WIDTH}\nframe_height: 960\nfps: {FPS}\n"
    with h5py.File(path, "w") as f:
        f["keypoints"] = np.concatenate(keypoints)
        f["person_id"] = np.tile(np.arange(6, dtype=np.int32), (n, 1))
        f["person_role"] = np.tile(np.array([2, 1, 1, 1, 1, 1], np.uint8), (n, 1))
        f["session"] = np.concatenate(sessions)
        f.attrs["observation_spec"] = spec
        f.attrs["session_folders"] = "[" + ", ".join(str(p) for p in folders) + "]"
    return path


class LabelsTest(unittest.TestCase):
    def test_silence_its_age_and_the_coming_invitation(self):
        times = np.array([0.0, 1.0, 2.5, 3.0, 5.0, 7.5, 9.0])
        labels = probe.frame_labels(times, [(0.5, 3.0), (8.0, 10.0)], [7.2])
        np.testing.assert_array_equal(labels["silence"], [1, 0, 0, 1, 1, 1, 0])
        # The silence after the turn ending at 3 s is 2 s old at 5 s; the session's opening one is 0 s old.
        np.testing.assert_array_equal(labels["late_silence"], [0, 0, 0, 0, 1, 1, 0])
        # An invitation at 7.2 s is within the next 1 s of 6.5 and of 7.2, not of 6.1 nor, once past, of 7.3.
        np.testing.assert_array_equal(labels["invite_soon"], [0, 0, 0, 0, 0, 0, 0])
        soon = probe.frame_labels(np.array([6.1, 6.5, 7.2, 7.3]), [], [7.2])["invite_soon"]
        np.testing.assert_array_equal(soon, [0, 1, 1, 0])

    def test_auc(self):
        positive = np.array([False, False, True, True])
        self.assertEqual(probe.auc(np.array([0.0, 1.0, 2.0, 3.0]), positive), 1.0)
        self.assertEqual(probe.auc(np.array([3.0, 2.0, 1.0, 0.0]), positive), 0.0)
        self.assertEqual(probe.auc(np.ones(4), positive), 0.5)
        self.assertTrue(np.isnan(probe.auc(np.ones(4), np.zeros(4, bool))))

    def test_the_speakers_side_from_the_seats(self):
        with tempfile.TemporaryDirectory() as d:
            folder = Path(d)
            # The facilitator at 0; seats at +60 (its left), -120 (its right) and 180 (straight across).
            (folder / "session.yaml").write_text(
                "facilitator_id: 0\n"
                "seats:\n  - {id: 0, role: facilitator, azimuth: 0}\n  - {id: 1, role: participant, azimuth: 1.047}\n"
                "  - {id: 2, role: participant, azimuth: -2.094}\n  - {id: 3, role: participant, azimuth: 3.1416}\n"
                "speaking_timeline:\n  - {speaker: 1, start_s: 0, end_s: 2, invited: false}\n"
                "  - {speaker: 0, start_s: 2, end_s: 3, invited: false}\n"
                "  - {speaker: 2, start_s: 3, end_s: 5, invited: false}\n"
                "  - {speaker: 3, start_s: 5, end_s: 7, invited: false}\n")
            sides = probe.read_speaker_sides(folder)
            self.assertEqual([side for _, _, side in sides], [1, -1, 0])
            label = probe.speaker_left_label(np.array([1.0, 2.5, 4.0, 6.0, 8.0]), sides)
            # Left, the facilitator's own turn (not scored), right, straight across and silence (not scored).
            np.testing.assert_array_equal(np.isnan(label), [False, True, False, True, True])
            self.assertEqual(label[0], 1.0)
            self.assertEqual(label[2], 0.0)
            # Only the first 0.5 s of each turn: 0.2 s and 3.4 s are scored, 1.0 s and 4.0 s are not.
            times = np.array([0.2, 1.0, 3.4, 4.0])
            np.testing.assert_array_equal(probe.speaker_left_label(times, sides, (0.0, 0.5)), [1.0, np.nan, 0.0, np.nan])
            # From 0.3 s to 0.5 s into each turn: 3.4 s alone.
            np.testing.assert_array_equal(probe.speaker_left_label(times, sides, (0.3, 0.5)),
                                          [np.nan, np.nan, 0.0, np.nan])

    def test_seam_offset(self):
        np.testing.assert_allclose(probe.seam_offset(np.array([10.0, 1910.0, 960.0]), 1900.0, WIDTH),
                                   [30.0, 10.0, -940.0])


class ProbeRunTest(unittest.TestCase):
    def setUp(self):
        self.folder = tempfile.TemporaryDirectory()
        self.dir = Path(self.folder.name)
        turns = [(2.0, 9.0), (14.0, 22.0), (27.0, 31.0), (36.0, 45.0), (50.0, 58.0)]
        self.sessions = [session_folder(self.dir / f"s{i}", 60, [(a + i, b + i) for a, b in turns], [12.0 + i])
                         for i in range(3)]

    def tearDown(self):
        self.folder.cleanup()

    def run_probe(self, lean):
        train = dataset(self.dir / "train.h5", self.sessions[:2], 60, lean, seed=1)
        test = dataset(self.dir / "test.h5", self.sessions[2:], 60, lean, seed=2)
        return subprocess.run([sys.executable, str(SCRIPT), "--train", str(train), "--test", str(test),
                               "--history-s", "1", "--stride-frames", "3"],
                              capture_output=True, text=True, timeout=120)

    def network_auc(self, stdout, label):
        row = next(line for line in stdout.splitlines() if line.startswith(f"| {label} |"))
        return float(row.split("|")[5].split()[0])

    def test_a_visible_silence_is_found_and_an_invisible_one_is_not(self):
        seen = self.run_probe(lean=True)
        self.assertEqual(seen.returncode, 0, seen.stderr)
        self.assertGreater(self.network_auc(seen.stdout, "silence"), 0.95, seen.stdout)
        unseen = self.run_probe(lean=False)
        self.assertEqual(unseen.returncode, 0, unseen.stderr)
        self.assertLess(abs(self.network_auc(unseen.stdout, "silence") - 0.5), 0.2, unseen.stdout)

    def test_a_missing_dataset_is_an_error(self):
        result = subprocess.run([sys.executable, str(SCRIPT), "--train", str(self.dir / "none.h5"), "--test",
                                 str(self.dir / "none.h5")], capture_output=True, text=True, timeout=60)
        self.assertEqual(result.returncode, 2)
        self.assertIn("none.h5: missing", result.stderr)


if __name__ == "__main__":
    unittest.main()
