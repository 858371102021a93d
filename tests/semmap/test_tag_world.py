"""A tagged object enters a built world: facts, cell map, approach pose."""

import json

from kb.store import WorldKB
from kb.terms import Var, term
from perception.signature import InstanceSignature
from semmap.cli_mapping import init_example
from semmap.cli_tag import add_signature_to_world


def test_tagged_object_updates_facts_and_cell_map_of_a_built_world(tmp_path):
    world = tmp_path / "w"
    init_example(world, "office")
    before = json.loads((world / "cellmap.json").read_text())
    with WorldKB.open(world) as kb:
        (x, y) = kb.query(term("position", "corridor", Var("P")))[0]["P"].args[:2]
        sig = InstanceSignature(name="printer1", cls="Printer", label="printer", x=x, y=y + 0.3,
                                theta=0.0, size=(0.5, 0.4, 0.4))
        add_signature_to_world(kb, world, sig)
        assert kb.query(term("instance_of", "printer1", Var("C"))) == [{"C": "Printer"}]
        assert kb.ask(term("approach", "printer1", Var("P")))
        assert kb.query(term("located_in", "printer1", Var("A"))) == [{"A": "corridor"}]
        cells = kb.query(term("cell", Var("I"), Var("B"), Var("A"), Var("O"), Var("D")))
        assert any("printer1" in c["O"] for c in cells)
        assert kb.ask(term("position", "printer1", Var("P")))
    after = json.loads((world / "cellmap.json").read_text())
    assert before != after
    assert "printer1" in (world / "tags.yaml").read_text()
    with WorldKB.open(world) as kb:  # acknowledged: survives reopening
        assert kb.ask(term("object", "printer1", Var("P"), Var("Q")))
