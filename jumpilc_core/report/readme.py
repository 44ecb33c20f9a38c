"""The README's generated blocks: every number in README.md comes from a file ``jumpilc report`` wrote.

A block is written in README.md as::

    <!-- generated: figures/table2.md -->
    ...the file's content, verbatim...
    <!-- end generated -->

:func:`update` rewrites every block from its file (``jumpilc report --readme README.md``);
:func:`stale_blocks` lists the blocks whose text differs from their file (a test runs it, so a
README that quotes an old number fails the suite).
"""

from __future__ import annotations

import re
from pathlib import Path

from ..io import files

_BLOCK = re.compile(r"(<!-- generated: (?P<path>[^ ]+) -->\n)(?P<body>.*?)(<!-- end generated -->)", re.S)


def _content(root: Path, rel: str) -> str:
    path = root / rel
    if not path.is_file():
        raise FileNotFoundError(f"README block names {rel}, which does not exist under {root}")
    text = path.read_text()
    return text if text.endswith("\n") else text + "\n"


def blocks(readme: str | Path) -> list[tuple[str, str]]:
    """(file, quoted text) of each generated block of a README."""
    return [(m["path"], m["body"]) for m in _BLOCK.finditer(Path(readme).read_text())]


def stale_blocks(readme: str | Path, root: str | Path | None = None) -> list[str]:
    """The files whose README block differs from the file's content (empty: the README is current)."""
    readme = Path(readme)
    root = Path(root) if root else readme.parent
    return [rel for rel, body in blocks(readme) if body != _content(root, rel)]


def update(readme: str | Path, root: str | Path | None = None) -> Path:
    """Rewrite every generated block of ``readme`` from its file (paths relative to ``root``, default its folder)."""
    readme = Path(readme)
    root = Path(root) if root else readme.parent
    text = _BLOCK.sub(lambda m: m.group(1) + _content(root, m["path"]) + m.group(4), readme.read_text())
    return files.atomic_write_bytes(readme, text.encode())
