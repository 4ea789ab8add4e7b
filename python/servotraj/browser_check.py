"""Check an HTML report as a reader would get it: every image present and loading.

Two checks:

- :func:`check_references` reads the page itself: every ``<img>``, ``<link>``, ``<script>`` and
  local ``<a>`` must point at an embedded image that decodes (PNG, GIF, JPEG or SVG) or at a file
  that exists beside the page. No browser needed.
- :func:`render` opens the page in headless Chromium (Debian's ``chromium``), waits for it to load
  and reports, from inside the browser, how many images there are and which have no pixels
  (``naturalWidth == 0``). It can also save a screenshot.

``python -m servotraj.browser_check PAGE.html [--screenshot FILE.png]`` runs both and exits 1 on
any problem (``make report-check`` does this on the demo's report).
"""
from __future__ import annotations

import argparse
import base64
import binascii
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from typing import List, Optional, Sequence, Tuple
from urllib.parse import unquote, urlparse

from .errors import ServotrajError

__all__ = ["check_references", "render", "find_chromium", "BrowserResult", "main"]

_MAGIC = {"image/png": b"\x89PNG\r\n\x1a\n", "image/gif": b"GIF8", "image/jpeg": b"\xff\xd8\xff"}
_PROBE_ID = "servotraj-browser-probe"
_PROBE = f"""<script>
window.addEventListener('load', function () {{
  var imgs = Array.prototype.slice.call(document.images);
  var broken = imgs.filter(function (i) {{ return !(i.complete && i.naturalWidth > 0); }})
                   .map(function (i) {{ return i.alt || i.src.slice(0, 80); }});
  var out = document.createElement('pre');
  out.id = '{_PROBE_ID}';
  out.textContent = JSON.stringify({{images: imgs.length, broken: broken, title: document.title,
    height: document.documentElement.scrollHeight,
    sizes: imgs.map(function (i) {{ return [i.naturalWidth, i.naturalHeight]; }})}});
  document.body.appendChild(out);
}});
</script>"""


class _Refs(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.refs: List[Tuple[str, str]] = []  # (tag, url)

    def handle_starttag(self, tag: str, attrs: List[Tuple[str, Optional[str]]]) -> None:
        a = dict(attrs)
        for name in {"img": ("src",), "script": ("src",), "link": ("href",), "a": ("href",),
                     "source": ("src",)}.get(tag, ()):
            if a.get(name):
                self.refs.append((tag, a[name] or ""))


def check_references(page: Path | str) -> List[str]:
    """Problems with what ``page`` refers to: undecodable embedded images, missing local files."""
    page = Path(page)
    parser = _Refs()
    parser.feed(page.read_text(encoding="utf-8"))
    problems = []
    images = 0
    for tag, url in parser.refs:
        if tag == "img":
            images += 1
        if url.startswith("data:"):
            m = re.match(r"data:([^;,]+)(;base64)?,(.*)", url, re.S)
            if not m:
                problems.append(f"<{tag}>: malformed data URI {url[:40]}...")
                continue
            kind, is_b64, payload = m.groups()
            try:
                raw = base64.b64decode(payload, validate=True) if is_b64 else unquote(payload).encode()
            except (binascii.Error, ValueError):
                problems.append(f"<{tag}>: data URI of {kind} is not valid base64")
                continue
            magic = _MAGIC.get(kind)
            if tag == "img" and kind not in _MAGIC and kind != "image/svg+xml":
                problems.append(f"<img>: embedded {kind} is not an image type a browser shows")
            elif magic and not raw.startswith(magic):
                problems.append(f"<{tag}>: embedded {kind} does not start like a {kind} file")
            elif len(raw) == 0:
                problems.append(f"<{tag}>: embedded {kind} is empty")
            continue
        parsed = urlparse(url)
        if parsed.scheme in ("http", "https", "mailto") or url.startswith("#"):
            continue
        path = Path(unquote(parsed.path)) if parsed.scheme == "file" else page.parent / unquote(parsed.path)
        if parsed.path and not path.exists():
            problems.append(f"<{tag}>: {url} does not exist (looked for {path})")
    if images == 0:
        problems.append("the page has no images")
    return problems


def find_chromium() -> Optional[str]:
    """Path of a Chromium (or Chrome) executable, or None."""
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


@dataclass
class BrowserResult:
    """What the page looked like from inside the browser after loading."""

    images: int  #: number of <img> elements
    broken: List[str] = field(default_factory=list)  #: alt text (or start of src) of images without pixels
    title: str = ""  #: the document title
    height_px: int = 0  #: height of the laid-out page
    sizes: List[Tuple[int, int]] = field(default_factory=list)  #: natural size of each image


def render(page: Path | str, screenshot: Optional[Path | str] = None, timeout_s: float = 120.0,
           width_px: int = 1280) -> BrowserResult:
    """Load ``page`` in headless Chromium; return what the probe saw (ServotrajError if no browser runs)."""
    page = Path(page).resolve()
    chromium = find_chromium()
    if chromium is None:
        raise ServotrajError("no chromium executable on PATH (Debian package: chromium)")
    text = page.read_text(encoding="utf-8")
    probe_text = text.replace("</body>", _PROBE + "</body>", 1) if "</body>" in text else text + _PROBE
    # The probe copy sits beside the page so that relative references resolve the same way.
    fd, probe_name = tempfile.mkstemp(prefix=".probe-", suffix=".html", dir=page.parent)
    os.close(fd)
    probe = Path(probe_name)
    profile = tempfile.mkdtemp(prefix="servotraj-chromium-")
    try:
        probe.write_text(probe_text, encoding="utf-8")
        common = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                  "--no-first-run", "--hide-scrollbars", f"--user-data-dir={profile}",
                  "--virtual-time-budget=15000"]
        r = subprocess.run(common + [f"--window-size={width_px},900", "--dump-dom", probe.as_uri()],
                           capture_output=True, text=True, timeout=timeout_s)
        m = re.search(rf'<pre id="{_PROBE_ID}">(.*?)</pre>', r.stdout, re.S)
        if r.returncode != 0 or not m:
            tail = " | ".join(r.stderr.strip().splitlines()[-3:])
            raise ServotrajError(f"chromium did not render {page} (exit {r.returncode}): {tail}")
        import html as _html

        seen = json.loads(_html.unescape(m.group(1)))
        result = BrowserResult(int(seen["images"]), list(seen["broken"]), str(seen.get("title", "")),
                               int(seen.get("height", 0)), [tuple(s) for s in seen.get("sizes", [])])
        if screenshot is not None:
            height = max(600, min(result.height_px, 32000))
            subprocess.run(common + [f"--screenshot={Path(screenshot).resolve()}", f"--window-size={width_px},{height}",
                                     page.as_uri()], capture_output=True, text=True, timeout=timeout_s, check=False)
        return result
    finally:
        probe.unlink(missing_ok=True)
        shutil.rmtree(profile, ignore_errors=True)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Check the page's references, then render it; exit 1 on any problem, 2 if it cannot be checked."""
    p = argparse.ArgumentParser(prog="python -m servotraj.browser_check", description=__doc__.splitlines()[0])
    p.add_argument("page", help="the HTML page (e.g. out/demo/report/report.html)")
    p.add_argument("--screenshot", metavar="FILE.png", help="also save a full-page screenshot")
    args = p.parse_args(argv)
    page = Path(args.page)
    if not page.is_file():
        print(f"browser_check: {page}: not found", file=sys.stderr)
        return 2
    problems = check_references(page)
    for line in problems:
        print(f"{page}: {line}", file=sys.stderr)
    try:
        seen = render(page, args.screenshot)
    except (ServotrajError, OSError, subprocess.TimeoutExpired) as e:
        print(f"browser_check: cannot render in a browser: {e}", file=sys.stderr)
        return 2 if not problems else 1
    for name in seen.broken:
        print(f"{page}: image did not load in chromium: {name}", file=sys.stderr)
    print(f"{page}: {seen.images} images, {len(seen.broken)} broken, page {seen.height_px} px high")
    return 1 if (problems or seen.broken) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
