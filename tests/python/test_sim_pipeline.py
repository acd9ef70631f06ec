"""roughscan.Simulator, Frame and Pipeline: frames with truth, the pipeline stepped from
Python, and its stages called one by one, checked against the simulator's truth."""
import numpy as np
import pytest

import roughscan
from conftest import ROOT, SMALL

QUICKSTART = ROOT / "scenarios" / "quickstart.yaml"
FRAMES = 6


@pytest.fixture(scope="module")
def scenario():
    return roughscan.Scenario.load(QUICKSTART, {**SMALL, "frames": FRAMES})


@pytest.fixture(scope="module")
def frames(scenario):
    sim = roughscan.Simulator(scenario)
    return [sim.capture() for _ in range(FRAMES)]


def test_frames_and_truth_have_the_cameras_shape(frames):
    f = frames[2]
    assert f.image.shape == (240, 320, 3) and f.image.dtype == np.uint8
    assert f.index == 2 and f.laser_on
    assert f.time_s == pytest.approx(0.2)  # 10 fps
    t = f.truth
    assert t["depth_m"].shape == (240, 320) and t["depth_m"].dtype == np.float32
    assert t["labels"].shape == (240, 320) and t["labels"].dtype == np.uint8
    assert len(t["stripes"]) == 1
    s = t["stripes"][0]
    assert s["height_m"].shape == (240,) and s["visible"].dtype == np.bool_
    # The ground is seen about 0.27-0.5 m away (the default head: 0.27 m up, 45 degrees down).
    assert 0.2 < float(np.median(t["depth_m"])) < 0.8
    assert frames[3].truth["distance_m"] > frames[2].truth["distance_m"]


def test_pipeline_measures_the_true_profile(scenario, frames):
    pipeline = roughscan.Pipeline(scenario)
    results = [pipeline.step(f) for f in frames]
    assert not results[0].has_measurement
    r = results[-1]
    assert r.has_measurement
    assert set(r.stage_ms) == {"motion", "difference", "extraction", "triangulation", "multiscale", "average"}
    p = r.profiles[0]
    truth = frames[-1].truth["stripes"][0]
    rows = p.row
    ok = np.isfinite(p.height_m) & np.isfinite(truth["height_m"][rows])
    assert ok.sum() > 100
    # Measured heights within a few millimetres of the simulator's truth on most rows.
    err = np.abs(p.height_m[ok] - truth["height_m"][rows][ok])
    assert np.median(err) < 0.002
    assert r.average_variance_m2.shape == (len(pipeline.scales_m),)


def test_stages_from_python_reproduce_the_pipeline(scenario, frames):
    pipeline = roughscan.Pipeline(scenario, debug_view=True)
    for f in frames:
        r = pipeline.step(f)
    p = r.profiles[0]
    # The extraction stage on the pipeline's own difference image gives its columns.
    col, conf = pipeline.extract(r.difference[0], 0)
    np.testing.assert_array_equal(col, p.col_px)
    np.testing.assert_array_equal(conf, p.confidence)
    # The triangulation stage on those columns gives its heights.
    lateral, height = pipeline.triangulate(0, p.row, p.col_px)
    np.testing.assert_array_equal(lateral, p.lateral_m)
    np.testing.assert_array_equal(height, p.height_m)
    # The multiscale stage on that profile gives the frame's variance (no despiking here).
    np.testing.assert_array_equal(pipeline.variance(lateral, height), r.instant_variance_m2)


def test_own_columns_feed_triangulation_and_variance(scenario, frames):
    # Swap the extraction stage for the simulator's true columns: triangulation then gives
    # the true heights, independently of the pipeline's extractor.
    pipeline = roughscan.Pipeline(scenario)
    truth = frames[-1].truth["stripes"][0]
    rows = np.arange(240)
    lateral, height = pipeline.triangulate(0, rows, truth["col_px"])
    ok = np.isfinite(height) & np.isfinite(truth["height_m"])
    assert ok.sum() > 100
    np.testing.assert_allclose(height[ok], truth["height_m"][ok], atol=5e-4)
    np.testing.assert_allclose(lateral[ok], truth["lateral_m"][ok], atol=5e-4)
    v = pipeline.variance(lateral, height)
    assert v.shape == (len(pipeline.scales_m),) and np.isfinite(v[:2]).all()
    with pytest.raises(ValueError, match=r"^triangulate: stripe 3 out of range \(1 stripes\)$"):
        pipeline.triangulate(3, rows, truth["col_px"])


def test_frames_from_python_arrays_step_like_the_simulators(scenario, frames):
    a, b = roughscan.Pipeline(scenario), roughscan.Pipeline(scenario)
    for f in frames:
        ra = a.step(f)
        # The exposure travels with the frame: the pipeline scales the previous frame to the
        # current exposure when the exposure loop steps (here at frames 3 and 4).
        rb = b.step(roughscan.Frame(f.image.copy(), index=f.index, time_s=f.time_s,
                                    exposure_s=f.exposure_s, gain=f.gain))
    np.testing.assert_array_equal(ra.profiles[0].height_m, rb.profiles[0].height_m)
    np.testing.assert_array_equal(ra.average_variance_m2, rb.average_variance_m2)
    # Without the exposure the step between frames is not compensated, so the run differs.
    c = roughscan.Pipeline(scenario)
    for f in frames:
        rc = c.step(roughscan.Frame(f.image.copy(), index=f.index, time_s=f.time_s))
    assert not np.array_equal(ra.average_variance_m2, rc.average_variance_m2)
    with pytest.raises(ValueError, match=r"^exposure_s: must be >= 0"):
        roughscan.Frame(frames[0].image, exposure_s=-1.0)
    with pytest.raises(ValueError, match=r"^image: a frame is an H x W x 3 uint8 array"):
        roughscan.Frame(np.zeros((240, 320), np.uint8))


def test_extract_stripe_finds_the_true_columns(scenario):
    # A laser-on and a laser-off frame at the same pose (the robot stopped): their
    # difference holds the stripe alone, as the stripe verb's --background expects.
    sim = roughscan.Simulator(scenario)
    sim.set_velocity(0.0)
    on = sim.capture()
    sim.set_laser(False)
    off = sim.capture()
    assert not off.laser_on
    rows, col, conf = roughscan.extract_stripe(on.image, background=off.image, extraction="gaussian")
    truth = on.truth["stripes"][0]["col_px"]
    assert list(rows) == list(range(240))
    ok = np.isfinite(truth) & np.isfinite(col)
    assert ok.sum() > 200
    assert np.median(np.abs(col[ok] - truth[ok])) < 0.5
    # A window restricts the rows and columns searched.
    rows_w, col_w, _ = roughscan.extract_stripe(on.image, background=off.image,
                                                window="0,100,320,40", extraction="gaussian")
    assert rows_w[0] == 100 and len(rows_w) == 40
    np.testing.assert_array_equal(col_w, col[100:140])
    with pytest.raises(ValueError, match=r"^image: --window: stripe window must be x,y,w,h in pixels, got '1,2,3'$"):
        roughscan.extract_stripe(on.image, window="1,2,3")
    with pytest.raises(ValueError, match=r"^background: background is 10x10 but image is 320x240$"):
        roughscan.extract_stripe(on.image, background=np.zeros((10, 10, 3), np.uint8))


def test_same_seed_same_frames(scenario, frames):
    again = roughscan.Simulator(scenario)
    for f in frames[:2]:
        np.testing.assert_array_equal(again.capture().image, f.image)


def test_captured_images_are_views_that_keep_their_buffer():
    sim = roughscan.Simulator(roughscan.Scenario.load(QUICKSTART, {**SMALL, "frames": 2}))
    f = sim.capture()
    view = f.image
    assert not view.flags.owndata  # a view of the frame's own buffer, no copy
    assert view.__array_interface__["data"][0] == f.image.__array_interface__["data"][0]
    expected = view.copy()
    del f
    sim.capture()  # the next frame renders into a new buffer
    np.testing.assert_array_equal(view, expected)
