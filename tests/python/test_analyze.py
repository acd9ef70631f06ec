"""roughscan.analyze and the stage classes against the `roughscan analyze` verb."""
import json

import numpy as np
import pytest

import roughscan
from conftest import cli

SCALES = [0.01, 0.02, 0.05]


def random_walk(n, seed, gap=True):
    """A seeded Brownian profile at 1 mm spacing, with a run of missing heights."""
    rng = np.random.default_rng(seed)
    x = np.arange(n) * 1e-3
    z = np.cumsum(rng.normal(0.0, 1e-4, n))
    if gap:
        z[n // 3 : n // 3 + 20] = np.nan
    return x, z


def write_csv(path, x, z):
    # repr() is the shortest round-trip text, so the verb parses the very same doubles.
    with open(path, "w") as f:
        f.write("x_m,z_m\n")
        for a, b in zip(x, z):
            f.write(f"{a!r},{'' if np.isnan(b) else repr(b)}\n")


@pytest.mark.parametrize("detrend", ["ls", "huber"])
def test_same_json_as_the_verb(exe, tmp_path, detrend):
    x, z = random_walk(3000, seed=11)
    csv = tmp_path / "p.csv"
    write_csv(csv, x, z)
    rc, out, err = cli(exe, "analyze", csv, "--scales-m", ",".join(map(str, SCALES)),
                       "--detrend", detrend)
    assert rc == 0, err
    assert roughscan.analyze(x, z, scales_m=SCALES, detrend=detrend, name=str(csv)) == json.loads(out)


def test_default_scales_are_the_verbs(exe, tmp_path):
    x, z = random_walk(2000, seed=12, gap=False)
    csv = tmp_path / "p.csv"
    write_csv(csv, x, z)
    rc, out, err = cli(exe, "analyze", csv)
    assert rc == 0, err
    got = roughscan.analyze(x, z, name=str(csv))
    assert got == json.loads(out)
    assert got["profile"] == str(csv) and got["detrend"] == "ls"


def test_lists_and_float32_are_converted():
    x, z = random_walk(1000, seed=13, gap=False)
    ref = roughscan.analyze(x, z, scales_m=SCALES)
    assert roughscan.analyze(list(x), list(z), scales_m=SCALES) == ref
    f32 = roughscan.analyze(x.astype(np.float32), z.astype(np.float32), scales_m=SCALES)
    assert f32["samples"] == 1000
    np.testing.assert_allclose(f32["std_m"], ref["std_m"], rtol=1e-3)


def test_white_noise_has_its_variance():
    # Independent truth: detrending a line from n iid samples of variance s^2 leaves
    # (n - 2) / n s^2 on average.
    rng = np.random.default_rng(5)
    n, s = 200_000, 1e-3
    x = np.arange(n) * 1e-3
    z = 0.1 * x + rng.normal(0.0, s, n)
    r = roughscan.analyze(x, z, scales_m=[0.02])
    w = r["window_samples"][0]
    assert r["variance_m2"][0] == pytest.approx((w - 2) / w * s * s, rel=0.01)


def test_bad_input_messages_match_the_verb(exe, tmp_path):
    # A scale narrower than 3 samples: the same line as the verb, named by `name`.
    x, z = random_walk(100, seed=14, gap=False)
    csv = tmp_path / "p.csv"
    write_csv(csv, x, z)
    rc, _, err = cli(exe, "analyze", csv, "--scales-m", "0.001,0.01")
    assert rc == 2
    with pytest.raises(ValueError) as e:
        roughscan.analyze(x, z, scales_m=[0.001, 0.01], name=str(csv))
    assert err.strip() == "roughscan: error: " + str(e.value)
    assert "each scale needs >= 3 samples" in str(e.value)


def test_array_faults_name_the_sample():
    x = np.array([0.0, 0.001, 0.001, 0.003])
    with pytest.raises(ValueError, match=r"^array\[2\]: x_m 0.001 repeats sample 1; x must be strictly monotonic$"):
        roughscan.analyze(x, np.zeros(4))
    x = np.array([0.0, 0.001, 0.0005, 0.003])
    with pytest.raises(ValueError, match=r"^p\[2\]: x_m 0.0005 decreases after 0.001 \(sample 1\)"):
        roughscan.analyze(x, np.zeros(4), name="p")
    with pytest.raises(ValueError, match=r"^array: x_m has 4 samples but z_m has 3$"):
        roughscan.analyze(np.arange(4.0), np.zeros(3))
    with pytest.raises(ValueError, match=r"^array: no finite z_m among 5 samples"):
        roughscan.analyze(np.arange(5.0), np.full(5, np.nan))
    with pytest.raises(ValueError, match=r"^detrend must be one of \{ls,huber,tukey,theil-sen\}, got 'median'$"):
        roughscan.analyze(np.arange(5.0), np.zeros(5), detrend="median")
    with pytest.raises(ValueError, match=r"^scales_m: scales must be strictly increasing$"):
        roughscan.analyze(np.arange(5.0), np.zeros(5), scales_m=[0.2, 0.1])
    with pytest.raises(ValueError, match=r"^x_m: expected a 1-D array, got 2 dimensions$"):
        roughscan.analyze(np.zeros((3, 3)), np.zeros(9))


def test_multiscale_variance_class_matches_analyze():
    x, z = random_walk(5000, seed=15)
    mv = roughscan.MultiscaleVariance(SCALES, "ls")
    r = mv.compute(x, z)
    a = roughscan.analyze(x, z, scales_m=SCALES)
    assert list(r["variance_m2"]) == a["variance_m2"]
    assert list(r["windows"]) == a["windows"]
    assert r["dx_m"] == a["dx_m"]
    assert mv.scales_m == SCALES


def test_running_average_is_the_mean_of_the_last_frames():
    avg = roughscan.RunningAverage(frames=3, scales=2)
    for v in ([1.0, np.nan], [2.0, 4.0], [3.0, 6.0], [4.0, 8.0]):
        avg.add(v)
    np.testing.assert_array_equal(avg.mean(), [3.0, 6.0])
    assert avg.count == 3
    with pytest.raises(ValueError, match="expected 2 variances, got 3"):
        avg.add([1.0, 2.0, 3.0])
