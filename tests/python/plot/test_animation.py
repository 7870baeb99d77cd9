"""animation.html: self-contained, its data consistent with the run, decimated within budget."""

import json
import re

import numpy as np
import pytest

from ntrailer.plot import animation
from ntrailer.plot.geometry import segment_templates

DATA_RE = re.compile(r'<script type="application/json" id="ntrailer-data">(.*?)</script>', re.S)


def page_data(text):
    m = DATA_RE.search(text)
    assert m, "no data block"
    return json.loads(m.group(1))


@pytest.mark.parametrize("name", ["e1a", "e3", "n20-set-point"])
def test_page_is_self_contained(load, name):
    text = animation.animation_html(load(name))
    assert text.startswith("<!DOCTYPE html>")
    # nothing is fetched: no URL, no external script, style or image, and a CSP that forbids it
    assert not re.search(r"https?://", text)
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", text)
    assert "default-src 'none'" in text
    assert "{{" not in text.split('id="ntrailer-data"')[0], "a template placeholder was left"


@pytest.mark.parametrize("name", ["e2c", "e4", "n1-tracking", "n20-set-point"])
def test_page_data_matches_the_run(load, name):
    run = load(name)
    d = page_data(animation.animation_html(run))
    n, frames = run.n, len(d["t"])
    assert d["info"]["trailers"] == n
    assert len(d["pose"]) == frames * 3 * (n + 1)
    assert len(d["status"]) == frames
    assert d["t"][0] == pytest.approx(run.t[0]) and d["t"][-1] == pytest.approx(run.t[-1])
    assert np.all(np.diff(d["t"]) > 0)
    # the first and last frames are the run's first and last postures (to the decimals kept)
    poses = run.postures()
    tol = 10.0 ** -animation.DECIMALS
    np.testing.assert_allclose(d["pose"][: 3 * (n + 1)], poses[0].ravel(), atol=tol)
    np.testing.assert_allclose(d["pose"][-3 * (n + 1):], poses[-1].ravel(), atol=tol)
    assert d["shapes"] == json.loads(json.dumps(segment_templates(run)))
    assert len(d["shapes"]) == n + 1
    if run.tracking:
        assert d["reference"]["kind"] == "path"
        assert len(d["reference"]["x"]) == frames
    else:
        assert d["reference"]["kind"] == "set_point"
        assert d["reference"]["posture"] == pytest.approx(list(run.set_point))
    assert len(d["reversals"]["t"]) == run.summary["tractor_reversals"]
    titles = [p["title"] for p in d["plots"]]
    assert len(titles) == (7 if run.tracking else 5)
    # beta_1..beta_N, each decimated within budget and keeping its extremes
    joints = d["plots"][1]["series"]
    assert len(joints) == n
    for i, s in enumerate(joints):
        assert len(s["t"]) <= 2 * animation.PLOT_BUCKETS
        assert max(s["y"]) == pytest.approx(run.col(f"beta_{i + 1}").max(), abs=tol)
        assert min(s["y"]) == pytest.approx(run.col(f"beta_{i + 1}").min(), abs=tol)
    # limits of Eq. 41 on the control plots
    assert d["plots"][2]["limits"] == pytest.approx([run.limit("omega_0_max"), -run.limit("omega_0_max")])


def test_frame_rows_keep_ends_and_budget():
    rows = animation.frame_rows(70001, 20)
    assert rows[0] == 0 and rows[-1] == 70000
    assert np.all(np.diff(rows) > 0)
    assert animation.MIN_FRAMES <= len(rows) <= animation.POSE_BUDGET // (3 * 21) + 1
    short = animation.frame_rows(300, 3)
    np.testing.assert_array_equal(short, np.arange(300))
    assert len(animation.frame_rows(100001, 1)) <= animation.MAX_FRAMES + 1


def test_minmax_decimation_keeps_a_one_sample_spike():
    t = np.linspace(0, 100, 100_001)
    y = np.zeros_like(t)
    y[12_345] = 3.0
    y[54_321] = -2.0
    td, yd = animation.minmax_decimate(t, y, 500)
    assert len(td) <= 1000
    assert yd.max() == 3.0 and td[np.argmax(yd)] == t[12_345]
    assert yd.min() == -2.0 and td[np.argmin(yd)] == t[54_321]
    assert td[0] == t[0] and td[-1] == t[-1] and np.all(np.diff(td) > 0)


def test_write_animation_replaces_the_file(load, tmp_path):
    path = animation.write_animation(load("e1c"), str(tmp_path))
    assert path.endswith("animation.html")
    first = open(path, encoding="utf-8").read()
    path2 = animation.write_animation(load("e1c"), str(tmp_path), max_frames=700)
    assert path2 == path
    assert len(page_data(open(path, encoding="utf-8").read())["t"]) <= 700
    assert len(first) > 50_000
    assert not list(tmp_path.glob("*.partial"))
