"""Open a `granchain reproduce` report in headless Chromium, as a reader would.

Checks that every figure loads (decoded, nonzero size) and that the page has no
horizontal overflow at a laptop's width, and saves a full-page screenshot to look at.
Needs Chromium (`apt-get install chromium`); the report itself needs nothing remote.

    python scripts/check_report.py paper/report.html [--screenshot report.png]
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

PROBE = """<script>
window.addEventListener("load", () => {
  const broken = [...document.images].filter(i => !i.complete || i.naturalWidth === 0);
  document.body.dataset.images = document.images.length;
  document.body.dataset.broken = broken.map(i => i.getAttribute("src")).join(" ");
  document.body.dataset.overflow = document.documentElement.scrollWidth > window.innerWidth;
});
</script>"""


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return name
    raise SystemExit("check_report: Chromium not found (apt-get install chromium)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", type=Path)
    parser.add_argument("--screenshot", type=Path, default=None)
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=16000,
                        help="screenshot height [px] (the whole report, with room)")
    args = parser.parse_args()
    browser = chromium()
    report = args.report.resolve()
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files",
             f"--window-size={args.width},900", "--virtual-time-budget=10000"]
    with tempfile.TemporaryDirectory(dir=report.parent) as tmp:
        probe = Path(tmp) / "probe.html"
        html = report.read_text()
        html = html.replace("<head>", f'<head><base href="{report.parent.as_uri()}/">', 1)
        probe.write_text(html.replace("</body>", PROBE + "</body>", 1))
        dom = subprocess.run([browser, *flags, "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=120).stdout
    body = re.search(r"<body([^>]*)>", dom)
    if body is None:
        raise SystemExit("check_report: Chromium returned no page")
    attrs = dict(re.findall(r'data-(\w+)="([^"]*)"', body.group(1)))
    images, broken = int(attrs.get("images", 0)), attrs.get("broken", "")
    print(f"{images} images, {len(broken.split()) if broken else 0} not loaded"
          + (f": {broken}" if broken else "") + f"; horizontal overflow: {attrs.get('overflow')}")
    if args.screenshot:
        subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu",
                        "--hide-scrollbars", f"--window-size={args.width},{args.height}",
                        f"--screenshot={args.screenshot.resolve()}", report.as_uri()],
                       capture_output=True, timeout=120)
        print(f"screenshot {args.screenshot}")
    sys.exit(1 if broken or images == 0 or attrs.get("overflow") == "true" else 0)


if __name__ == "__main__":
    main()
