"""The page in headless Chromium: it draws the world, moves the robot, shows frames."""

from __future__ import annotations

import pytest
from selenium.common.exceptions import StaleElementReferenceException
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import WebDriverWait

from kb.store import WorldKB
from kb.terms import Var, term
from tests.web._http import world_bytes
from tests.web.conftest import LiveServer, open_page


def _count(d, selector: str) -> int:
    return len(d.find_elements(By.CSS_SELECTOR, selector))


def _image_loaded(d, element_id: str) -> bool:
    # an SVG <image> that loaded has a non-empty bounding box and no error
    return d.execute_async_script("""
        const done = arguments[arguments.length - 1];
        const img = new Image();
        img.onload = () => done(img.naturalWidth > 0);
        img.onerror = () => done(false);
        img.src = document.getElementById(arguments[0]).getAttribute('href');
    """, element_id)


def _wait(d, fn, timeout=20):
    # The page redraws live: an element found a moment ago may be replaced before it is read.
    return WebDriverWait(d, timeout, ignored_exceptions=(StaleElementReferenceException,)).until(lambda _: fn())


def test_page_draws_map_rooms_cells_objects_and_graph(page, tmp_path):
    assert _image_loaded(page, "map-image") and _image_loaded(page, "rooms-image")
    assert _count(page, "#cells rect.cell") > 100
    names = {e.get_attribute("data-name") for e in page.find_elements(By.CSS_SELECTOR, "#areas text.area-label")}
    assert names == {"phdRoom", "laboratory", "meetingRoom", "professorOffice", "bathroom", "corridor"}
    assert _count(page, "#objects g.object") == 20
    assert _count(page, "#objects g.object.door") == 5
    assert _count(page, "#topology circle.node.dynamic") == 6
    assert _count(page, "#topology line.edge.cross") == 5
    assert _count(page, "#robot circle") == 1
    assert _count(page, "button.goto.area") == 6
    page.save_screenshot(str(tmp_path / "page.png"))
    assert (tmp_path / "page.png").stat().st_size > 10000


def _polyline(d, selector: str) -> list[tuple[float, float]]:
    """The points of an SVG polyline, back in map metres (the page flips y)."""
    return d.execute_script("""
        const p = document.querySelector(arguments[0]);
        return Array.from(p.points).map(q => [q.x, q.y]);
    """, selector)


def test_goto_button_moves_robot_along_the_drawn_path(page, live, tmp_path):
    assert _count(page, "#route-path") == 0
    start = page.find_element(By.ID, "robot")
    x0, y0 = float(start.get_attribute("data-x")), float(start.get_attribute("data-y"))
    page.find_element(By.CSS_SELECTOR, 'button.goto[data-target="meetingRoom"]').click()
    _wait(page, lambda: _count(page, "#route-path") == 1)
    route = page.find_element(By.CSS_SELECTOR, "#route-path")
    assert route.get_attribute("data-target") == "meetingRoom"
    assert route.get_attribute("data-kind") == "drive"
    assert int(route.get_attribute("data-points")) > 50
    assert _count(page, "#route circle.waypoint") >= 4  # robot, both sides of the door, the room's node
    assert "meetingRoom" in page.find_element(By.ID, "robot-status").text
    assert page.find_element(By.ID, "reply").text.startswith("robot: I am in the meeting room")
    with WorldKB.open(live.world, readonly=True) as kb:
        node = kb.query_one(term("topo_node", "meetingRoom_node", Var("_K"), Var("P"), Var("_A")))["P"]
        pose = kb.query_one(term("robot_pose", Var("P")))["P"]
    assert pose.args[:2] == pytest.approx(node.args[:2], abs=1e-3)
    robot = page.find_element(By.ID, "robot")
    x1, y1 = float(robot.get_attribute("data-x")), float(robot.get_attribute("data-y"))
    assert (x1, y1) == pytest.approx(pose.args[:2], abs=1e-3)
    # the path drawn runs from where the robot stood to where it stands now
    m = live.server.view.semantic_map().map
    ox, oy, H = m.origin[0], m.origin[1], m.height * m.resolution
    pts = [(px + ox, H - py + oy) for px, py in _polyline(page, "#route-path")]
    assert pts[0] == pytest.approx((x0, y0), abs=0.01) and pts[-1] == pytest.approx((x1, y1), abs=0.01)
    page.save_screenshot(str(tmp_path / "route.png"))


def test_typed_command_shows_its_frames(page, tmp_path):
    box = page.find_element(By.ID, "command")
    box.send_keys("go to the lab and then to the meeting room")
    page.find_element(By.ID, "command-send").click()
    _wait(page, lambda: _count(page, "#turn .frame") == 2)
    frames = [f.get_attribute("data-frame") for f in page.find_elements(By.CSS_SELECTOR, "#turn .frame")]
    assert frames == ["MOTION", "MOTION"]
    goal = page.find_element(By.CSS_SELECTOR, '#turn .frame tr[data-element="GOAL"] td').text
    assert goal == "to the lab"
    assert page.find_element(By.ID, "reply").text.startswith("robot: I am in the lab")
    assert "laboratory" in page.find_element(By.CSS_SELECTOR, "#turn .grounding").text
    _wait(page, lambda: "meetingRoom" in page.find_element(By.ID, "robot-status").text)
    page.save_screenshot(str(tmp_path / "command.png"))


def _say(d, text: str) -> str:
    """Type a line into the command box, send it, and return the robot's reply once it shows."""
    before = d.find_element(By.ID, "conversation").get_attribute("childElementCount")
    box = d.find_element(By.ID, "command")
    box.clear()
    box.send_keys(text)
    d.find_element(By.ID, "command-send").click()
    _wait(d, lambda: d.find_element(By.ID, "conversation").get_attribute("childElementCount") != before)
    return d.find_element(By.ID, "reply").text


def _click(d, selector: str) -> str:
    before = d.find_element(By.ID, "conversation").get_attribute("childElementCount")
    d.find_element(By.CSS_SELECTOR, selector).click()
    _wait(d, lambda: d.find_element(By.ID, "conversation").get_attribute("childElementCount") != before, 40)
    return d.find_element(By.ID, "reply").text


def test_go_to_the_printer_gets_the_robots_help_question(page, tmp_path):
    reply = _say(page, "go to the printer")
    assert reply.startswith("robot: I don't know where the printer is. Can you show me?")
    assert page.find_element(By.CSS_SELECTOR, '#turn .frame[data-frame="MOTION"]')
    assert page.find_element(By.ID, "answer").is_displayed()  # yes / no buttons
    assert "CHelp" in page.find_element(By.ID, "robot-status").text
    page.save_screenshot(str(tmp_path / "help.png"))


def test_printer_is_shown_to_the_robot_and_added_from_the_page(page, live, tmp_path):
    assert _count(page, '#scene g.scene-object[data-name="printer1"]') == 1  # in the building only
    _say(page, "go to the printer")
    assert _click(page, "#answer-yes") == "robot: I am following you."
    _wait(page, lambda: _count(page, "#person") == 1)
    assert _click(page, 'button.walk[data-target="printer1"]').startswith("robot: I followed you")
    route = page.find_element(By.CSS_SELECTOR, "#route-path")
    assert route.get_attribute("data-kind") == "follow" and float(route.get_attribute("data-length")) > 3
    page.save_screenshot(str(tmp_path / "followed.png"))
    assert "What is it?" in _click(page, 'button.point[data-target="printer1"]')
    assert _say(page, "this is the printer") == "robot: Is this the printer?"
    assert _say(page, "yes").startswith("robot: Thank you: I added the printer (printer1)")
    _wait(page, lambda: _count(page, '#objects g.object[data-name="printer1"]') == 1)
    assert _count(page, '#scene g.scene-object[data-name="printer1"]') == 0
    assert _say(page, "go to the printer").startswith("robot: I am at the printer")
    with WorldKB.open(live.world, readonly=True) as kb:
        assert kb.query_one(term("instance_of", "printer1", "Printer")) is not None
    page.save_screenshot(str(tmp_path / "added.png"))


def test_object_moved_elsewhere_is_redrawn_live(page, live):
    obj = page.find_element(By.CSS_SELECTOR, '#objects g.object[data-class="Plant"]')
    name = obj.get_attribute("data-name")
    with WorldKB.open(live.world) as kb:  # another process's `semmap` would do the same
        old = kb.query_one(term("object", name, Var("P"), Var("Props")))
        with kb.transaction():
            kb.retract(term("object", name, old["P"], old["Props"]))
            kb.assert_(term("object", name, term("pose", 2.0, 1.0, 0.0), old["Props"]))
    sel = f'#objects g.object[data-name="{name}"]'
    _wait(page, lambda: page.find_element(By.CSS_SELECTOR, sel).get_attribute("data-x") == "2")
    assert _wait(page, lambda: "changed" in page.find_element(By.CSS_SELECTOR, sel).get_attribute("class"), timeout=5)


def test_post_without_token_from_the_page_is_refused(page, live):
    before = world_bytes(live.world)
    status = page.execute_async_script("""
        const done = arguments[arguments.length - 1];
        fetch('/api/goto', {method: 'POST', headers: {'Content-Type': 'application/json'},
                            body: JSON.stringify({target: 'laboratory'})}).then(r => done(r.status));
    """)
    assert status == 403
    assert world_bytes(live.world) == before


def test_failed_goto_shows_the_server_message(page, live):
    kb = WorldKB.open(live.world)  # hold the write lock: the move cannot be journaled
    try:
        page.find_element(By.CSS_SELECTOR, 'button.goto[data-target="bathroom"]').click()
        _wait(page, lambda: "error" in page.find_element(By.ID, "status").get_attribute("class"))
        assert "another process" in page.find_element(By.ID, "status").text
        assert _count(page, "#route-path") == 0
    finally:
        kb.close()


def test_prolog_box_is_hidden_without_allow_prolog(page):
    assert not page.find_element(By.ID, "prolog-box").is_displayed()
    assert page.find_element(By.ID, "prolog-off").is_displayed()


def test_prolog_box_answers_when_allowed(browser, office):
    server = LiveServer(office, allow_prolog=True)
    try:
        open_page(browser, server.url)
        browser.find_element(By.ID, "query").send_keys("located_in(door1, A)")
        browser.find_element(By.ID, "query-send").click()
        _wait(browser, lambda: _count(browser, "#answers li.answer") >= 1)
        assert browser.find_element(By.CSS_SELECTOR, "#answers li.answer").text == "A = corridor"
    finally:
        server.stop()


def test_place_graph_is_drawn_with_a_button_per_place(page, live, tmp_path):
    from tests.web.test_api import _add_places

    _add_places(live.world)
    _wait(page, lambda: _count(page, "#places circle.place") == 2)
    assert _count(page, "#places line.place-edge") == 1
    assert _count(page, "button.goto.place") == 2
    assert "place corridor1" in page.find_element(By.ID, "robot-status").text  # the start: home
    page.find_element(By.CSS_SELECTOR, 'button.goto[data-target="office1"]').click()
    _wait(page, lambda: "place office1" in page.find_element(By.ID, "robot-status").text)
    _wait(page, lambda: "robot: I am at" in page.find_element(By.ID, "status").text)
    page.save_screenshot(str(tmp_path / "places.png"))


def test_click_on_the_map_walks_you_there_and_the_robot_follows(page, live, tmp_path):
    _say(page, "follow me")
    _wait(page, lambda: "following you" in page.find_element(By.ID, "robot-status").text)
    # a click on the corridor at (6.0, 6.0) m: from map metres to the SVG's screen position
    before = page.find_element(By.ID, "conversation").get_attribute("childElementCount")
    page.execute_script("""
        const svg = document.getElementById('map');
        const H = svg.viewBox.baseVal.height, [x, y, ox, oy] = arguments;
        const p = new DOMPoint(x - ox, H - (y - oy)).matrixTransform(svg.getScreenCTM());
        svg.dispatchEvent(new MouseEvent('click', {clientX: p.x, clientY: p.y, bubbles: true}));
    """, 6.0, 6.0, *live.server.view.semantic_map().map.origin[:2])
    _wait(page, lambda: page.find_element(By.ID, "conversation").get_attribute("childElementCount") != before, 40)
    assert page.find_element(By.ID, "reply").text.startswith("robot: I followed you")
    person = page.find_element(By.ID, "person")
    assert (float(person.get_attribute("data-x")), float(person.get_attribute("data-y"))) == \
        pytest.approx((6.0, 6.0), abs=0.05)
    assert page.find_element(By.CSS_SELECTOR, "#route-path").get_attribute("data-kind") == "follow"
    page.save_screenshot(str(tmp_path / "walked.png"))
