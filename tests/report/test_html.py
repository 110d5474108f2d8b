"""The report page: self-contained, every image loads, every step shown."""

import base64
import re
import xml.etree.ElementTree as ET
from html.parser import HTMLParser

import pytest

from apo_kb.cli import main
from helpers import SCENES


class Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.links, self.headings = [], [], []
        self._h = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("src", ""))
        if tag in ("script", "link", "iframe") or "href" in a:
            self.links.append((tag, a))
        self._h = tag == "h2"

    def handle_data(self, data):
        if self._h:
            self.headings.append(data)
            self._h = False


@pytest.fixture(scope="module")
def castle_page(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert main(["run", str(SCENES / "papers/001_castle/demonstration.yaml"), "--report", str(out)]) == 0
    return (out / "report.html").read_text()


def test_every_image_is_embedded_and_loads(castle_page):
    page = Page()
    page.feed(castle_page)
    assert len(page.images) == 3 * 4  # scene before, after, sphere, tree per step
    for src in page.images:
        head, data = src.split(",", 1)
        assert head == "data:image/svg+xml;base64"
        root = ET.fromstring(base64.b64decode(data))
        assert root.tag.endswith("svg") and len(root) > 0
    assert page.links == []  # no scripts, stylesheets or links: nothing from the network
    assert not re.search(r"""(src|href)=["']https?:""", castle_page)


def test_each_step_names_where_the_object_came_from_and_went(castle_page):
    page = Page()
    page.feed(castle_page)
    assert page.headings == ["Step 1: castle from part-table (3d-a) to table (3d-a)",
                             "Step 2: block from part-table (3d-a) to castle, table (3d-c)",
                             "Step 3: stick from part-table (3d-a) to block (3d-e)"]
    for part in ("Contacts after the step", "Task models", "Clean-up", "mm", "GUARDS (1,"):
        assert part in castle_page


def test_a_saved_run_gives_the_same_page(tmp_path, castle_page):
    assert main(["run", str(SCENES / "papers/001_castle/demonstration.yaml"), "--out", str(tmp_path / "o")]) == 0
    assert main(["report", str(tmp_path / "o" / "steps.json"), "--out", str(tmp_path / "r")]) == 0
    again = (tmp_path / "r" / "report.html").read_text()
    strip = re.compile(r'src="data:[^"]*"')  # matplotlib stamps each SVG with its own ids
    assert strip.sub("", again).count("<h2>") == strip.sub("", castle_page).count("<h2>") == 3


def test_before_and_after_are_captioned_with_their_own_step(castle_page):
    captions = re.findall(r"<figcaption>([^<]*)</figcaption>", castle_page)
    before = [c for c in captions if c.startswith("before step")]
    after = [c for c in captions if c.startswith("after step")]
    assert before == ["before step 1: where castle goes; it waits on part-table, outside this view",
                      "before step 2: where block goes; it waits on part-table, outside this view",
                      "before step 3: where stick goes; it waits on part-table, outside this view"]
    assert after[0] == "after step 1: castle on table (3d-a), contact surfaces orange"
    assert after[2].startswith("after step 3: stick on block (3d-e)")


def test_a_step_left_without_a_program_is_on_the_page_with_its_reason():
    """run --keep-going: the steps programmed keep their numbers in the
    demonstration, and a step left out says why, in its place."""
    from apo_kb import load_kb, recognize_sequence, step_program
    from apo_kb.report.html import report_html

    kb = load_kb()
    steps = recognize_sequence(SCENES / "papers/001_castle/demonstration.yaml", kb=kb)
    kept = [steps[0], steps[2]]
    page = report_html(kept, [step_program(s, kb) for s in kept], kb, "castle", numbers=[1, 3],
                       failed=[(2, "block", "which way the part turned is a guess: <it turned> 90 degrees")])
    parsed = Page()
    parsed.feed(page)
    assert [h.split(":")[0] for h in parsed.headings] == ["Step 1", "Step 2", "Step 3"]
    assert parsed.headings[1] == "Step 2: block"
    assert "No program: which way the part turned is a guess: &lt;it turned&gt; 90 degrees" in page
