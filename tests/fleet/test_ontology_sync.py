"""Ontology edits sync too: the domain facts travel, and domain.owl follows on the robots that pull them."""

from __future__ import annotations

from tests.fleet._fleet import semmap, sync


def test_an_ontology_edit_on_one_robot_reaches_the_others_kb_and_domain_owl(tmp_path, oxigraph):
    a, b = tmp_path / "a", tmp_path / "b"
    for w in (a, b):
        assert semmap("init", "-w", str(w)).returncode == 0
    sync(a, oxigraph.url, "ra")
    sync(b, oxigraph.url, "rb")
    for edit in (["add-class", "SecurityDoor", "--parent", "Door"], ["set", "SecurityDoor", "color", "grey"],
                 ["set", "Printer", "color", "red"]):
        done = semmap("ontology", "-w", str(a), *edit)
        assert done.returncode == 0, done.stderr
    pushed = sync(a, oxigraph.url, "ra")  # subclass_of + two class_property facts, grey printers retracted
    assert (pushed.pushed_added, pushed.pushed_retracted) == (3, 1)
    report = sync(b, oxigraph.url, "rb")
    assert report.pulled_applied >= 3 and not report.notes, report.notes
    shown = semmap("ontology", "-w", str(b), "why", "SecurityDoor", "color", "--json")
    assert shown.returncode == 0, shown.stderr
    assert '"grey"' in shown.stdout
    printer = semmap("query", "-w", str(b), "class_property('Printer', color, V)")
    assert printer.stdout.strip() == "V = red."
    classes = semmap("ontology", "-w", str(b), "classes", "--under", "Door")
    assert "SecurityDoor" in classes.stdout                    # domain.owl has the new class
    assert sync(b, oxigraph.url, "rb").pushed == 0             # and nothing comes back as b's own edit
