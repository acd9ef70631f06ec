"""`cmake --install` puts the package into the Python site folder under the prefix, where
Debian's interpreter imports it (outside the build tree)."""
import os
import subprocess
import sys
import sysconfig

import pytest

from conftest import ROOT


def test_installed_package_imports(tmp_path):
    build = os.environ.get("ROUGHSCAN_BUILD_DIR", str(ROOT / "build"))
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix), "--component", "python"],
                   check=True, capture_output=True)
    leaf = "dist-packages" if "deb_system" in sysconfig.get_scheme_names() else "site-packages"
    site = prefix / "lib" / f"python{sys.version_info[0]}.{sys.version_info[1]}" / leaf
    assert (site / "roughscan" / "__init__.pyi").exists()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    out = subprocess.run(
        [sys.executable, "-c",
         "import roughscan, numpy; print(roughscan.__file__); "
         "print(roughscan.analyze(numpy.arange(50) * 1e-3, numpy.zeros(50), scales_m=[0.01])['variance_m2'])"],
        cwd=tmp_path, env=env, check=True, capture_output=True, text=True).stdout.split("\n")
    assert out[0].startswith(str(site))
    assert out[1] == "[0.0]"
