"""The fleet's merge rules, with the real Oxigraph server on loopback (docs/fleet.md)."""

from __future__ import annotations

from tests.fleet._fleet import change, new_world, shared, sync

DOOR = "object(door1,pose(1.0,2.0,0.0),['-'(color,brown)])"


def test_a_fact_one_robot_adds_reaches_every_other_robot(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["area(kitchen)", "label(kitchen,kitchen)"])
    b = new_world(tmp_path / "b")
    c = new_world(tmp_path / "c", ["area(lab)"])
    for w, r in ((a, "ra"), (b, "rb"), (c, "rc"), (a, "ra"), (b, "rb")):
        sync(w, oxigraph.url, r)
    assert shared(a) == shared(b) == shared(c) == ["area(kitchen)", "area(lab)", "label(kitchen,kitchen)"]


def test_a_retraction_reaches_every_robot_even_of_a_fact_another_robot_said(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["area(kitchen)", "area(lab)"])
    b = new_world(tmp_path / "b")
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")
    change(b, remove=["area(kitchen)"])
    report = sync(b, oxigraph.url, "rb")
    assert (report.pushed_added, report.pushed_retracted) == (0, 1)
    sync(a, oxigraph.url, "ra")
    assert shared(a) == shared(b) == ["area(lab)"]


def test_a_retracted_fact_added_again_later_is_back_everywhere(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["area(kitchen)"])
    b = new_world(tmp_path / "b")
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")
    change(a, remove=["area(kitchen)"])
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")
    assert shared(b) == []
    change(b, add=["area(kitchen)"])
    sync(b, oxigraph.url, "rb")
    sync(a, oxigraph.url, "ra")
    assert shared(a) == shared(b) == ["area(kitchen)"]


def test_two_robots_moving_one_object_keep_the_latest_and_the_other_in_history(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", [DOOR, "instance_of(door1,'Door')"])
    b = new_world(tmp_path / "b")
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")
    change(a, remove=[DOOR], add=["object(door1,pose(5.0,5.0,0.0),['-'(color,brown)])"])
    sync(a, oxigraph.url, "ra")          # a's move is stated first ...
    change(b, remove=[DOOR], add=["object(door1,pose(9.0,9.0,0.0),['-'(color,brown)])"])
    report = sync(b, oxigraph.url, "rb")  # ... b's later: b's observation wins
    assert any("door1" in m for m in report.moves)
    sync(a, oxigraph.url, "ra")
    facts = shared(a)
    assert facts == shared(b)
    objects = [f for f in facts if f.startswith("object(")]
    assert objects == ["object(door1,pose(9.0,9.0,0.0),['-'(color,brown)])"]
    history = [f for f in facts if f.startswith("object_history(door1,pose(5.0,5.0,0.0),")]
    assert len(history) == 1


def test_a_name_two_robots_minted_for_different_things_is_kept_apart_and_reported(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["object(printer1,pose(1.0,1.0,0.0),[])", "instance_of(printer1,'Printer')"])
    b = new_world(tmp_path / "b", ["object(printer1,pose(20.0,5.0,0.0),[])", "instance_of(printer1,'Printer')",
                                   "in_area(printer1,lab)"])
    sync(a, oxigraph.url, "ra")           # a minted printer1 first
    report = sync(b, oxigraph.url, "rb")  # b minted it too: b's becomes printer1_rb
    assert report.clashes and "printer1_rb" in report.clashes[0]
    sync(b, oxigraph.url, "rb")           # b pushes its rename
    c = new_world(tmp_path / "c")
    sync(c, oxigraph.url, "rc")
    report_a = sync(a, oxigraph.url, "ra")
    assert report_a.clashes and "printer1_rb" in report_a.clashes[0]
    sync(b, oxigraph.url, "rb")
    facts = shared(a)
    assert facts == shared(b) == shared(c)
    assert "object(printer1,pose(1.0,1.0,0.0),[])" in facts
    assert "object(printer1_rb,pose(20.0,5.0,0.0),[])" in facts
    assert "in_area(printer1_rb,lab)" in facts and "in_area(printer1,lab)" not in facts
    assert "instance_of(printer1,'Printer')" in facts and "instance_of(printer1_rb,'Printer')" in facts
    assert not any(f.startswith("object(printer1,pose(20.0") for f in facts)


def test_two_robots_started_from_one_map_mint_its_objects_alike_and_clash_on_none(tmp_path, oxigraph):
    """Both robots hold the same building's objects (or the same one seen 0.3 m apart): one thing each."""
    a = new_world(tmp_path / "a", [DOOR, "instance_of(door1,'Door')", "object(printer1,pose(3.0,1.0,0.0),[])"])
    b = new_world(tmp_path / "b", [DOOR, "instance_of(door1,'Door')", "object(printer1,pose(3.3,1.0,0.0),[])"])
    sync(a, oxigraph.url, "ra")
    report = sync(b, oxigraph.url, "rb")
    assert report.clashes == []
    sync(a, oxigraph.url, "ra")
    facts = shared(a)
    assert facts == shared(b)
    assert not any("_rb" in f or "_ra" in f for f in facts)
    assert [f for f in facts if f.startswith("object(printer1,")] == ["object(printer1,pose(3.3,1.0,0.0),[])"]


def test_the_robot_pose_stays_in_its_own_world(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["robot_pose(pose(1.0,2.0,0.0))", "area(hall)"])
    b = new_world(tmp_path / "b", ["robot_pose(pose(7.0,7.0,0.0))"])
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")
    from kb.store import WorldKB
    with WorldKB.open(b, readonly=True) as kb:
        poses = [str(a["P"].args) for a in kb.query_text("robot_pose(P)")]
    assert poses == ["(7.0, 7.0, 0.0)"]
    assert "area(hall)" in shared(b)


def test_an_idle_sync_pushes_and_pulls_nothing(tmp_path, oxigraph):
    a = new_world(tmp_path / "a", ["area(kitchen)"])
    sync(a, oxigraph.url, "ra")
    report = sync(a, oxigraph.url, "ra")
    assert report.pushed == 0 and report.robots_pulled == [] and report.pulled_applied == 0


def test_a_robot_far_behind_pulls_every_batch_it_missed(tmp_path, oxigraph):
    a = new_world(tmp_path / "a")
    b = new_world(tmp_path / "b")
    sync(b, oxigraph.url, "rb")
    from kb.store import WorldKB
    from semmap.fleet_store import store_from_urls
    from semmap.sync import FleetSync
    with WorldKB.open(a) as kb, FleetSync(kb, store_from_urls(oxigraph.url), "ra") as s:
        for i in range(70):  # more batches than a pull names one by one
            kb.assert_(kb.parse_term(f"area(room{i})"))
            if i % 7 == 3:
                kb.retract(kb.parse_term(f"area(room{i - 1})"))
            assert s.sync().batch == i + 1
    report = sync(b, oxigraph.url, "rb")
    assert report.pulled_applied == 70  # each fact once, with its last state (60 present, 10 retracted)
    assert shared(b) == shared(a) and len(shared(b)) == 60
