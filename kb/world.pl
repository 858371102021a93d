/*  semmap world knowledge: the schema and the derived rules.

    World facts (this environment) and domain facts (exported from the OWL
    taxonomy) live in the module of one world; this module holds only the
    rules.  The exported predicates are module-transparent: called as
    World:position(X, P) they read the facts of module World.  Loaded with a
    snapshot in plain swipl,

        swipl kb/world.pl world/world.pl

    the facts are in `user` and the same rules answer there.
*/
:- module(world,
          [ position/2,
            isa/2,
            property/3,
            property_source/4,
            located_in/2,
            world_fact/1,
            domain_fact/1,
            schema_predicate/3,
            declare_schema/1
          ]).
:- use_module(library(lists), [member/2, append/2, append/3, list_to_set/2]).

:- module_transparent
       position/2, isa/2, property/3, property_source/4, located_in/2,
       world_fact/1, domain_fact/1.

%! schema_predicate(?Name, ?Arity, ?Kind) is nondet.
%
%  The facts a world holds.  Kind is `world` (this environment, from
%  mapping, perception and dialogue) or `domain` (from the taxonomy).
schema_predicate(area, 1, world).
schema_predicate(area_tag, 2, world).
schema_predicate(object, 3, world).
schema_predicate(instance_of, 2, world).
schema_predicate(label, 2, world).
schema_predicate(in_area, 2, world).
schema_predicate(cell, 5, world).
schema_predicate(door_between, 3, world).
schema_predicate(topo_node, 4, world).
schema_predicate(topo_edge, 3, world).
schema_predicate(approach, 2, world).
schema_predicate(robot_pose, 1, world).
schema_predicate(home_pose, 1, world).
schema_predicate(object_history, 3, world).
schema_predicate(place, 2, world).
schema_predicate(place_vertex, 3, world).
schema_predicate(place_transition, 3, world).
schema_predicate(place_pose, 2, world).
schema_predicate(subclass_of, 2, domain).
schema_predicate(class_property, 3, domain).

%! declare_schema(+Module) is det.
%
%  Declare every schema predicate dynamic in Module, so a world with no
%  facts of a kind answers `false` rather than raising an existence error.
declare_schema(M) :-
    forall(schema_predicate(Name, Arity, _),
           dynamic(M:Name/Arity)).

%! world_fact(?Fact) is nondet.
%
%  Fact is a world fact of the calling world.
world_fact(Fact) :-
    context_module(M),
    schema_predicate(Name, Arity, world),
    functor(Fact, Name, Arity),
    M:Fact.

%! domain_fact(?Fact) is nondet.
%
%  Fact is a domain fact (subclass_of/2, class_property/3) of the calling world.
domain_fact(Fact) :-
    context_module(M),
    schema_predicate(Name, Arity, domain),
    functor(Fact, Name, Arity),
    M:Fact.

%! position(?Name, -Pose) is nondet.
%
%  Where the robot goes to reach Name, as pose(X, Y, Theta) in metres in the
%  map frame: an area's dynamic topological node (else the pose of its tag),
%  an object's approach pose in front of it (else its own pose), a place's
%  pose (else its first vertex).  Semidet when Name is bound.
position(Name, Pose) :-
    context_module(M),
    (   nonvar(Name)
    ->  position_in(M, Name, Pose0), !, Pose = Pose0
    ;   position_in(M, Name, Pose)
    ).

position_in(M, Area, Pose) :-
    M:area(Area),
    (   M:topo_node(_, dynamic, Pose0, Area) -> Pose = Pose0
    ;   M:area_tag(Area, Pose)
    ).
position_in(M, Object, Pose) :-
    M:object(Object, OwnPose, _),
    (   M:approach(Object, Pose0) -> Pose = Pose0
    ;   Pose = OwnPose
    ).
position_in(M, Place, Pose) :-
    M:place(Place, _),
    (   M:place_pose(Place, Pose0) -> Pose = Pose0
    ;   M:place_vertex(Place, _, Pose0) -> Pose = Pose0
    ).

%! isa(?Name, ?Class) is nondet.
%
%  Name is an instance of Class or of one of its subclasses, or Name is a
%  class below Class.  Transitive over instance_of/2 and subclass_of/2;
%  terminates on cyclic taxonomies; each Class once per Name, nearest first.
isa(Name, Class) :-
    context_module(M),
    (   nonvar(Name)
    ->  true
    ;   setof(N, C^(M:instance_of(N, C) ; M:subclass_of(N, C)), Names),
        member(Name, Names)
    ),
    class_chain(M, Name, Chain),
    member(Class, Chain).

% class_chain(+M, +Name, -Classes): the classes above Name, nearest first:
% breadth-first from Name's instance_of/2 classes (in the order of their
% facts), then up subclass_of/2, each class's parents in standard order of
% their names (so ties between parents do not depend on clause order), each
% class once.  ontology/taxonomy.py resolves with the same rule.
class_chain(M, Name, Chain) :-
    findall(C, M:instance_of(Name, C), Direct0),
    (   Direct0 == []
    ->  findall(S, M:subclass_of(Name, S), Direct1),
        sort(Direct1, Direct)
    ;   Direct = Direct0
    ),
    subclass_bfs(Direct, M, [Name], Chain).

subclass_bfs([], _, _, []).
subclass_bfs([C|Queue], M, Seen, Chain) :-
    (   memberchk(C, Seen)
    ->  subclass_bfs(Queue, M, Seen, Chain)
    ;   Chain = [C|Rest],
        findall(S, M:subclass_of(C, S), Supers0),
        sort(Supers0, Supers),
        append(Queue, Supers, Queue1),
        subclass_bfs(Queue1, M, [C|Seen], Rest)
    ).

%! property(+Name, ?Key, -Value) is nondet.
%
%  The value of Key for Name: the instance's own value (from its object/3
%  property list) when it has one, otherwise the values of the nearest class
%  (breadth-first, parents in name order, see isa/2) that has one.  The world may contradict the
%  domain: an own value always wins, silently.  With Key unbound, enumerates
%  every key once, own keys first.  Name may also be a class.
property(Name, Key, Value) :-
    context_module(M),
    property_in(M, Name, Key, Value, _).

%! property_source(+Name, ?Key, -Value, -Source) is nondet.
%
%  As property/3; Source is `own` or class(Class), the class that gave it.
property_source(Name, Key, Value, Source) :-
    context_module(M),
    property_in(M, Name, Key, Value, Source).

property_in(M, Name, Key, Value, Source) :-
    nonvar(Key), !,
    (   M:object(Name, _, Props), memberchk(Key-Value0, Props)
    ->  Value = Value0, Source = own
    ;   M:class_property(Name, Key, _)
    ->  M:class_property(Name, Key, Value), Source = class(Name)
    ;   class_chain(M, Name, Chain),
        class_value(M, Chain, Key, Value, Class),
        Source = class(Class)
    ).
property_in(M, Name, Key, Value, Source) :-
    findall(K, (M:object(Name, _, Props), member(K-_, Props)), Own),
    findall(K, M:class_property(Name, K, _), Self),
    class_chain(M, Name, Chain),
    findall(K, (member(C, Chain), M:class_property(C, K, _)), Inherited),
    append([Own, Self, Inherited], All),
    list_to_set(All, Keys),
    member(Key, Keys),
    property_in(M, Name, Key, Value, Source).

% The values of the first class in Chain that has Key.
class_value(M, Chain, Key, Value, Class) :-
    member(Class, Chain),
    M:class_property(Class, Key, _), !,
    M:class_property(Class, Key, Value).

%! located_in(?Name, ?Area) is nondet.
%
%  Name is in Area: its in_area/2 fact, else the area of the cell that
%  holds its pose.
located_in(Name, Area) :-
    context_module(M),
    (   M:in_area(Name, Area)
    ;   M:object(Name, pose(X, Y, _), _),
        \+ M:in_area(Name, _),
        M:cell(_, box(X0, Y0, X1, Y1), Area0, _, _),
        Area0 \== '',
        X >= X0, X < X1, Y >= Y0, Y < Y1
    ->  Area = Area0
    ).
