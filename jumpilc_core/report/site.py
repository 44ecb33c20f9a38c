"""The executed notebooks as a static site: ``make site`` (``jumpilc site``), from a built checkout.

Design
------
* Pages: each executed notebook of ``make figures`` (``build/notebooks/NN_*.ipynb``) converted to HTML by
  nbconvert (its figures are embedded in the notebook's outputs, so each page stands alone).
* ``index.html``: every file of ``figures/`` with the notebook(s) that made it and their Papermill
  parameters, read from ``figures/manifest.json`` (:mod:`jumpilc_core.report.manifest`); PNGs shown as
  thumbnails, tables (``.md``) shown as text, each linked to its notebook's page. The figures are copied
  beside the pages (``site/figures/``), so the folder can be served or opened as it is.
* Everything in it is simulation; the index says so.
"""

from __future__ import annotations

import html
import json
import shutil
from pathlib import Path

from ..io import files

INDEX = "index.html"


def notebook_page(executed: Path, out_dir: Path) -> Path:
    """``out_dir/<notebook>.html``: the executed notebook ``executed`` as HTML (nbconvert, lab template)."""
    import nbformat
    from nbconvert import HTMLExporter

    nb = nbformat.read(str(executed), as_version=4)
    body, _ = HTMLExporter(template_name="lab").from_notebook_node(nb)
    return files.atomic_write_bytes(out_dir / f"{executed.stem}.html", body.encode(), overwrite=True)


def _entry_html(name: str, entry: dict, pages: set[str]) -> str:
    """One output of the manifest: its thumbnail or text, the notebooks that made it (linked) and their parameters."""
    links = []
    for nb in entry.get("made_by", []):
        stem = Path(nb.split(" ")[0]).stem if nb.startswith("notebooks/") else None
        label = html.escape(nb)
        links.append(f'<a href="{stem}.html">{label}</a>' if stem in pages else label)
    params = entry.get("parameters") or {}
    ptxt = "; ".join(f"{html.escape(Path(nb).stem)}: " + html.escape(json.dumps(p, sort_keys=True))
                     for nb, p in params.items())
    if name.endswith(".png"):
        shown = f'<a href="figures/{html.escape(name)}"><img src="figures/{html.escape(name)}" alt="{html.escape(name)}"></a>'
    elif name.endswith(".mp4"):
        shown = (f'<video controls muted loop preload="metadata" src="figures/{html.escape(name)}"></video>'
                 f'<br><a href="figures/{html.escape(name)}">{html.escape(name)}</a>')
    else:
        shown = f'<a href="figures/{html.escape(name)}">{html.escape(name)}</a>'
    return (f'<div class="out"><h3>{html.escape(name)}</h3>{shown}<p class="by">made by {", ".join(links)}</p>'
            + (f'<p class="params">parameters: {ptxt}</p>' if ptxt else "") + "</div>")


_STYLE = """body{font-family:sans-serif;margin:2em;max-width:1400px} .out{display:inline-block;vertical-align:top;
width:420px;margin:0 1em 1.5em 0} .out img,.out video{max-width:400px;border:1px solid #ccc} .by,.params{font-size:80%;color:#444}
.params{word-break:break-all}"""


def index_html(manifest: dict, pages: set[str]) -> str:
    """The index page: the notebooks (linked) and every output with where it came from."""
    nbs = "".join(f'<li><a href="{Path(r["notebook"]).stem}.html">{html.escape(r["notebook"])}</a> '
                  f'({(r.get("duration_s") or 0) / 60:.1f} min)</li>'
                  for r in manifest.get("notebooks", []) if Path(r["notebook"]).stem in pages)
    outs = "".join(_entry_html(name, e, pages) for name, e in sorted(manifest.get("outputs", {}).items()))
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>jumpilc: figures and notebooks</title>"
            f"<style>{_STYLE}</style></head><body><h1>jumpilc: every figure and table, and the notebook that made it"
            f"</h1><p>All results are simulation (MuJoCo; the surrogate is simulation too). Code version "
            f"{html.escape(str(manifest.get('code_version')))}, generated {html.escape(str(manifest.get('generated')))}."
            f"</p><h2>Notebooks</h2><ul>{nbs}</ul><h2>Outputs</h2>{outs}</body></html>")


def build(out: str | Path, notebooks: str | Path = "build/notebooks", figures: str | Path = "figures") -> Path:
    """Build the site into ``out`` (replaced): notebook pages, ``figures/`` copied, ``index.html``; its path."""
    out, notebooks, figures = Path(out), Path(notebooks), Path(figures)
    manifest_path = figures / "manifest.json"
    if not manifest_path.exists():
        raise FileNotFoundError(f"{manifest_path}: no manifest; run `make figures` first (the site is built from it)")
    executed = sorted(notebooks.glob("[0-9][0-9]_*.ipynb"))
    if not executed:
        raise FileNotFoundError(f"{notebooks}: no executed notebooks; run `make figures` first")
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    pages = {notebook_page(p, out).stem for p in executed}
    shutil.copytree(figures, out / "figures")
    manifest = files.read_json(manifest_path)
    return files.atomic_write_bytes(out / INDEX, index_html(manifest, pages).encode(), overwrite=True)
