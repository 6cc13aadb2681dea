"""Tests of scripts/population_table.py's judgement of relocalizations and loops."""
import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts"))
from population_table import loop_error, relocalization_error, rotation_of  # noqa: E402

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


def yaw(degrees):
    """World from camera turned by `degrees` about the camera's y (down) axis."""
    a = math.radians(degrees)
    return np.array([[math.cos(a), 0.0, math.sin(a)], [0.0, 1.0, 0.0],
                     [-math.sin(a), 0.0, math.cos(a)]])


def xyzw(r):
    """The quaternion (x, y, z, w) of a rotation matrix (w > 0)."""
    w = math.sqrt(max(0.0, 1.0 + np.trace(r))) / 2.0
    return [(r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w),
            (r[1, 0] - r[0, 1]) / (4 * w), w]


class LoopError(unittest.TestCase):
    # The keyframe at (0, 0, 0) turned 30 deg, the loop keyframe 3.3 m away turned 10 deg: the
    # truth's relative pose, written as the loop would measure it in a map at half the scale.
    a, b = np.zeros(3), np.array([3.0, 0.2, 1.4])
    ra, rb = yaw(30.0), yaw(10.0)

    def measured(self, extra_t=np.zeros(3), extra_r=np.eye(3)):
        r = extra_r @ self.ra.T @ self.rb
        t = self.ra.T @ (self.b - self.a) + extra_t
        return {"rotation_xyzw": xyzw(r), "translation": list(t / 2.0), "scale": 1.0}

    def test_the_true_relative_pose_is_no_error_at_any_distance(self):
        metres, degrees = loop_error(self.measured(), self.a, self.b, self.ra, self.rb, 2.0)
        self.assertLess(metres, 1e-9)
        self.assertLess(degrees, 1e-4)

    def test_a_look_alike_measures_metres_and_degrees_off(self):
        m = self.measured(np.array([0.0, 0.0, 6.0]), yaw(12.0))
        metres, degrees = loop_error(m, self.a, self.b, self.ra, self.rb, 2.0)
        self.assertAlmostEqual(metres, 6.0, delta=1e-6)
        self.assertAlmostEqual(degrees, 12.0, delta=1e-4)

    def test_rotation_of_a_quaternion(self):
        np.testing.assert_allclose(rotation_of(xyzw(yaw(40.0))), yaw(40.0), atol=1e-12)


if __name__ == "__main__":
    unittest.main()
