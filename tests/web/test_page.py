"""The page in headless Chromium: it draws the world, moves the robot, shows frames."""

from __future__ import annotations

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
    return WebDriverWait(d, timeout).until(lambda _: fn())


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


def test_goto_button_moves_robot_and_draws_route(page, live, tmp_path):
    assert _count(page, "#route-path") == 0
    page.find_element(By.CSS_SELECTOR, 'button.goto[data-target="meetingRoom"]').click()
    _wait(page, lambda: _count(page, "#route-path") == 1)
    route = page.find_element(By.CSS_SELECTOR, "#route-path")
    assert route.get_attribute("data-target") == "meetingRoom"
    assert int(route.get_attribute("data-points")) > 50
    assert "meetingRoom" in page.find_element(By.ID, "robot-status").text
    with WorldKB.open(live.world, readonly=True) as kb:
        node = kb.query_one(term("topo_node", "meetingRoom_node", Var("_K"), Var("P"), Var("_A")))["P"]
        pose = kb.query_one(term("robot_pose", Var("P")))["P"]
    assert pose == node
    robot = page.find_element(By.ID, "robot")
    assert float(robot.get_attribute("data-x")) == node.args[0]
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
    assert page.find_element(By.ID, "reply").text.startswith("robot: Going to the lab")
    assert "laboratory" in page.find_element(By.CSS_SELECTOR, "#turn .grounding").text
    _wait(page, lambda: "meetingRoom" in page.find_element(By.ID, "robot-status").text)
    page.save_screenshot(str(tmp_path / "command.png"))


def test_command_the_robot_cannot_ground_shows_its_question(page):
    page.find_element(By.ID, "command").send_keys("go to the printer")
    page.find_element(By.ID, "command-send").click()
    _wait(page, lambda: _count(page, "#turn .frame") == 1)
    assert "?" in page.find_element(By.ID, "reply").text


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
    assert "changed" in page.find_element(By.CSS_SELECTOR, sel).get_attribute("class")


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
    assert "place office1" in page.find_element(By.ID, "robot-status").text  # the start
    page.find_element(By.CSS_SELECTOR, 'button.goto[data-target="corridor1"]').click()
    _wait(page, lambda: "place corridor1" in page.find_element(By.ID, "robot-status").text)
    _wait(page, lambda: "arrived" in page.find_element(By.ID, "status").text)
    page.save_screenshot(str(tmp_path / "places.png"))
