"""shoal.plot: every thesis figure draws from a simulate() result and from the CLI's run folder,
with an entry in a legend for every series, legends outside the data, unwrapped headings and
vehicle outlines; and the notebook-style example runs."""
import os
import runpy
import subprocess
import sys

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import shoal  # noqa: E402
import shoal.plot  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLE = os.path.join(HERE, "..", "..", "examples", "python", "notebook.py")


def legend_labels(ax):
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend else []


def check_figure(fig):
    """Every labelled line is in its panel's legend, every legend sits outside its panel, and no
    heading line jumps by more than 180 deg between samples."""
    fig.canvas.draw()
    panels = [ax for ax in fig.axes if ax.get_xlabel()]
    assert panels
    for ax in panels:
        labels = legend_labels(ax)
        for line in ax.get_lines():
            if line.get_label() and not line.get_label().startswith("_"):
                assert line.get_label() in labels, (ax.get_title(), line.get_label())
        legend = ax.get_legend()
        if legend is not None:
            box = legend.get_window_extent()
            assert box.x0 >= ax.get_window_extent().x1 - 1.0, ax.get_title()  # right of the data
        assert "(" in ax.get_xlabel() and "(" in ax.get_ylabel(), (ax.get_xlabel(), ax.get_ylabel())
        if "Heading" in ax.get_ylabel():
            for line in ax.get_lines():
                y = np.asarray(line.get_ydata(), dtype=float)
                assert np.nanmax(np.abs(np.diff(y))) < 180.0, ax.get_title()


@pytest.mark.parametrize("scenario, number", [("S1", "7.1"), ("S2", "7.2"), ("S3", "7.4"), ("S4", "7.5"),
                                              ("S5", "7.6"), ("S6", "7.8"), ("S6", "7.7"), ("S3", "7.3")])
def test_thesis_figures(scenario, number, tmp_path):
    run = shoal.simulate(scenario)
    fig = shoal.plot.figure(run, number)
    check_figure(fig)
    fig.savefig(tmp_path / "f.png", dpi=60)
    assert (tmp_path / "f.png").stat().st_size > 10000
    matplotlib.pyplot.close(fig)


def test_headings_unwrap_across_a_gap():
    d = shoal.plot._unwrapped_degrees(np.array([3.0, np.nan, -3.0, -np.pi / 2]))
    assert d[0] == pytest.approx(np.degrees(3.0)) and np.isnan(d[1])
    assert d[2] == pytest.approx(360.0 - np.degrees(3.0))  # through 180 deg, no jump
    assert d[3] == pytest.approx(270.0)
    assert shoal.plot._unwrapped_degrees(np.array([-np.pi / 2]))[0] == pytest.approx(270.0)


def test_default_figure_and_outlines():
    run = shoal.plot.load(shoal.simulate("S1"))
    fig = shoal.plot.figure(run)
    assert fig.texts[0].get_text().startswith("Fig. 7.1")
    trajectory = fig.axes[0]
    assert len(trajectory.patches) == 4  # the vehicle at four instants
    # The outline points along the heading: heading East (pi/2), the bow is East of the centre.
    bow = shoal.plot.outline(0.0, 0.0, np.pi / 2)[0]
    assert bow[0] > 0.7 and abs(bow[1]) < 1e-12
    with pytest.raises(ValueError, match="figure"):
        shoal.plot.figure(run, "9.9")


def test_from_the_clis_folder(cli, tmp_path):
    cli("simulate", "S3", "--out", tmp_path / "s3")
    from_folder = shoal.plot.load(tmp_path / "s3")
    from_call = shoal.plot.load(shoal.simulate("S3"))
    assert from_folder.scenario == "morph-5" and from_folder.vehicles == from_call.vehicles
    for v in from_call.vehicles:
        assert from_folder.follows(v) == from_call.follows(v) and from_folder.role(v) == from_call.role(v)
        assert np.array_equal(from_folder(v, "e"), from_call(v, "e"))
    fig = shoal.plot.formation(from_folder, times=[100])
    check_figure(fig)
    ax = fig.axes[0]
    assert {"follows by relative position", "follows by ranges"} <= set(legend_labels(ax))
    # The script form.
    done = subprocess.run([sys.executable, "-m", "shoal.plot", str(tmp_path / "s3"), "--out", str(tmp_path / "a.png")],
                          capture_output=True, text=True)
    assert done.returncode == 0 and (tmp_path / "a.png").stat().st_size > 10000, done.stderr


def test_notebook_example(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", [EXAMPLE, str(tmp_path)])
    runpy.run_path(EXAMPLE, run_name="__main__")
    printed = capsys.readouterr().out
    assert "morph-5 - 3658 rows, 5 vehicles" in printed and "recheck: ok" in printed
    assert (tmp_path / "S3-fig-7.4.png").exists() and (tmp_path / "S3-formation.png").exists()
