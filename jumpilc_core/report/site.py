"""The site: the paper's companion, one page per paper figure and table in the paper's order (``make site``).

Design
------
* :data:`PAGES`: for each of the paper's figures (1-12) and tables (I, II), in the paper's order, its caption's
  title (quoted from the paper), the paper's numbers it carries (from ``data/paper/paper.json``), our stand-ins
  (file patterns in ``figures/``), the tables shown inline (markdown rendered to HTML with mistune, which nbconvert
  brings), the notebooks that make them, the command that rebuilds them and that notebook's last duration
  (``figures/timings.md``). A figure without a stand-in says so.
* Only files that exist are shown, and only the kinds a clone has: PNG, MP4 and the tables inline; never the PDFs
  (``.gitignore`` excludes them) nor a raw parameter dump. The files shown are copied beside the pages
  (``site/figures/``), so the folder can be served or opened as it is.
* ``index.html``: the pages in the paper's order, each with its first figure as a thumbnail; then the outputs beyond
  the paper; then the executed notebooks of ``make figures`` as HTML pages (nbconvert), when they exist.
* Everything in it is simulation; every page says so.
"""

from __future__ import annotations

import html
import json
import shutil
from dataclasses import dataclass
from pathlib import Path

from ..io import files
from .progress import last_durations

INDEX = "index.html"
SHOWN = (".png", ".mp4")
"""The file kinds a page shows (tables are inlined; PDFs are not in a clone)."""


@dataclass(frozen=True)
class Page:
    """One paper figure or table: ``key`` (its page's file stem), ``label`` ("Fig. 4"), the caption's title as the
    paper gives it, what the paper reports there (``paper``: text, with numbers from ``paper.json``), our figures
    (glob patterns under ``figures/``), tables shown inline (``.md`` names), the notebooks that make them and a
    note on the stand-in."""

    key: str
    label: str
    title: str
    figures: tuple[str, ...] = ()
    tables: tuple[str, ...] = ()
    notebooks: tuple[str, ...] = ()
    note: str = ""
    paper: str = ""


PAGES = (
    Page("fig01", "Fig. 1", "Learn and practice from easy to more challenging tasks (hardware)",
         ("06_snapshots_*_surrogate.png", "videos/06_*_mild_surrogate.mp4"), (), ("06_hardware_logs",),
         "The hardware figure's stand-in: the reached (else last) trial of forward 60 cm, box (60, 10) cm and box "
         "(50, 20) cm from the 40 cm jump on the hardware surrogate (simulation), as strobes; first and last trial "
         "as videos."),
    Page("fig02", "Fig. 2", "Practicing a simple task (the framework diagram)", ("01_framework_diagram.png",), (),
         ("01_references",), "The learning loop as this repository runs it, drawn by code (jumpilc_core.viz.diagrams); "
         "in full in the README's 'The learner and its additions to the paper's QP'."),
    Page("fig03", "Fig. 3", "Learning to complete further challenging tasks (the simple-to-complex diagram)",
         ("01_simple_to_complex_diagram.png",), (), ("01_references",),
         "The paper's transfer and ours (jumpilc_core.ilc.transfer), drawn by code."),
    Page("fig04", "Fig. 4", "Jump from soft ground", ("02_soft_ground_*.png",), (), ("02_ground_uncertainty",),
         "Forward 60 cm on soft ground: PD-type ILC, ILC-MPC and the proposed ILC; bars at the paper's trials with "
         "the paper's value over each, and the learning curves."),
    Page("fig05", "Fig. 5", "Jump from hard ground", ("02_hard_ground_*.png",), (), ("02_ground_uncertainty",),
         "The same on hard ground."),
    Page("fig06", "Fig. 6", "Jump while carrying an unknown payload", ("03_2_kg_payload_*.png",), (),
         ("03_unknown_payload",), "The same with an unknown 2 kg payload."),
    Page("table1", "Table I", "Comparison between ILC approaches when performing a single jumping task with various "
         "ground and model uncertainties", (), ("table1.md",), ("02_ground_uncertainty", "03_unknown_payload"),
         "The paper's rows next to ours (MuJoCo simulation; and with the paper surrogate's gap)."),
    Page("fig07", "Fig. 7", "MPC vs our ILC (box (50, 20) cm)", ("04_*.png", "videos/04_*.mp4"), (),
         ("04_mpc_vs_ilc",), "SRB-MPC tracking the TO reference and the proposed ILC from the 40 cm jump."),
    Page("fig08", "Fig. 8", "Simulation: learning to accomplish more challenging tasks from a simpler task",
         ("05_story_*.png",), (), ("05_simple_to_hard",),
         "Box (60, 30) cm and the 2 kg payload from the learned 60 cm jump: the first, a middle and the reached trial."),
    Page("fig09", "Fig. 9", "Baseline task: jumping forward 40 cm (learned in simulation, then on hardware)",
         ("06_fwd40_sim_to_surrogate.png", "06_story_fwd40_*_surrogate.png"), (), ("06_hardware_logs",),
         "The 40 cm jump learned in simulation, then run on the hardware surrogate (simulation)."),
    Page("fig10", "Fig. 10", "Hardware: learning to accomplish more challenging tasks from a simpler one",
         ("06_story_box5020cm_*_surrogate.png", "06_story_forward60cm_*_surrogate.png"), (), ("06_hardware_logs",),
         "Box (50, 20) cm and forward 60 cm from the 40 cm jump on the hardware surrogate (simulation)."),
    Page("table2", "Table II", "Comparison between learning from scratch and our approach",
         ("05_table2_trials.png", "06_table2_exp_trials.png", "05_table2_from_*.png", "06_table2_exp_from_*.png"),
         ("table2.md", "table2_detail.md", "goal_misses.md"), ("05_simple_to_hard", "06_hardware_logs"),
         "Trials to target per task, the paper's count beside ours (simulation; the [Exp] rows also on the hardware "
         "surrogate, simulation too)."),
    Page("fig11", "Fig. 11", "The contact force from ILC for jumping on box (50, 20) cm",
         ("05_box5020cm_rear_forces.png", "05_box5020cm_grf.png"), (), ("05_simple_to_hard",),
         "Commanded and measured rear-leg forces over trials with the friction cone (simulation)."),
    Page("fig12", "Fig. 12", "Command torque and voltage over trials for jumping on box (50, 20) cm",
         ("05_box5020cm_rear_motors.png",), (), ("05_simple_to_hard",),
         "The rear motors' torque and voltage over trials against the torque limit and the battery (simulation)."),
)
"""The paper's figures and tables in its order (its captions' titles quoted, shortened where marked)."""

BEYOND = (
    Page("claims", "Ours", "The paper's claims, each judged over populations of seeded plant copies", (),
         ("claims.md",), ("02_ground_uncertainty", "03_unknown_payload", "05_simple_to_hard")),
    Page("references", "Ours", "The TO references against the A1's limits, and next to the paper's lab's",
         ("01_reference_*.png", "01_lab_vs_ours.png"), ("lab_references.md",), ("01_references",)),
    Page("map", "Ours", "Trials to target over a grid of targets and conditions (beyond the paper)",
         ("generalisation_map.png",), (), ("07_generalisation_map",)),
    Page("robots", "Ours", "The Go1 and Go2 next to the A1 (beyond the paper)", ("08_*.png",), ("other_robots.md",),
         ("08_other_robots",)),
    Page("surrogate", "Ours", "The hardware surrogate: its sources of gap, saturation, MoCap takes",
         ("06_saturation_*.png", "06_mocap_public_takes.png"), ("surrogate_sources.md",), ("06_hardware_logs",)),
    Page("tuning", "Ours", "The tuning set: where every tuned value comes from", ("00_tuning_ilc.png",),
         ("tuning.md",), ("00_tuning",)),
    Page("comparison", "Ours", "Every number of the paper next to ours", (), ("paper_vs_ours.md", "findings.md"), ()),
)
"""Pages for what we add beyond the paper's figures."""


def _paper_numbers(paper: dict) -> dict[str, str]:
    """Page key -> the paper's numbers shown on that page (text)."""
    s2h, pay = paper.get("sim_to_hardware", {}), paper.get("payload_2kg", {})
    t2 = "; ".join(f"{r['task']} [{r['tag']}]: {r['from_scratch']} from scratch, {r['from_skill']} from the simple jump"
                   for r in paper.get("table2", []))
    return {
        "fig07": f"SRB-MPC tracking the reference falls short at about "
                 f"{paper.get('srb_mpc_box_50_20', {}).get('falls_short_at_cm', '?')} cm; the ILC lands on the box.",
        "fig08": f"Box (60, 30) cm: on the box at attempt {paper.get('box_60_30_from_60cm_jump', {}).get('on_the_box_attempt', '?')}; "
                 f"2 kg payload: first trial {pay.get('first_trial_cm', '?')} cm, then {pay.get('more_trials', '?')} "
                 f"more to 60 cm (error about {pay.get('final_error_cm', '?')} cm).",
        "fig09": f"On hardware the sim-learned 40 cm jump first lands at {s2h.get('first_jump_cm', '?')} cm, then "
                 f"{s2h.get('more_trials', '?')} more trials reach 40 cm (from scratch on hardware: "
                 f"{s2h.get('hardware_from_scratch_trials', '?')} trials).",
        "table2": f"Trials to target: {t2}." if t2 else "",
        **{k: next((o for o in paper.get("other", []) if o.startswith("Box (50, 20) cm: friction cone")), "")
           for k in ("fig11", "fig12")},
        "fig04": "Table I, soft ground (its rows are on the Table I page).",
        "fig05": "Table I, hard ground (its rows are on the Table I page).",
        "fig06": "Table I, 2 kg payload (its rows are on the Table I page).",
    }


def _md(text: str) -> str:
    import mistune

    return mistune.create_markdown(plugins=["table"])(text)


def _matches(figures: Path, patterns: tuple[str, ...]) -> list[str]:
    """The files under ``figures`` matching ``patterns`` (in order, each once), of the kinds a page shows."""
    out: list[str] = []
    for pat in patterns:
        for p in sorted(figures.glob(pat)):
            rel = p.relative_to(figures).as_posix()
            if p.is_file() and p.suffix in SHOWN and rel not in out:
                out.append(rel)
    return out


def _command(page: Page) -> str:
    if page.notebooks == ("00_tuning",):
        return "make tuning"
    return "make " + " ".join(f"build/notebooks/{n}.ipynb" for n in page.notebooks) if page.notebooks else "make figures"


_STYLE = """body{font-family:sans-serif;margin:2em auto;max-width:1200px;line-height:1.4} img{max-width:100%;
border:1px solid #ccc} video{max-width:100%} table{border-collapse:collapse;font-size:80%;margin:1em 0}
td,th{border:1px solid #ccc;padding:2px 6px} .sim{background:#fff4d6;padding:4px 8px} .card{display:inline-block;
vertical-align:top;width:270px;margin:0 1em 1.5em 0} .card img{max-width:260px} .paper{background:#eef;padding:4px 8px}
nav a{margin-right:1em} .cmd{font-family:monospace;background:#f4f4f4;padding:2px 4px}"""


def _html(title: str, body: str) -> str:
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{_STYLE}</style></head><body>{body}</body></html>")


def page_html(page: Page, figures: Path, shown: list[str], paper_text: str, minutes: dict[str, float],
              prev: Page | None, nxt: Page | None, notebook_pages: set[str]) -> str:
    """One page: title, what the paper reports, our figures and tables, the command and its last duration."""
    nav = '<nav><a href="index.html">all pages</a>' + (
        f'<a href="{prev.key}.html">← {html.escape(prev.label)}</a>' if prev else "") + (
        f'<a href="{nxt.key}.html">{html.escape(nxt.label)} →</a>' if nxt else "") + "</nav>"
    parts = [nav, f"<h1>{html.escape(page.label)}: {html.escape(page.title)}</h1>",
             '<p class="sim">All our results are simulation (MuJoCo); the hardware surrogate is simulation too.</p>']
    if paper_text:
        parts.append(f'<p class="paper"><b>The paper reports:</b> {html.escape(paper_text)}</p>')
    if page.note:
        parts.append(f"<p>{html.escape(page.note)}</p>")
    for rel in shown:
        src = "figures/" + html.escape(rel)
        if rel.endswith(".mp4"):
            parts.append(f'<h3>{html.escape(rel)}</h3><video controls muted loop preload="metadata" src="{src}"></video>')
        else:
            parts.append(f'<h3>{html.escape(rel)}</h3><img src="{src}" alt="{html.escape(rel)}">')
    for t in page.tables:
        path = figures / t
        if path.is_file():
            parts.append(f'<h3>{html.escape(t)}</h3><div class="table">{_md(path.read_text())}</div>')
    if not shown and not any((figures / t).is_file() for t in page.tables):
        parts.append("<p><i>Nothing of ours on this page yet.</i></p>")
    if page.notebooks:
        mins = [minutes.get(n) for n in page.notebooks]
        took = (f"{sum(mins):.1f} min in the last <code>make figures</code>" if all(m is not None for m in mins)
                else "not timed in the last <code>make figures</code>")
        nbs = ", ".join(f'<a href="{n}.html">{n}</a>' if n in notebook_pages else html.escape(n) for n in page.notebooks)
        parts.append(f'<p>Made by {nbs}; rebuild with <span class="cmd">{html.escape(_command(page))}</span> '
                     f"({took}).</p>")
    return _html(f"jumpilc: {page.label}", "".join(parts))


def index_html(cards: list[tuple[Page, str | None]], beyond: list[tuple[Page, str | None]], notebook_pages: list[str],
               code_version: str) -> str:
    """The index: the paper's figures and tables in order (a thumbnail each), ours beyond them, the notebooks."""
    def card(p: Page, thumb: str | None) -> str:
        img = (f'<img src="figures/{html.escape(thumb)}" alt="{html.escape(thumb)}">' if thumb else
               "<p><i>tables, inline</i></p>" if p.tables else "<p><i>no stand-in yet</i></p>")
        return (f'<div class="card"><a href="{p.key}.html"><b>{html.escape(p.label)}</b>: {html.escape(p.title)}'
                f"<br>{img}</a></div>")

    nbs = "".join(f'<li><a href="{n}.html">{n}</a></li>' for n in notebook_pages)
    return _html("jumpilc: the paper, figure by figure", (
        "<h1>jumpilc: the paper's figures and tables, and ours</h1>"
        '<p class="sim">All our results are simulation (MuJoCo; the hardware surrogate is simulation too). '
        f"Code version {html.escape(code_version)}.</p>"
        "<h2>The paper, in its order</h2>" + "".join(card(p, t) for p, t in cards) +
        "<h2>Beyond the paper</h2>" + "".join(card(p, t) for p, t in beyond) +
        (f"<h2>The executed notebooks</h2><ul>{nbs}</ul>" if nbs else "")))


def build(out: str | Path, notebooks: str | Path = "build/notebooks", figures: str | Path = "figures",
          paper_path: str | Path | None = None) -> Path:
    """Build the site into ``out`` (replaced): a page per paper figure and table and per addition of ours, the files
    they show copied into ``out/figures``, the executed notebooks as pages where they exist, ``index.html``."""
    from .inputs import PAPER

    out, notebooks, figures = Path(out), Path(notebooks), Path(figures)
    if not figures.is_dir() or not any(figures.glob("*.png")):
        raise FileNotFoundError(f"{figures}: no figures; run `make figures` first (the site is built from them)")
    if out.exists():
        shutil.rmtree(out)
    (out / "figures").mkdir(parents=True)
    paper = json.loads(Path(paper_path or PAPER).read_text())
    numbers, minutes = _paper_numbers(paper), last_durations(figures / "timings.md")
    executed = sorted(notebooks.glob("[0-9][0-9]_*.ipynb")) if notebooks.is_dir() else []
    nb_pages = [notebook_page(p, out).stem for p in executed]
    cards, beyond = [], []
    pages = (*PAGES, *BEYOND)
    for i, page in enumerate(pages):
        shown = _matches(figures, page.figures)
        for rel in shown:
            (out / "figures" / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(figures / rel, out / "figures" / rel)
        prev = pages[i - 1] if i else None
        nxt = pages[i + 1] if i + 1 < len(pages) else None
        files.atomic_write_bytes(out / f"{page.key}.html", page_html(page, figures, shown, numbers.get(page.key, ""),
                                                                     minutes, prev, nxt, set(nb_pages)).encode())
        thumb = next((s for s in shown if s.endswith(".png")), None)
        (cards if page in PAGES else beyond).append((page, thumb))
    manifest = figures / "manifest.json"
    version = str(files.read_json(manifest).get("code_version")) if manifest.is_file() else "unknown"
    return files.atomic_write_bytes(out / INDEX, index_html(cards, beyond, nb_pages, version).encode(), overwrite=True)


def notebook_page(executed: Path, out_dir: Path) -> Path:
    """``out_dir/<notebook>.html``: the executed notebook ``executed`` as HTML (nbconvert, lab template)."""
    import nbformat
    from nbconvert import HTMLExporter

    nb = nbformat.read(str(executed), as_version=4)
    body, _ = HTMLExporter(template_name="lab").from_notebook_node(nb)
    return files.atomic_write_bytes(out_dir / f"{executed.stem}.html", body.encode(), overwrite=True)
