/*  The sandbox for goals a user types (semmap query, the REPL, `?-` lines
    of scripts, the web view's Prolog box): SWI-Prolog's own library(sandbox),
    the one SWISH and Pengines use.  No allow-list of our own: this module
    only tells library(sandbox) that the schema's read-only rules (position/2,
    isa/2, ...) are safe, turns its refusals into one line naming the refused
    predicate, and refuses a database change qualified with another module
    (`system:assertz(F)`), which library(sandbox) lets through and which would
    change a module that is not the world.  Unqualified changes of the world
    (assertz/1, retract/1, ...) are not refused here: kbapi.pl redirects them
    to the journal (see kb_world_change/2).
*/
:- module(kb_sandbox,
          [ kb_check_goal/2,
            kb_refusal_text/2
          ]).
:- use_module(library(sandbox), [safe_goal/1]).
:- use_module(library(lists), [last/2]).

:- multifile sandbox:safe_primitive/1.

%  The schema's rules only read the world they are called in (they are
%  module-transparent, which library(sandbox) cannot follow by itself).
sandbox:safe_primitive(world:position(_, _)).
sandbox:safe_primitive(world:isa(_, _)).
sandbox:safe_primitive(world:property(_, _, _)).
sandbox:safe_primitive(world:property_source(_, _, _, _)).
sandbox:safe_primitive(world:located_in(_, _)).
sandbox:safe_primitive(world:world_fact(_)).
sandbox:safe_primitive(world:domain_fact(_)).
sandbox:safe_primitive(world:schema_predicate(_, _, _)).

%! kb_check_goal(+Module, +Goal) is det.
%
%  Goal may run in Module: library(sandbox) proves it calls only safe code,
%  and it changes no module but Module.  Otherwise throws
%  kb_refused(Text), Text one line naming the refused predicate.
kb_check_goal(M, Goal) :-
    (   qualified_change(Goal, PI)
    ->  format(string(Text), '~q may not be called with a module qualifier: a typed goal changes only the world, and only through the journal (or use `semmap assert`)', [PI]),
        throw(kb_refused(Text))
    ;   true
    ),
    catch(safe_goal(M:Goal), E, refused(E)).

refused(E) :-
    kb_refusal_text(E, Text),
    throw(kb_refused(Text)).

%  Module:Change anywhere in the goal, Change naming a database change (as a
%  goal or as a closure: maplist(system:assertz, L)).
qualified_change(Goal, Name/Arity) :-
    sub_term(Sub, Goal),
    compound(Sub),
    Sub = _:G,
    nonvar(G),
    (   atom(G) -> Name = G, Arity = '_'
    ;   compound(G) -> functor(G, Name, Arity)
    ),
    change_name(Name), !.

change_name(assert).
change_name(asserta).
change_name(assertz).
change_name(retract).
change_name(retractall).
change_name(abolish).
change_name(erase).

%! kb_refusal_text(+SandboxError, -Text) is det.
%
%  One line for an error of library(sandbox): what was refused, reached
%  from which part of the goal, and what to do.
kb_refusal_text(error(permission_error(call, sandboxed, G), _), Text) :-
    strip_module(G, _, Plain),
    callable(Plain),
    functor(Plain, halt, _), !,
    Text = "halt would end semmap rather than answer: leave it out (halt. on a line of its own leaves the REPL)".
kb_refusal_text(error(permission_error(call, sandboxed, G), sandbox(_, Parents)), Text) :- !,
    pi_text(G, PI),
    reached_from(Parents, From),
    format(string(Text), '~w may not be called in a typed goal~w: SWI-Prolog\'s library(sandbox) refuses it (--unsafe runs the full toplevel in semmap query and repl)', [PI, From]).
kb_refusal_text(error(instantiation_error, sandbox(_, Parents)), Text) :- !,
    reached_from(Parents, From),
    format(string(Text), 'a goal built while the query runs (call/1 of a variable~w) is not sufficiently instantiated for SWI-Prolog\'s library(sandbox) to check it: write the goal itself', [From]).
kb_refusal_text(E, Text) :-
    message_to_codes(E, Codes),
    atom_codes(A, Codes),
    split_string(A, "\n", " \t", Parts0),
    exclude(==(""), Parts0, Parts),
    atomic_list_concat(Parts, ' ', Joined),
    format(string(Text), 'refused by SWI-Prolog\'s library(sandbox): ~w', [Joined]).

pi_text(M:G, Text) :- !,
    (   callable(G)
    ->  functor(G, N, A),
        (   M == system -> format(string(Text), '~q', [N/A])
        ;   format(string(Text), '~q', [M:N/A])
        )
    ;   format(string(Text), '~q', [M:G])
    ).
pi_text(G, Text) :-
    (   callable(G) -> functor(G, N, A), format(string(Text), '~q', [N/A])
    ;   format(string(Text), '~q', [G])
    ).

reached_from(Parents, From) :-
    (   is_list(Parents), last(Parents, Top), nonvar(Top)
    ->  strip_module(Top, _, Plain),
        (   callable(Plain)
        ->  functor(Plain, N, A),
            format(string(From), ', reached from ~q', [N/A])
        ;   From = ""
        )
    ;   From = ""
    ).

message_to_codes(E, Codes) :-
    catch(( '$messages':translate_message(E, Lines, []),
            with_output_to(codes(Codes), print_message_lines(current_output, '', Lines)) ),
          _, format(codes(Codes), '~q', [E])).
