"""Writes the browser's first-frame font: egui's Ubuntu-Light
(assets/fonts/, from epaint_default_fonts 0.37) cut down to Basic Latin,
Latin-1 and the other characters CLPT Lab's own text and egui's widgets use.
The full fonts (Ubuntu-Light, and Hack for monospace) are fetched when the
app starts (src/shell/fonts.rs), so text typed or opened that needs more
glyphs gets them. Hinting and layout tables are kept, so the glyphs render
as the full font's do.

    python3 -m venv /tmp/ftv && /tmp/ftv/bin/pip install fonttools
    /tmp/ftv/bin/python scripts/make_fonts.py

src/shell/fonts.rs (its tests) fails when a character of the sources is not covered: run this
again and commit assets/first_font/.
"""

import glob
import os
import sys

from fontTools import subset

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

RANGES = [
    (0x20, 0x7E),  # Basic Latin
    (0xA0, 0xFF),  # Latin-1 Supplement
]


def source_characters():
    """Every non-ASCII character in the app's sources and assets, and in egui's widgets' text."""
    paths = []
    for pattern in ["src/**/*.rs", "crates/*/src/**/*.rs", "assets/**/*.json"]:
        paths += glob.glob(os.path.join(ROOT, pattern), recursive=True)
    chars = set()
    for p in paths:
        with open(p, encoding="utf-8") as f:
            chars |= {c for c in f.read() if ord(c) > 0x7E}
    # egui's own widget text (ellipsis, bullets, check marks, menu arrows).
    chars |= set("…•✔⏴⏵⏶⏷🗙⚠⟲↔↕⌘⌥⇧⌃")
    return chars


def main():
    unicodes = {u for a, b in RANGES for u in range(a, b + 1)} | {ord(c) for c in source_characters()}
    out = os.path.join(ROOT, "assets", "first_font")
    os.makedirs(out, exist_ok=True)
    for name in ["Ubuntu-Light"]:
        opts = subset.Options()
        opts.layout_features = ["*"]
        opts.name_IDs = ["*"]
        opts.notdef_outline = True
        font = subset.load_font(os.path.join(ROOT, "assets", "fonts", f"{name}.ttf"), opts)
        sub = subset.Subsetter(opts)
        sub.populate(unicodes=sorted(unicodes))
        sub.subset(font)
        path = os.path.join(out, f"{name}.ttf")
        subset.save_font(font, path, opts)
        print(path, os.path.getsize(path), "bytes")


if __name__ == "__main__":
    sys.exit(main())
