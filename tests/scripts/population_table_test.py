"""Tests of scripts/population_table.py's judgement of relocalizations."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))
from population_table import relocalization_error  # noqa: E402

FPS = 10.0


def circle_walk():
    """Truth of 100 frames once around a 10 m circle and past its start (frames 90-99 revisit
    0-9); tracked 0-59, lost 60-89 (3 s), tracked again from 90; the online track is the
    truth moved by a Sim(3) (scale 2), as a monocular map has it."""
    times = [round(k / FPS, 6) for k in range(100)]
    truth = {}
    for k, t in enumerate(times):
        a = 2 * math.pi * k / 90
        truth[t] = np.array([10 * math.cos(a), 0.3 * math.sin(3 * a), 10 * math.sin(a)])
    ok = [k < 60 or k >= 90 for k in range(100)]
    r = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    online = {t: 2.0 * r @ truth[t] + np.array([1.0, 2.0, 3.0])
              for k, t in enumerate(times) if ok[k]}
    return times, truth, ok, online, r


class RelocalizationError(unittest.TestCase):
    def test_a_relocalization_after_a_long_loss_is_judged_where_it_landed(self):
        times, truth, ok, online, _ = circle_walk()
        # Back at the start after 3 s lost: within 1 mm of the truth in the map's frame there.
        # (The window of the 3 s before the loss held fewer than 8 tracked frames and judged
        # nothing.)
        err = relocalization_error(95, ok, times, online, truth, FPS)
        self.assertIsNotNone(err)
        self.assertLess(err, 1e-3)

    def test_a_pose_at_a_look_alike_place_is_metres_off(self):
        times, truth, ok, online, r = circle_walk()
        # Posed 6 map units (3 m) along the map's x from where it is.
        online[times[95]] = online[times[95]] + np.array([6.0, 0.0, 0.0])
        err = relocalization_error(95, ok, times, online, truth, FPS)
        self.assertIsNotNone(err)
        self.assertAlmostEqual(err, 3.0, delta=0.01)

    def test_nothing_to_judge_without_a_track_before_the_loss(self):
        times, truth, ok, online, _ = circle_walk()
        ok = [k >= 90 for k in range(100)]
        self.assertIsNone(relocalization_error(95, ok, times, online, truth, FPS))


if __name__ == "__main__":
    unittest.main()
