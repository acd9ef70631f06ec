#!/usr/bin/env python3
"""report.html in a real browser (issue 20): a small quickstart run, its report.html opened
in Debian's headless Chromium.

Usage: report_browser_test.py ROUGHSCAN_EXE SOURCE_DIR   (exit 0 pass, 1 fail, 77 skip)

Asserted:
  - every <img> of the page loaded (complete and naturalWidth > 0, read back from the DOM
    Chromium dumps after the load event: a script added to a copy of the page records it);
  - the screenshot is not blank (many non-white pixels, several grey levels);
  - the figures are on screen: against a render of the same page with every image hidden
    (visibility: hidden, so the layout is the same), the screenshot has at least 3 % more
    of its area non-white (the camera frame alone is about 9 %) and three times the
    coloured pixels (the stripe frame's dots, the figures' curves; text is black on white).
  - what the page says, read from the DOM Chromium built (the text a reader sees, tags
    stripped): the scenario's name and description, its key settings, a verdict line per
    check (PASS/FAIL), the warnings' section, the roughness table with signed errors, the
    profile parameters, and the links to report.json and series.csv;
  - a run with --no-figures still writes report.html, and in Chromium it has the same
    sections, no image, and says why there are no figures.
Skipped (77, with the reason) only when chromium is not installed or cannot start here.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

SKIP = 77
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
         "--hide-scrollbars", "--window-size=1000,4000", "--virtual-time-budget=5000"]
LOADED_SCRIPT = ("<script>window.addEventListener('load',()=>{document.body.setAttribute("
                 "'data-images',[...document.images].map(i=>i.complete&&i.naturalWidth>0)"
                 ".join(','))})</script>")


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def chromium(args, timeout=120):
    return subprocess.run([CHROMIUM] + FLAGS + args, capture_output=True, text=True, timeout=timeout)


def pixels(path):
    # PNG decoding through matplotlib (python3-matplotlib, a bootstrap package).
    import matplotlib.image
    image = matplotlib.image.imread(path)
    return image[..., :3]


def page_text(dom):
    """The text of a DOM dump, tags stripped, blanks folded, entities of the page decoded."""
    import html as html_module
    body = re.sub(r"(?s)<(script|style)[^>]*>.*?</\1>", " ", dom)
    return " ".join(html_module.unescape(re.sub(r"<[^>]+>", " ", body)).split())


def check_text(text, what):
    """The sections a reader needs, in the text Chromium rendered for `what`."""
    needed = ["quickstart", "The default scenario", "Key settings", "sensor.laser.power_mw",
              "report.json", "series.csv", "PASS roughness.relative_error.20mm",
              "height RMSE", "error vs ground", "scaling exponent (Hurst)", "Ra (mm)"]
    missing = [n for n in needed if n not in text]
    if missing:
        fail(f"{what}: the page does not say {missing}")
    # Signed errors in plain numbers: every error cell carries its sign, no e-notation.
    errors = re.findall(r" ([+-]\d+\.\d) %", text)
    if len(errors) < 8:
        fail(f"{what}: fewer than 8 signed errors in the roughness table ({errors})")
    e_notation = re.search(r".{0,20}\de[+-]\d.{0,10}", text)
    if e_notation:
        fail(f"{what}: a number in e-notation: {e_notation.group(0)}")


def main():
    exe, source = sys.argv[1], sys.argv[2]
    if not os.access(CHROMIUM, os.X_OK):
        print(f"SKIP: {CHROMIUM} not found (apt-get install chromium; scripts/bootstrap installs it)")
        return SKIP
    tmp = tempfile.mkdtemp(prefix="roughscan_browser_")
    try:
        # A small run (8 frames of a small terrain) with its figures.
        out = os.path.join(tmp, "run")
        run = subprocess.run([exe, "run", os.path.join(source, "scenarios", "quickstart.yaml"),
                              "--frames", "8", "--set", "terrain.size_m=[1.0, 0.6]", "--quiet",
                              "--out", out], capture_output=True, text=True, cwd=source)
        if run.returncode != 0:
            fail(f"roughscan run exited {run.returncode}: {run.stderr.strip()}")
        html = open(os.path.join(out, "report.html"), encoding="utf-8").read()
        images = re.findall(r"<img src='([^']+)'", html)
        if "stripe_frame.png" not in images:
            fail(f"report.html embeds no stripe_frame.png (images: {images})")
        # The page with the load recorder, and the same page with its images hidden.
        with open(os.path.join(out, "probe.html"), "w", encoding="utf-8") as f:
            f.write(html.replace("</body>", LOADED_SCRIPT + "</body>"))
        with open(os.path.join(out, "hidden.html"), "w", encoding="utf-8") as f:
            f.write(html.replace("</style>", "img{visibility:hidden}</style>"))
        shot, hidden_shot = os.path.join(tmp, "page.png"), os.path.join(tmp, "hidden.png")
        probe = chromium([f"--screenshot={shot}", "--dump-dom", "file://" + os.path.join(out, "probe.html")])
        if not os.path.exists(shot):
            reason = (probe.stderr.strip().splitlines() or ["no output"])[-1]
            print(f"SKIP: chromium could not start here, even with --no-sandbox ({reason})")
            return SKIP
        chromium([f"--screenshot={hidden_shot}", "file://" + os.path.join(out, "hidden.html")])
        # Every image loaded.
        m = re.search(r'data-images="([^"]*)"', probe.stdout)
        if not m:
            fail("the DOM Chromium dumped has no load record (the load event did not fire)")
        flags = m.group(1).split(",")
        if len(flags) != len(images) or not all(f == "true" for f in flags):
            fail(f"images loaded {flags} for {images}")
        # Not blank, and the figures visible: coloured pixels against the hidden render.
        page, bare = pixels(shot), pixels(hidden_shot)
        non_white = float((page.min(axis=2) < 0.9).mean())
        non_white_bare = float((bare.min(axis=2) < 0.9).mean())
        levels = len({round(float(v), 2) for v in page[::7, ::7].ravel()})
        coloured = float(((page.max(axis=2) - page.min(axis=2)) > 0.15).mean())
        coloured_bare = float(((bare.max(axis=2) - bare.min(axis=2)) > 0.15).mean())
        print(f"report.html: {len(images)} images loaded; screenshot {page.shape[1]}x{page.shape[0]}: "
              f"non-white {100 * non_white:.1f} % with images vs {100 * non_white_bare:.1f} % hidden, "
              f"coloured {100 * coloured:.2f} % vs {100 * coloured_bare:.2f} %, {levels} grey levels")
        if non_white < 0.02 or levels < 10:
            fail("the screenshot is blank")
        # The camera frame alone covers about 9 % of this screenshot; its dots are coloured.
        if non_white - non_white_bare < 0.03 or coloured < 3 * coloured_bare:
            fail("the figures are not on screen (the page barely differs from the one with its "
                 "images hidden)")
        check_text(page_text(probe.stdout), "report.html")
        # Without figures: the page is still written and says why it has no figure.
        bare_out = os.path.join(tmp, "bare")
        run = subprocess.run([exe, "run", os.path.join(source, "scenarios", "quickstart.yaml"),
                              "--frames", "8", "--set", "terrain.size_m=[1.0, 0.6]", "--quiet",
                              "--no-figures", "--out", bare_out], capture_output=True, text=True,
                             cwd=source)
        if run.returncode != 0:
            fail(f"roughscan run --no-figures exited {run.returncode}: {run.stderr.strip()}")
        bare_page = os.path.join(bare_out, "report.html")
        if not os.path.exists(bare_page):
            fail("a run with --no-figures wrote no report.html")
        dom = chromium(["--dump-dom", "file://" + bare_page]).stdout
        if "<img" in dom:
            fail("the --no-figures page shows an image")
        text = page_text(dom)
        check_text(text, "report.html of --no-figures")
        if "No figures in this run" not in text:
            fail("the --no-figures page does not say why it has no figures")
        print("report.html: the text a reader needs is on both pages")
        print("PASS")
        return 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
