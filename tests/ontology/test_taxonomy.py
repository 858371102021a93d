import owlready2
import pytest
import rdflib

from ontology.errors import OntologyError
from ontology.taxonomy import DEFAULT_DOMAIN, SourceKind, Taxonomy, load_taxonomy, load_world_taxonomy
from tests.ontology.conftest import small_taxonomy


# ---------------------------------------------------------------- inheritance

def test_class_gets_the_nearest_ancestors_value_at_each_depth(small):
    assert small.property("Artifact", "color") == "grey"      # own, depth 0
    assert small.property("Container", "color") == "white"    # overrides Artifact
    assert small.property("Cup", "color") == "white"          # inherited 1 step up
    assert small.property("Teacup", "color") == "green"       # overrides again, 2 below Container
    assert small.property("Teacup", "movable") is True        # inherited 3 steps up


def test_resolution_names_the_class_and_distance(small):
    r = small.resolve("Teacup", "movable")
    assert (r.source, r.kind, r.distance) == ("Artifact", SourceKind.CLASS, 3)


def test_unset_value_is_none_not_invented(small):
    assert small.property("Kitchen", "color") is None
    assert small.class_size("Artifact") is None


def test_multiple_inheritance_takes_the_alphabetically_first_parent_at_equal_distance(small):
    # Mug's parents: Container (white) and Tableware (blue), both 1 step up
    r = small.resolve("Mug", "color")
    assert (r.value, r.source) == ("white", "Container")


def test_multiple_inheritance_reaches_a_key_only_one_parent_has(small):
    assert small.property("Mug", "typicalLocation") == ("Kitchen",)
    assert small.class_size("Mug") is None


def test_multiple_inheritance_prefers_the_nearer_class_over_name_order(small):
    small.set_property("Tableware", "size", (0.1, 0.1, 0.1))
    small.add_class("Jug", ["Cup", "Tableware"])
    # Cup's own size is 1 step up, as is Tableware's: Cup wins by name
    assert small.resolve("Jug", "size").source == "Cup"
    small.unset_property("Cup", "size")
    assert small.resolve("Jug", "size").source == "Tableware"


def test_breadth_first_order_follows_parents_in_name_order(small):
    # B1 < Z1 by name; B1's parent Zed and Z1's parent Alpha are both 2 steps up.
    tax = Taxonomy.empty()
    for name, parents in [("Alpha", ["Thing"]), ("Zed", ["Thing"]), ("B1", ["Zed"]), ("Z1", ["Alpha"]),
                          ("Leaf", ["B1", "Z1"])]:
        tax.add_class(name, parents)
    tax.set_property("Alpha", "color", "red")
    tax.set_property("Zed", "color", "blue")
    assert tax.ancestors("Leaf") == ["B1", "Z1", "Zed", "Alpha"]
    assert tax.resolve("Leaf", "color").source == "Zed"


def test_instance_own_value_wins_over_every_class(small):
    r = small.resolve_for(["Teacup"], "color", own={"color": "purple"}, name="cup7")
    assert (r.value, r.source, r.kind) == ("purple", "cup7", SourceKind.INSTANCE)


def test_instance_with_two_classes_searches_them_in_the_given_order(small):
    assert small.resolve_for(["Teacup", "Container"], "color").source == "Teacup"
    assert small.resolve_for(["Container", "Teacup"], "color").source == "Container"
    # a nearer class still wins over the order: Mug has no colour of its own
    assert small.resolve_for(["Mug", "Teacup"], "color").source == "Teacup"


def test_properties_lists_every_inherited_key(small):
    assert small.properties("Teacup") == {"movable": True, "color": "green", "size": (0.08, 0.08, 0.09)}


def test_ancestors_nearest_first_and_descendants(small):
    assert small.ancestors("Teacup") == ["Cup", "Container", "Artifact"]
    assert small.descendants("Container") == ["Cup", "Mug", "Teacup"]


# ---------------------------------------------------------------- names

@pytest.mark.parametrize("phrase", ["emergency door", "emergency doors", "EmergencyDoor", "the emergency door",
                                    "Emergency Doors", "fire exit"])
def test_resolve_class_turns_a_phrase_into_the_class(phrase):
    assert load_taxonomy().resolve_class(phrase) == "EmergencyDoor"


def test_resolve_class_of_an_unknown_phrase_is_none():
    assert load_taxonomy().resolve_class("flux capacitor") is None


def test_label_of_a_class():
    assert load_taxonomy().label("EmergencyDoor") == "emergency door"


# ---------------------------------------------------------------- edits

def test_added_class_inherits_at_once(small):
    small.add_class("Saucer", ["Tableware"])
    assert small.property("Saucer", "color") == "blue"
    assert small.is_class("Saucer")


def test_moved_class_inherits_from_its_new_parent(small):
    small.move_class("Cup", ["Tableware"])
    assert small.property("Cup", "color") == "blue"
    assert small.ancestors("Teacup") == ["Cup", "Tableware", "Artifact"]


def test_removed_class_is_gone(small):
    small.remove_class("Teacup")
    assert not small.is_class("Teacup")
    assert small.resolve_class("tea cup") is None


def test_unset_property_falls_back_to_inheritance(small):
    small.unset_property("Teacup", "color")
    assert small.property("Teacup", "color") == "white"


def _bad_edits():
    return [
        ("add_class", ("Cup", ["Artifact"]), "already exists"),
        ("add_class", ("cup", ["Artifact"]), "UpperCamelCase"),
        ("add_class", ("CUP", ["Artifact"]), "clashes"),
        ("add_class", ("Plate", ["Dish"]), "unknown class 'Dish'"),
        ("add_class", ("TeaCup2", ["Cup"], "tea cup"), "already used by class Teacup"),
        ("add_class", ("Thing", ["Artifact"]), "UpperCamelCase"),
        ("remove_class", ("Container",), "has subclasses"),
        ("remove_class", ("Kitchen",), "typicalLocation of Tableware"),
        ("remove_class", ("Nope",), "unknown class"),
        ("move_class", ("Container", ["Teacup"]), "cycle"),
        ("move_class", ("Container", ["Container"]), "its own parent"),
        ("move_class", ("Container", []), "at least one parent"),
        ("set_property", ("Cup", "size", "1x2"), "size"),
        ("set_property", ("Cup", "size", (1, 2, -3)), "size height"),
        ("set_property", ("Cup", "movable", "perhaps"), "movable takes true or false"),
        ("set_property", ("Cup", "movable", 1), "movable takes true or false"),
        ("set_property", ("Cup", "color", "Dark Red"), "color"),
        ("set_property", ("Cup", "typicalLocation", "Attic"), "unknown class 'Attic'"),
        ("set_property", ("Cup", "weight", "3"), "unknown property key 'weight'"),
        ("set_property", ("Saucer", "color", "red"), "unknown class 'Saucer'"),
        ("unset_property", ("Cup", "color"), "no own value for color"),
    ]


@pytest.mark.parametrize("method,params,message", _bad_edits(), ids=[f"{m}-{p[0]}-{msg[:12]}" for m, p, msg in _bad_edits()])
def test_bad_edit_raises_and_changes_nothing_in_memory_or_on_disk(small, method, params, message):
    path = small.path
    before_bytes = path.read_bytes()
    before = (small.classes(), {c: small.parents(c) for c in small.classes()},
              {c: small.own_properties(c) for c in small.classes()}, small.to_bytes("ntriples"))
    with pytest.raises(OntologyError, match=message):
        getattr(small, method)(*params)
    after = (small.classes(), {c: small.parents(c) for c in small.classes()},
             {c: small.own_properties(c) for c in small.classes()}, small.to_bytes("ntriples"))
    assert after == before
    assert path.read_bytes() == before_bytes


def test_edited_file_reloads_in_rdflib_and_owlready2(small):
    small.add_class("Saucer", ["Tableware"], alt_labels=["small plate"])
    small.set_property("Saucer", "size", "0.15,0.15,0.02")
    small.move_class("Mug", ["Cup"])
    small.remove_class("Teacup")
    small.save()
    g = rdflib.Graph().parse(small.path, format="xml")
    sm = rdflib.Namespace("https://w3id.org/semmap/domain#")
    assert (sm.Saucer, rdflib.RDFS.subClassOf, sm.Tableware) in g
    assert (sm.Saucer, sm.width, None) in g
    assert (sm.Teacup, None, None) not in g
    world = owlready2.World()
    onto = world.get_ontology(small.path.as_uri()).load()
    assert onto.Mug.is_a == [onto.Cup]
    again = load_taxonomy(small.path)
    assert again.class_size("Saucer") == (0.15, 0.15, 0.02)
    assert again.resolve_class("small plates") == "Saucer"


def test_save_is_atomic_and_leaves_no_temporary_file(small):
    small.set_property("Cup", "color", "red")
    small.save()
    assert [p.name for p in small.path.parent.iterdir()] == ["domain.owl"]


def test_failed_save_keeps_the_old_file(small, tmp_path):
    before = small.path.read_bytes()
    small.set_property("Cup", "color", "red")
    with pytest.raises(OntologyError, match="cannot write"):
        small.save(tmp_path / "missing" / "domain.owl")
    assert small.path.read_bytes() == before


def test_two_taxonomies_in_one_process_are_independent(small):
    other = load_taxonomy(small.path)
    other.set_property("Cup", "color", "black")
    other.add_class("Saucer", ["Tableware"])
    assert small.property("Cup", "color") == "white"
    assert not small.is_class("Saucer")


# ---------------------------------------------------------------- loading

def test_world_without_domain_owl_gets_the_packaged_copy(tmp_path):
    tax = load_world_taxonomy(tmp_path)
    assert (tmp_path / "domain.owl").read_bytes() == DEFAULT_DOMAIN.read_bytes()
    assert tax.path == tmp_path / "domain.owl"


def test_unreadable_domain_owl_is_an_error_naming_the_file(tmp_path):
    bad = tmp_path / "domain.owl"
    bad.write_text("<rdf:RDF this is not xml")
    with pytest.raises(OntologyError, match="domain.owl: not a readable OWL file"):
        load_taxonomy(bad)


def test_hand_edited_value_of_the_wrong_type_is_an_error_naming_the_class(tmp_path):
    text = small_taxonomy().to_bytes().decode()
    text = text.replace('<movable rdf:datatype="http://www.w3.org/2001/XMLSchema#boolean">true</movable>',
                        '<movable rdf:datatype="http://www.w3.org/2001/XMLSchema#string">often</movable>')
    (tmp_path / "domain.owl").write_text(text)
    with pytest.raises(OntologyError, match="class Artifact: movable takes true or false"):
        load_taxonomy(tmp_path / "domain.owl")
