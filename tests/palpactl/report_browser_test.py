#!/usr/bin/env python3
"""palpactl report of a shared trace, opened in headless Chromium (Debian's `chromium`).

Usage: report_browser_test.py PALPACTL TRACE OUTDIR RUN_REPORT_HPP

Writes OUTDIR/report.html with `palpactl report --trace TRACE`, takes a 1200x3000 screenshot
(OUTDIR/report.png, kept as the test's artefact: its path is printed) and dumps the DOM. Fails
when the screenshot is blank (too small, one colour, almost all background) or when the DOM lacks
a section of run_report.hpp's kReportSections or a section's plot. Exit 77 (skipped) only when
PALPA_SKIP_BROWSER=1; a missing chromium is a failure that says how to install it.
"""
import collections
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

TIMEOUT_S = 40


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def section_ids(header):
    """The ids of kReportSections in run_report.hpp: one list for the page and its tests."""
    with open(header, encoding="utf-8") as f:
        text = f.read()
    m = re.search(r"kReportSections\s*=\s*\{([^}]*)\}", text)
    if not m:
        fail(header + ": no kReportSections list")
    ids = re.findall(r'"([^"]+)"', m.group(1))
    if not ids:
        fail(header + ": kReportSections is empty")
    return ids


def decode_png(path):
    """(width, height, sampled RGB pixels) of an 8-bit RGB or RGBA PNG, every 10th row."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(path + ": not a PNG")
    pos, idat, ihdr = 8, [], None
    while pos + 8 <= len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
    if ihdr is None:
        fail(path + ": no IHDR chunk")
    width, height, depth, colour_type, _, _, interlace = ihdr
    if depth != 8 or colour_type not in (2, 6) or interlace != 0:
        fail(f"{path}: PNG depth {depth}, colour type {colour_type}, interlace {interlace}: "
             "this test decodes 8-bit RGB/RGBA without interlace only")
    bpp = 3 if colour_type == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = width * bpp
    if len(raw) != height * (stride + 1):
        fail(f"{path}: {len(raw)} bytes of image data for {width}x{height}")
    prev = bytearray(stride)
    pixels = []
    for y in range(height):
        start = y * (stride + 1)
        kind = raw[start]
        line = bytearray(raw[start + 1:start + 1 + stride])
        if kind == 1:  # Sub
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 255
        elif kind == 2:  # Up
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif kind == 3:  # Average
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 255
        elif kind == 4:  # Paeth
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif kind != 0:
            fail(f"{path}: row {y}: unknown PNG filter {kind}")
        if y % 10 == 0:
            pixels.extend(bytes(line[x:x + 3]) for x in range(0, stride, bpp * 2))
        prev = line
    return width, height, pixels


def main():
    if len(sys.argv) != 5:
        fail(__doc__)
    palpactl, trace, outdir, header = sys.argv[1:]
    if os.environ.get("PALPA_SKIP_BROWSER") == "1":
        print("skipped: PALPA_SKIP_BROWSER=1")
        sys.exit(77)
    chromium = shutil.which("chromium")
    if chromium is None:
        fail("chromium is not installed: `apt-get install chromium` (tools/packages.txt), or set "
             "PALPA_SKIP_BROWSER=1 to skip this test")
    ids = section_ids(header)
    os.makedirs(outdir, exist_ok=True)
    html = os.path.join(outdir, "report.html")
    png = os.path.join(outdir, "report.png")
    for stale in (html, png):
        if os.path.exists(stale):
            os.remove(stale)
    r = subprocess.run([palpactl, "report", "--trace", trace, "-o", html],
                       capture_output=True, text=True, timeout=TIMEOUT_S, check=False)
    if r.returncode != 0:
        fail(f"palpactl report exited {r.returncode}: {r.stderr.strip()}")
    url = "file://" + os.path.abspath(html)
    base = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
            "--user-data-dir=" + os.path.join(outdir, "chromium-profile"),
            "--window-size=1200,3000"]
    shot = subprocess.run(base + ["--screenshot=" + png, url], capture_output=True, text=True,
                          timeout=TIMEOUT_S, check=False)
    if shot.returncode != 0 or not os.path.exists(png):
        fail(f"chromium --screenshot exited {shot.returncode}: {shot.stderr.strip()[-2000:]}")
    print("screenshot: " + png)
    size = os.path.getsize(png)
    width, height, pixels = decode_png(png)
    counts = collections.Counter(pixels)
    colours = len(counts)
    share = counts.most_common(1)[0][1] / len(pixels) if pixels else 1.0
    print(f"{width}x{height}, {size} bytes, {colours} colours in the sampled pixels, "
          f"background {share:.1%}")
    if (width, height) != (1200, 3000):
        fail(f"screenshot is {width}x{height}, not 1200x3000")
    if size < 20000:
        fail(f"screenshot is only {size} bytes: blank?")
    if colours < 50:
        fail(f"screenshot has {colours} colours: blank?")
    if share > 0.97:
        fail(f"screenshot is {share:.1%} one colour: blank?")

    dom = subprocess.run(base + ["--dump-dom", url], capture_output=True, text=True,
                         timeout=TIMEOUT_S, check=False)
    if dom.returncode != 0:
        fail(f"chromium --dump-dom exited {dom.returncode}: {dom.stderr.strip()[-2000:]}")
    text = dom.stdout
    for section in ids:
        m = re.search(r'<section id="' + re.escape(section) + r'">(.*?)</section>', text, re.S)
        if m is None:
            fail(f"the DOM has no section id={section}")
        if "<svg" not in m.group(1) and "<table" not in m.group(1):
            fail(f"section {section} has neither a plot nor a table")
    plots = len(re.findall(r'<svg[^>]*class="plot"', text))
    if plots < 11:
        fail(f"the DOM has {plots} plots with data, the report of {trace} has 11")
    if "<script" in text:
        fail("the DOM holds a script")
    print(f"DOM: sections {', '.join(ids)}; {plots} plots with data")


if __name__ == "__main__":
    main()
