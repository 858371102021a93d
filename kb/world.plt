/*  plunit tests of kb/world.pl: run with
        swipl -g "load_test_files([]), run_tests" -t halt kb/world.pl
    (tests/kb/test_world_pl.py runs them from pytest).
*/
:- begin_tests(world).

:- dynamic user:area/1, user:area_tag/2, user:object/3, user:instance_of/2, user:subclass_of/2,
           user:class_property/3, user:in_area/2, user:cell/5, user:topo_node/4, user:approach/2,
           user:place/2, user:place_pose/2, user:place_vertex/3.

setup :-
    forall(member(P, [area/1, area_tag/2, object/3, instance_of/2, subclass_of/2,
                      class_property/3, in_area/2, cell/5, topo_node/4, approach/2,
                      place/2, place_pose/2, place_vertex/3]),
           ( P = N/A, functor(H, N, A), retractall(user:H) )),
    maplist(assertz, [
        user:area(phdRoom), user:area_tag(phdRoom, pose(1.0, 2.0, 0.0)),
        user:area(lab), user:area_tag(lab, pose(9.0, 9.0, 0.0)),
        user:topo_node(n1, dynamic, pose(1.5, 2.5, 0.0), phdRoom),
        user:topo_node(n2, static, pose(3.0, 2.0, 0.0), phdRoom),
        user:object(printer1, pose(4.0, 4.0, 1.57), [color-red]),
        user:approach(printer1, pose(4.0, 3.4, 1.57)),
        user:object(door1, pose(3.0, 2.0, 0.0), []),
        user:instance_of(printer1, 'Printer'),
        user:instance_of(door1, 'EmergencyDoor'),
        user:subclass_of('Printer', 'Device'),
        user:subclass_of('Device', 'Artifact'),
        user:subclass_of('EmergencyDoor', 'Door'),
        user:subclass_of('Door', 'Passage'),
        user:subclass_of('Door', 'Artifact'),
        user:class_property('Artifact', color, grey),
        user:class_property('Artifact', movable, true),
        user:class_property('Device', movable, false),
        user:class_property('Passage', isPassage, true),
        user:class_property('Door', canBeOpened, true),
        user:class_property('Printer', typicalLocation, 'Office'),
        user:class_property('Printer', typicalLocation, 'PrinterArea'),
        user:in_area(printer1, lab),
        user:cell(c1, box(2.0, 1.0, 4.0, 3.0), phdRoom, [door1], doors(false, true, false, false)),
        user:place(office1, office), user:place_vertex(office1, 3, pose(7.0, 7.0, 0.0))
    ]).

test(area_position_is_its_dynamic_node, [setup(setup), true(P == pose(1.5, 2.5, 0.0))]) :-
    user:position(phdRoom, P).
test(area_without_node_falls_back_to_its_tag, [setup(setup), true(P == pose(9.0, 9.0, 0.0))]) :-
    user:position(lab, P).
test(object_position_is_its_approach_pose, [setup(setup), true(P == pose(4.0, 3.4, 1.57))]) :-
    user:position(printer1, P).
test(object_without_approach_is_its_own_pose, [setup(setup), true(P == pose(3.0, 2.0, 0.0))]) :-
    user:position(door1, P).
test(place_position_is_a_vertex, [setup(setup), true(P == pose(7.0, 7.0, 0.0))]) :-
    user:position(office1, P).
test(unknown_name_has_no_position, [setup(setup), fail]) :-
    user:position(printer2, _).
test(isa_is_transitive, [setup(setup), true(Cs == ['Printer', 'Device', 'Artifact'])]) :-
    findall(C, user:isa(printer1, C), Cs).
test(isa_multiple_parents_breadth_first, [setup(setup), true(Cs == ['EmergencyDoor', 'Door', 'Artifact', 'Passage'])]) :-
    findall(C, user:isa(door1, C), Cs).
test(isa_of_a_class, [setup(setup), true(Cs == ['Device', 'Artifact'])]) :-
    findall(C, user:isa('Printer', C), Cs).
test(isa_survives_a_cycle, [setup((setup, assertz(user:subclass_of('Artifact', 'Printer')))),
                            cleanup(retract(user:subclass_of('Artifact', 'Printer'))),
                            true(Cs == ['Printer', 'Device', 'Artifact'])]) :-
    findall(C, user:isa(printer1, C), Cs).
test(own_value_wins_over_the_domain, [setup(setup), true(V == red)]) :-
    user:property(printer1, color, V).
test(nearest_class_wins, [setup(setup), true(V == false)]) :-
    user:property(printer1, movable, V).
test(inherited_from_a_grandparent, [setup(setup), true(V == grey)]) :-
    user:property(door1, color, V).
test(inherited_through_second_parent, [setup(setup), true(V == true)]) :-
    user:property(door1, isPassage, V).
test(multi_valued_property, [setup(setup), true(Vs == ['Office', 'PrinterArea'])]) :-
    findall(V, user:property(printer1, typicalLocation, V), Vs).
test(property_source_names_the_class, [setup(setup), true(S == class('Door'))]) :-
    user:property_source(door1, canBeOpened, _, S).
test(property_source_own, [setup(setup), true(S == own)]) :-
    user:property_source(printer1, color, _, S).
test(all_keys_each_once, [setup(setup), true(Ks == [color, typicalLocation, movable])]) :-
    findall(K, user:property(printer1, K, _), Ks0),
    list_to_set(Ks0, Ks).
test(located_in_by_fact, [setup(setup), nondet, true(A == lab)]) :-
    user:located_in(printer1, A).
test(located_in_by_cell, [setup(setup), true(A == phdRoom)]) :-
    user:located_in(door1, A).

:- end_tests(world).
