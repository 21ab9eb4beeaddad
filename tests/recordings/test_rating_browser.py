"""The rating page in real headless Chromium, served by a real `playroom rate serve` subprocess.

Scrubs forwards and backwards, reads an utterance off its timeline marker, marks success at a frame,
marks the next episode unsuccessful, submits, and finds both ratings in the recordings with the reader.
Typing a rater id never triggers a shortcut, and a shortcut never types into the id.
"""

import subprocess
import sys
from pathlib import Path

from rating_testlib import write_session

sys.path.append(str(Path(__file__).parents[1]))  # tests/, where the shared browser helper lives
from browser_testlib import headless_page  # noqa: E402

from recordings.rating_export import RatingExportConfig, export_rating_page
from recordings.reader import SessionReader

TALK = {
    0: {4: ("setter", "lift the red robot"), 30: ("solver", "done")},
    1: {2: ("setter", "what colour is the duck?"), 12: ("solver", "yellow")},
}


def _start_server(root, log):
    process = subprocess.Popen(
        [sys.executable, "-m", "playroom_cli.main", "rate", "serve", str(root), "--port", "0", "--seed", "3"],
        stdout=subprocess.PIPE,
        stderr=log,
        text=True,
    )
    for line in process.stdout:  # it exports the batch, then says "serving http://127.0.0.1:PORT/ ; ..."
        if line.startswith("serving "):
            return process, line.split()[1]
    process.kill()
    raise AssertionError(f"rate serve did not start: {Path(log.name).read_text()}")


def test_scrub_mark_submit_lands_in_the_recording(tmp_path):
    root = write_session(tmp_path / "s0", "s0", (50, 30), TALK)
    log = tmp_path / "server.log"
    with open(log, "w") as log_file:
        process, url = _start_server(root, log_file)
    try:
        with headless_page() as page:
            page.goto(url)
            page.wait_for_function("document.getElementById('view').dataset.drawn === '0'")
            episodes = page.evaluate("BATCH.episodes")
            first = episodes[0]
            box = page.locator("#timeline").bounding_box()
            y = box["y"] + box["height"] * 0.5
            view = page.locator("#view")

            def hover(fraction):
                page.mouse.move(box["x"] + box["width"] * fraction, y)
                return int(view.get_attribute("data-step")), int(view.get_attribute("data-frame"))

            early, early_frame = hover(0.1)
            picture_early = view.screenshot()
            late, late_frame = hover(0.8)
            page.wait_for_function(f"document.getElementById('view').dataset.drawn === '{late_frame}'")
            assert late > early and late_frame > early_frame  # forwards
            assert view.screenshot() != picture_early  # the pixels changed, not only the label
            assert hover(0.1) == (early, early_frame)  # and backwards again

            marker = page.locator(".marker.setter").first
            marker.hover()
            assert (
                page.locator("#tooltip").inner_text()
                == "setter: " + TALK[first["episode_id"]][min(TALK[first["episode_id"]])][1]
            )

            page.mouse.move(box["x"] + box["width"] * 0.5, y)
            chosen = int(view.get_attribute("data-step"))
            page.mouse.click(box["x"] + box["width"] * 0.5, y)
            assert page.locator("#verdict").inner_text() == f"success at step {chosen}"
            assert first["steps"][0] <= chosen < first["steps"][1]

            page.keyboard.press("n")
            assert page.locator("#position").inner_text() == "episode 2 of 2"
            page.keyboard.press("u")
            assert page.locator("#verdict").get_attribute("data-verdict") == "unsuccessful"

            page.locator("#submit").click()
            assert "enter your rater id" in page.locator("#status").inner_text()
            page.locator("#rater").fill("alice")
            page.locator("#submit").click()
            page.wait_for_function("document.getElementById('status').textContent.startsWith('stored')")
            assert page.locator("#status").inner_text() == "stored 2 ratings (0 were already stored)"
            page.locator("#submit").click()  # a retried submission stores nothing twice
            page.wait_for_function("document.getElementById('status').textContent.includes('(2 were')")
    finally:
        process.terminate()
        process.wait(timeout=10)
    ratings = {r.episode_id: r for r in SessionReader(root).ratings()}
    assert set(ratings) == {0, 1}
    marked = ratings[first["episode_id"]]
    assert (marked.success, marked.success_step, marked.rater, marked.role, marked.session_id) == (
        True,
        chosen,
        "alice",
        "solver",
        "s0",
    )
    other = ratings[episodes[1]["episode_id"]]
    assert (other.success, other.success_step) == (False, None)
    assert process.returncode == 0


def test_shortcuts_never_type_into_the_rater_id_box(tmp_path):
    root = write_session(tmp_path / "s0", "s0", (50, 30), TALK)
    export_rating_page(list(SessionReader(root)), tmp_path / "b", RatingExportConfig(seed=3), str(root))
    with headless_page() as page:
        page.goto((tmp_path / "b" / "index.html").as_uri())
        page.wait_for_function("document.getElementById('view').dataset.drawn === '0'")
        rater, position = page.locator("#rater"), page.locator("#position")
        focused = "document.activeElement === document.getElementById('rater')"
        rater.click()
        page.keyboard.type("sun")  # "s", "u" and "n" are shortcuts, but this is someone typing their id
        assert rater.input_value() == "sun" and position.inner_text() == "episode 1 of 2"
        assert page.locator("#verdict").inner_text() == "not rated yet"
        box = page.locator("#timeline").bounding_box()
        page.mouse.move(box["x"] + box["width"] * 0.5, box["y"] + box["height"] * 0.5)
        page.keyboard.press("n")  # scrubbing the timeline with the box still focused: the shortcut
        assert position.inner_text() == "episode 2 of 2" and rater.input_value() == "sun"
        assert not page.evaluate(focused)
        rater.click()
        page.keyboard.type("ny")
        page.keyboard.press("Enter")  # finishes the id
        assert not page.evaluate(focused)
        page.keyboard.press("u")
        assert page.locator("#verdict").get_attribute("data-verdict") == "unsuccessful"
        assert rater.input_value() == "sunny"
