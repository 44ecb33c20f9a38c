"""The legibility check (jumpilc_core.viz.legibility): matplotlib's own text extents, overlaps and text off the canvas."""

import json

import pytest

from jumpilc_core.viz import legibility, style


def _fig(size=(3.0, 2.0)):
    fig, ax = style.figure(1, 1, size=size)
    return fig, ax[0, 0]


def test_overprinted_labels_and_crowded_ticks_are_found():
    with style.style():
        fig, ax = _fig()
        ax.plot([0, 1], [0, 1])
        ax.set_xticks(range(10), [f"label_{i}" for i in range(10)])
        ax.text(0.5, 0.5, "Stage")
        ax.text(0.52, 0.5, "Stage III")  # "StageStage III"
        probs = legibility.check(fig)
    pairs = {(p.a, p.b) for p in probs if p.kind == "overlap"}
    assert ("Stage", "Stage III") in pairs and ("label_0", "label_1") in pairs
    assert all(p.px > legibility.TOLERANCE_PX for p in probs)


def test_a_legend_beyond_the_canvas_is_found_and_a_clean_figure_passes():
    with style.style():
        fig, ax = _fig((4.0, 3.0))
        ax.plot([0, 1], [0, 1], label="proposed ILC")
        ax.set_xlabel("x (cm)")
        ax.set_title("clean")
        assert legibility.check(fig) == []
        fig.suptitle("a title of two lines\n" + "wider than the figure " * 4)  # several lines: drawn as one artist
        assert [p.kind for p in legibility.check(fig)] == ["outside"]
        fig.suptitle("")
        leg = ax.legend(loc="center left", bbox_to_anchor=(0.9, 0.5))  # half of it off the right edge
        leg.set_in_layout(False)  # (else the constrained layout shrinks the axes to make room)
        out = [p for p in legibility.check(fig) if p.kind == "outside"]
    assert [p.a for p in out] == ["proposed ILC"] and out[0].px > 5


def test_rotated_labels_are_measured_as_rotated_rectangles():
    """Long 45-degree labels whose axis-aligned boxes intersect but whose rectangles do not are not flagged."""
    with style.style():
        fig, ax = _fig((5.0, 3.0))
        ax.plot(range(12), range(12))
        ax.set_xticks(range(12), [f"a long tick label {i}" for i in range(12)], rotation=45, ha="right",
                      rotation_mode="anchor")
        assert legibility.check(fig) == []
        ax.set_xticks(range(12), [f"a long tick label {i}" for i in range(12)], rotation=0)
        assert any(p.kind == "overlap" for p in legibility.check(fig))


def test_save_figure_records_every_figure_and_strict_mode_raises(tmp_path, monkeypatch):
    monkeypatch.setenv(legibility.ENV, "record")
    with style.style():
        fig, ax = _fig()
        ax.text(0.5, 0.5, "Stage")
        ax.text(0.52, 0.5, "Stage III")
        style.save_figure(fig, tmp_path / "bad.png", pdf=False)
        fig2, ax2 = _fig()
        ax2.plot([0, 1], [1, 0])
        style.save_figure(fig2, tmp_path / "good.png", pdf=False)
        monkeypatch.setenv("JUMPILC_LEGIBILITY", "strict")
        with pytest.raises(ValueError, match="overlaps"):
            style.save_figure(fig, tmp_path / "bad2.png", pdf=False)
    assert not (tmp_path / "bad2.png").exists()  # nothing written when strict
    rec = json.loads((tmp_path / legibility.FOLDER / "bad.json").read_text())
    assert rec["figure"] == "bad.png" and rec["problems"][0]["kind"] == "overlap"
    (tmp_path / "old.png").write_bytes((tmp_path / "good.png").read_bytes())  # saved before the check: no record
    md, bad = legibility.report(tmp_path)
    assert bad == 1 and "| good.png | 0 |" in md and "| bad.png | 1: 'Stage' overlaps 'Stage III'" in md
    assert "| old.png | not checked" in md
    assert legibility.main([str(tmp_path)]) == 1 and (tmp_path / "legibility.md").is_file()
    monkeypatch.delenv(legibility.ENV)
    style.save_figure(fig2, tmp_path / "unchecked.png", pdf=False)  # unset: saved, no record (run folders' reports)
    assert (tmp_path / "unchecked.png").is_file() and not (tmp_path / legibility.FOLDER / "unchecked.json").exists()


def test_save_figure_wraps_a_title_wider_than_the_figure(tmp_path, monkeypatch):
    monkeypatch.setenv(legibility.ENV, "record")
    with style.style():
        fig, ax = _fig((3.0, 2.0))
        ax.plot([0, 1], [0, 1])
        long = "forward 40 cm: each robot's reference against its own limits (TO), a title for a wider figure"
        fig.suptitle(long)
        assert any(p.kind == "outside" for p in legibility.check(fig))
        style.save_figure(fig, tmp_path / "t.png", pdf=False)
    assert "\n" in fig.get_suptitle() and " ".join(fig.get_suptitle().split()) == long
    assert json.loads((tmp_path / legibility.FOLDER / "t.json").read_text())["problems"] == []
