"""What the module promises to read and return in place (docs/python.md, "Copies")."""
import tracemalloc

import numpy as np
import pytest

import roughscan


def data_address(a):
    return a.__array_interface__["data"][0]


def peak_traced_bytes(fn):
    """Peak of the memory Python and numpy allocated (tracemalloc) while fn ran; buffers
    the C++ side allocates are not counted, arrays numpy makes are."""
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_frame_reads_the_callers_array_in_place():
    image = np.zeros((240, 320, 3), np.uint8)
    f = roughscan.Frame(image)
    assert data_address(f.image) == data_address(image)
    image[5, 7, 2] = 200  # a write through the caller's array is seen by the frame
    assert f.image[5, 7, 2] == 200


def test_frame_keeps_the_callers_array_alive():
    image = np.arange(240 * 320 * 3, dtype=np.uint8).reshape(240, 320, 3)
    copy = image.copy()
    f = roughscan.Frame(copy)
    assert f.image is copy  # the frame's image is the caller's array itself
    del copy
    view = f.image
    del f
    np.testing.assert_array_equal(view, image)


def test_analyze_reads_float64_in_place_and_converts_float32():
    n = 1_000_000
    x = np.arange(n) * 1e-3
    z = np.sin(x)
    scales = [0.01]
    # float64: no numpy copy of the 8 MB inputs (the result is a small dict).
    assert peak_traced_bytes(lambda: roughscan.analyze(x, z, scales_m=scales)) < 1_000_000
    # float32 is converted: the probe sees the 8 MB float64 copies (so it can fail).
    x32, z32 = x.astype(np.float32), z.astype(np.float32)
    assert peak_traced_bytes(lambda: roughscan.analyze(x32, z32, scales_m=scales)) > 8_000_000


def test_extract_stripe_reads_a_crop_in_place_and_refuses_strided_rows():
    image = np.zeros((240, 400, 3), np.uint8)
    image[:, 150, 2] = 255
    crop = image[:, 50:370]  # rows apart by the full width: still read in place
    assert peak_traced_bytes(lambda: roughscan.extract_stripe(crop, extraction="max")) < 200_000
    rows, col, _ = roughscan.extract_stripe(crop, extraction="max")
    assert np.all(col == 100.0)
    with pytest.raises(ValueError, match=r"^image: array rows must be contiguous"):
        roughscan.extract_stripe(image[:, ::2])
    with pytest.raises(ValueError, match=r"^image: array dtype must be uint8, uint16 or float32, got int64$"):
        roughscan.extract_stripe(np.zeros((10, 10), np.int64))
