"""animation.html: self-contained, its data consistent with the run, decimated within budget."""

import copy
import json
import re
from html.parser import HTMLParser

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


class _Scripts(HTMLParser):
    """The page's script elements as Python's HTML parser tokenizes them: [(attrs, body)], plus
    every start tag seen outside a script."""

    def __init__(self):
        super().__init__(convert_charrefs=False)
        self.scripts, self.tags, self._open = [], [], None

    def handle_starttag(self, tag, attrs):
        if tag == "script":
            self._open = (dict(attrs), [])
        else:
            self.tags.append(tag)

    def handle_data(self, data):
        if self._open is not None:
            self._open[1].append(data)

    def handle_endtag(self, tag):
        if tag == "script" and self._open is not None:
            self.scripts.append((self._open[0], "".join(self._open[1])))
            self._open = None


HOSTILE_NAMES = [
    "<!--", "<!-- <script>", "<!--<script></script>-->", "</script>", "</SCRIPT >",
    "</script><script>alert(1)</script>", "<script", "<script>", "-->", "<![CDATA[", "]]>",
    "a\u2028b\u2029c", "&lt;&amp;", "\\u003c/script>", "'\"`", "\x00\x1b[31m\x85", "\ud800",
    "<!--" * 1000 + "<script>" * 1000,
]


@pytest.mark.parametrize("name", HOSTILE_NAMES, ids=range(len(HOSTILE_NAMES)))
def test_hostile_names_leave_the_page_intact(load, name):
    """A name or description from the scenario can hold anything: whatever it holds, the page has
    exactly its two scripts, the data block decodes to the original text, and the player's script
    is the asset byte for byte. The data block holds no '<' at all, so no state of the HTML5
    tokenizer (script data, escaped, double escaped) can be entered from it - a stricter test
    than html.parser, which does not model those states."""
    run = copy.copy(load("e1a"))
    run.summary = dict(run.summary, name=name, description=name)
    text = animation.animation_html(run)
    p = _Scripts()
    p.feed(text)
    p.close()
    assert [a.get("id") for a, _ in p.scripts] == ["ntrailer-data", None]
    data_attrs, data = p.scripts[0]
    assert data_attrs.get("type") == "application/json"
    assert not set("<>&\u2028\u2029") & set(data)
    info = json.loads(data)["info"]
    assert info["name"] == name and info["description"] == name
    assert p.scripts[1][1] == "\n" + animation._asset("animation.js") + "\n"
    assert "script" not in p.tags
    # the title is text, escaped, one line
    title = text[text.index("<title>") + 7:text.index("</title>")]
    assert "<" not in title and "\n" not in title


def test_script_safe_json_round_trips_every_escaped_character():
    value = {"s": "<>&\u2028\u2029</script><!--", "n": [1, 2.5, None, True]}
    text = animation.script_safe_json(value)
    assert json.loads(text) == value
    assert not set("<>&\u2028\u2029") & set(text)
