#!/usr/bin/env python3
"""Headless Chromium check of the replay's plots and overlay (REQ-SIM-004).

Simulates a short wrist approach, replays it with the paper's scenario A,
renders every distance plot and the replay page with headless Chromium, and
checks the screenshots: not blank, the S_d and S_d_red lines drawn, orange
(reduced speed) and red (stopped) shading present, the distance curve drawn;
the bands say who decided: solid in the deciding pair's plot (r_wrist), pale
in the other pair's (nose), hatched where a missing keypoint decided; the
strip of frames where the pair's keypoint was missing is drawn.
Usage: test_plots_chromium.py SSM CONFIG
Verifies: REQ-SIM-004
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

from PIL import Image


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("test_plots_chromium: no chromium on PATH (scripts/setup.sh browser installs it)")


def shot(url, png, size):
    cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           f"--window-size={size[0]},{size[1]}", f"--screenshot={png}", url]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    return Image.open(png).convert("RGB")


def count(img, pred):
    return sum(1 for p in img.getdata() if pred(p))


def near(c, want, tol=28):
    return all(abs(a - b) <= tol for a, b in zip(c, want))


def main():
    ssm, config = sys.argv[1], sys.argv[2]
    tmp = tempfile.mkdtemp(prefix="ssm_plots_")
    try:
        session, out = os.path.join(tmp, "session"), os.path.join(tmp, "replay")
        subprocess.run([ssm, "simulate", "--script", "wrist", "--fps", "5", "--out", session], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        subprocess.run([ssm, "replay", session, "--config", config, "--out", out], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        summary = json.load(open(os.path.join(out, "summary.json")))
        assert summary["first_stop_t"] is not None and summary["first_reduced_t"] is not None, summary
        failures = []
        for svg in summary["plots"]:
            text = open(os.path.join(out, svg)).read()
            # The wrist decided scenario A's slowdowns: its bands are solid, the nose's pale.
            mine = "r_wrist" in svg
            band = "" if mine else " other"
            for cls in ('class="s_d"', 'class="s_d_red"', 'class="distance"', f'class="reduced{band}"',
                        f'class="stop{band}"', 'class="stop missing"', 'class="gap"'):
                if cls not in text:
                    failures.append(f"{svg}: no {cls} element")
            img = shot("file://" + os.path.join(out, svg), os.path.join(tmp, svg + ".png"), (1080, 420))
            total = img.width * img.height
            ink = count(img, lambda p: p != (255, 255, 255))
            reduced, stop = ((255, 225, 179), (245, 178, 178)) if mine else ((255, 243, 224), (251, 230, 230))
            stats = {
                "non-white": ink,
                "S_d line (#c00000)": count(img, lambda p: near(p, (192, 0, 0), 40)),
                "S_d_red line (#e07000)": count(img, lambda p: near(p, (224, 112, 0), 40)),
                "distance curve (#1040c0)": count(img, lambda p: near(p, (16, 64, 192), 40)),
                "reduced shading": count(img, lambda p: near(p, reduced, 5 if not mine else 12)),
                "stop shading": count(img, lambda p: near(p, stop, 5 if not mine else 14)),
                "missing-keypoint strip (#404040)": count(img, lambda p: near(p, (64, 64, 64), 10)),
            }
            print(f"{svg}: {img.width}x{img.height}, " + ", ".join(f"{k} {v}" for k, v in stats.items()))
            if ink < 0.05 * total:
                failures.append(f"{svg}: blank ({ink} of {total} pixels not white)")
            for k, v in stats.items():
                if v < 40:
                    failures.append(f"{svg}: {k} missing ({v} pixels)")
        page = shot("file://" + os.path.join(out, "index.html"), os.path.join(tmp, "index.png"), (900, 1400))
        colours = len(set(page.getdata()))
        print(f"index.html: {colours} colours")
        if colours < 50:
            failures.append(f"index.html renders nearly blank ({colours} colours)")
        overlay = Image.open(os.path.join(out, "overlay.png")).convert("RGB")
        if count(overlay, lambda p: near(p, (60, 220, 60), 30)) < 50:  # BGR (60,220,60): the skeleton
            failures.append("overlay.png: no skeleton drawn")
        for f in failures:
            print("FAIL", f)
        return 1 if failures else 0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
