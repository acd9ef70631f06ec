"""No leak over 10,000 calls: reference counts of the arguments come back, and the
process's resident memory does not grow by more than a small fraction of what leaking
one result per call would cost."""
import gc
import sys

import numpy as np

import roughscan

CALLS = 10_000


def resident_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


def test_analyze_leaks_nothing():
    x = np.arange(300) * 1e-3
    z = np.sin(40 * x)
    scales = [0.01, 0.02]
    for _ in range(200):  # warm-up (allocator pools, interned strings)
        roughscan.analyze(x, z, scales_m=scales)
    refs = sys.getrefcount(x), sys.getrefcount(z)
    gc.collect()
    objects, rss = len(gc.get_objects()), resident_bytes()
    for _ in range(CALLS):
        roughscan.analyze(x, z, scales_m=scales)
    gc.collect()
    assert (sys.getrefcount(x), sys.getrefcount(z)) == refs
    assert len(gc.get_objects()) - objects < 100
    # One leaked result dict (~1.5 kB) per call would be > 15 MB.
    assert resident_bytes() - rss < 2_000_000


def test_frame_views_release_their_buffers():
    image = np.zeros((240, 320, 3), np.uint8)  # 230 kB: one leaked view per call is > 2 GB
    refs = sys.getrefcount(image)
    for _ in range(200):
        roughscan.Frame(image).image.sum()
    rss = resident_bytes()
    for _ in range(CALLS):
        f = roughscan.Frame(image)
        f.image[0, 0, 0]
    del f
    assert sys.getrefcount(image) == refs
    owned = np.zeros((240, 320, 3), np.uint8)
    for _ in range(CALLS):
        # A frame over a copy: the copy must be freed with the frame and its view.
        roughscan.Frame(owned.copy()).image[0, 0, 0]
    assert resident_bytes() - rss < 20_000_000
