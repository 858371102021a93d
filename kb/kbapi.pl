/*  The bridge between kb/store.py and the Prolog engine: creating a world
    module, applying journaled operations all-or-nothing, loading and writing
    snapshots, running a user-typed goal, and the text of an error.
*/
:- module(kbapi,
          [ kb_new_world/1,
            kb_apply/4,
            kb_undo/2,
            kb_load_snapshot/2,
            kb_load_snapshot_text/3,
            kb_write_snapshot/2,
            kb_write_snapshot/3,
            kb_replay/4,
            kb_solve/4,
            kb_solve/6,
            kb_set_writable/2,
            kb_take_changes/2,
            kb_interrupt/2,
            kb_message/2,
            kb_read_term/2,
            kb_assertable/2,
            kb_completions/3
          ]).
:- use_module(library(lists), [member/2, reverse/2]).
:- use_module(library(apply), [exclude/3, maplist/2]).
:- use_module(library(aggregate), [aggregate_all/3]).
:- use_module(library(error), [must_be/2]).
:- use_module(library(option), [option/2, option/3]).
:- use_module(world, [declare_schema/1]).
:- use_module(sandbox, [kb_check_goal/2]).      % kb/sandbox.pl

:- dynamic writable_world/1, pending_change/2, redirected/1.

%! kb_new_world(+Module) is det.
%
%  Make Module a fresh world: no clauses, the schema declared dynamic, the
%  rules of module world visible.
kb_new_world(M) :-
    (   current_module(M)
    ->  forall(( predicate_property(M:H, dynamic),
                 \+ predicate_property(M:H, imported_from(_)) ),
               retractall(M:H))
    ;   true
    ),
    set_module(M:class(user)),
    add_import_module(M, world, start),
    declare_schema(M),
    retractall(pending_change(M, _)),
    retractall(writable_world(M)),
    redirect_changes(M).

%  A world's own assert/1, asserta/1, assertz/1, retract/1 and retractall/1:
%  a typed goal (sandboxed or not) that changes the world goes through
%  kb_world_change/2, so every change reaches the journal or is refused;
%  none stays in memory only.  Any way of calling them from the world
%  (maplist(assertz, L), call/N, findall/3, ...) finds these.
redirect_changes(M) :-
    redirected(M), !.
redirect_changes(M) :-
    forall(change_goal(G, Op),
           ( functor(G, N, A),
             redefine_system_predicate(M:G),
             assertz(M:(G :- kbapi:kb_world_change(M, Op))),
             compile_predicates([M:N/A])
           )),
    assertz(redirected(M)).

change_goal(assert(F), a(F)).
change_goal(assertz(F), a(F)).
change_goal(asserta(F), asserta(F)).
change_goal(retract(F), r(F)).
change_goal(retractall(F), ra(F)).

%! kb_set_writable(+Module, +Writable) is det.
%
%  Whether typed goals may change world Module (true when store.py holds
%  its journal open for writing).
kb_set_writable(M, true) :- !,
    retractall(writable_world(M)),
    assertz(writable_world(M)).
kb_set_writable(M, false) :-
    retractall(writable_world(M)).

%! kb_world_change(+Module, +Op) is nondet.
%
%  A typed goal's change of Module, checked as `semmap assert` checks a
%  fact, applied, and kept for kb_take_changes/2 (store.py journals it
%  before the goal's answer is shown).  Refused (kb_refused(Text)) in a
%  world open read-only.  r(F) is nondeterministic, as retract/1.
kb_world_change(M, Op) :-
    (   writable_world(M)
    ->  true
    ;   change_verb(Op, Verb),
        format(string(Text), '~w changes the world, which is open read-only here: use `semmap ~w FACT` (journaled), or the REPL of a world no one else holds', [Verb, Verb]),
        throw(kb_refused(Text))
    ),
    catch(world_change(Op, M), error(E, C), refuse_change(error(E, C))).

%  A change checked and refused: said as `semmap assert` says it.
refuse_change(Error) :-
    kb_message(Error, Message),
    format(string(Text), '~w (typed goals change the world as `semmap assert` does)', [Message]),
    throw(kb_refused(Text)).

change_verb(a(_), assert).
change_verb(asserta(_), assert).
change_verb(r(_), retract).
change_verb(ra(_), retract).

world_change(asserta(_), _) :- !,
    throw(kb_refused("asserta/1 is not journaled (the journal appends): use assertz/1 or `semmap assert FACT`")).
world_change(a(Fact), M) :- !,
    check_fact(Fact),
    functor(Fact, N, A),
    functor(Head, N, A),
    (   kb_assertable(Head, Why)
    ->  format(string(Text), 'cannot assert ~q: ~w', [N/A, Why]),
        throw(kb_refused(Text))
    ;   true
    ),
    apply_op(a(Fact), M, Done),
    record_changes(M, Done).
world_change(r(Pattern), M) :- !,
    check_callable(Pattern),
    retract(M:Pattern),
    class_fact_retract(Pattern, M),
    record_changes(M, [r(Pattern)]).
world_change(ra(Pattern), M) :-
    apply_op(ra(Pattern), M, Done),
    record_changes(M, Done).

%  library(sandbox) may let a typed goal reach it: it checks each change as
%  `semmap assert` does, and each one is journaled.
:- multifile sandbox:safe_primitive/1.
sandbox:safe_primitive(kbapi:kb_world_change(_, _)).

record_changes(M, Done) :-
    forall(member(D, Done), assertz(pending_change(M, D))).

%! kb_take_changes(+Module, -Text) is det.
%
%  The changes typed goals made to Module since the last call, as the text
%  of a list of operations for the journal ("[]" for none); forgotten here.
kb_take_changes(M, Text) :-
    findall(D, retract(pending_change(M, D)), Done),
    format(string(Text), '~k', [Done]).

%! kb_apply(+Module, +OpsText, -Applied, -Count) is det.
%
%  Parse OpsText (a list of a(Fact), r(Fact), ra(Pattern)) and apply every
%  operation to Module, all or nothing: on any error the operations done so
%  far are undone and the error is re-thrown.  Applied is the canonical text
%  of the operations as done (patterns replaced by the clauses retracted),
%  which is what the journal records; Count is how many were done.
kb_apply(M, OpsText, Applied, Count) :-
    term_string(Ops, OpsText),
    must_be(list, Ops),
    catch(apply_ops(Ops, M, [], Done),
          E,
          true),
    (   var(E)
    ->  length(Done, Count),
        (   memberchk(r(_), Ops)
        ->  reverse(Done, DoneInOrder),
            format(string(Applied), '~k', [DoneInOrder])
        ;   memberchk(ra(_), Ops)
        ->  reverse(Done, DoneInOrder),
            format(string(Applied), '~k', [DoneInOrder])
        ;   Applied = OpsText   % asserts only: the text is already canonical
        )
    ;   E = undo(Undo, Error),
        undo_ops(Undo, M),
        throw(Error)
    ).

%! kb_replay(+Module, +OpsText, -Applied, -Count) is det.
%
%  As kb_apply/4, for a journal record: each operation is first checked as
%  `semmap assert` checks a fact (no rule, no directive, no derived or
%  built-in predicate), so a record with a valid checksum but such a fact is
%  refused rather than applied.
kb_replay(M, OpsText, Applied, Count) :-
    term_string(Ops, OpsText),
    must_be(list, Ops),
    maplist(check_op, Ops),
    kb_apply(M, OpsText, Applied, Count).

check_op(a(Fact)) :- !,
    check_fact(Fact),
    check_kind(Fact).
check_op(r(Pattern)) :- !,
    check_callable(Pattern),
    check_kind(Pattern).
check_op(ra(Pattern)) :- !,
    check_callable(Pattern),
    check_kind(Pattern).
check_op(Op) :-
    throw(error(domain_error(kb_operation, Op), _)).

check_kind(Term) :-
    functor(Term, N, A),
    functor(Head, N, A),
    (   kb_assertable(Head, Why)
    ->  (   predicate_property(world:Head, exported) -> Kind = derived_predicate
        ;   predicate_property(system:Head, defined) -> Kind = built_in_procedure
        ;   Kind = directive
        ),
        throw(error(permission_error(modify, Kind, N/A), context(_, Why)))
    ;   true
    ).

apply_ops([], _, Done, Done).
apply_ops([Op|Ops], M, Done0, Done) :-
    catch(apply_op(Op, M, Done1), Error, throw(undo(Done0, Error))),
    append_done(Done1, Done0, Done2),
    apply_ops(Ops, M, Done2, Done).

append_done([], Done, Done).
append_done([D|Ds], Done0, Done) :-
    append_done(Ds, [D|Done0], Done).

apply_op(a(Fact), M, [a(Fact)]) :- !,
    check_fact(Fact),
    assertz(M:Fact),      % which predicates may be asserted is checked (and cached) by store.py
    class_fact_assert(Fact, M).
apply_op(r(Pattern), M, Done) :- !,
    check_callable(Pattern),
    (   retract(M:Pattern)
    ->  class_fact_retract(Pattern, M),
        Done = [r(Pattern)]
    ;   Done = []
    ).
apply_op(ra(Pattern), M, Done) :- !,
    check_callable(Pattern),
    findall(r(Pattern), (retract(M:Pattern), class_fact_retract(Pattern, M)), Done).
apply_op(Op, _, _) :-
    throw(error(domain_error(kb_operation, Op), _)).

%! kb_undo(+Module, +AppliedText) is det.
%
%  Undo operations applied by kb_apply/4 (AppliedText is its Applied), last
%  first.
kb_undo(M, AppliedText) :-
    term_string(Done, AppliedText),
    reverse(Done, Undo),
    undo_ops(Undo, M).

undo_ops([], _).
undo_ops([a(Fact)|Ops], M) :-
    ignore(retract(M:Fact)),
    class_fact_retract(Fact, M),
    undo_ops(Ops, M).
undo_ops([r(Fact)|Ops], M) :-
    assertz(M:Fact),
    class_fact_assert(Fact, M),
    undo_ops(Ops, M).

%  The paper's unary class facts: instance_of(door1, 'Door') also holds
%  'Door'(door1), kept in step with instance_of/2 (the journal records only
%  instance_of/2; the snapshot holds both, so plain swipl sees them too).
%  Only for class names that start with an upper-case letter, which no
%  schema predicate or built-in does.
class_fact(instance_of(Name, Class), Unary) :-
    atom(Class),
    sub_atom(Class, 0, 1, _, First),
    char_type(First, upper),
    Unary =.. [Class, Name].

class_fact_assert(Fact, M) :-
    (   class_fact(Fact, Unary)
    ->  assertz(M:Unary)
    ;   true
    ).

class_fact_retract(Fact, M) :-
    (   class_fact(Fact, Unary)
    ->  ignore(retract(M:Unary))
    ;   true
    ).

check_callable(T) :-
    must_be(callable, T),
    (   predicate_property(world:T, exported)
    ->  functor(T, N, A),
        throw(error(permission_error(modify, derived_predicate, N/A), _))
    ;   true
    ).

check_fact(Fact) :-
    must_be(callable, Fact),
    (   ground(Fact) -> true
    ;   throw(error(instantiation_error, fact(Fact)))
    ),
    (   Fact = (_ :- _)
    ->  throw(error(permission_error(assert, rule, Fact), _))
    ;   true
    ).

%! kb_load_snapshot(+Module, +File) is det.
%
%  Add the clauses of File (a snapshot written by kb_write_snapshot/2, or
%  any file of facts with dynamic/1 and encoding/1 directives) to Module.
%  A rule, a non-ground fact, or a fact or dynamic/1 declaration of a derived
%  predicate is refused: none can come from kb_write_snapshot/2, and each
%  would change what the schema's rules answer (a rule would run its body).
kb_load_snapshot(M, File) :-
    setup_call_cleanup(
        open(File, read, In, [encoding(utf8)]),
        load_terms(In, M, 0, _),
        close(In)).

%! kb_load_snapshot_text(+Module, +Text, -Count) is det.
%
%  As kb_load_snapshot/2, from the snapshot's text (read by store.py under
%  its lock, checked against its trailer); Count is how many facts it held.
kb_load_snapshot_text(M, Text, Count) :-
    setup_call_cleanup(
        open_string(Text, In),
        load_terms(In, M, 0, Count),
        close(In)).

load_terms(In, M, Count0, Count) :-
    read_term(In, T, [syntax_errors(error)]),
    (   T == end_of_file
    ->  Count = Count0
    ;   load_term(T, M, Count0, Count1),
        load_terms(In, M, Count1, Count)
    ).

%  Each term is checked as `semmap assert` checks a fact: a snapshot holds
%  facts and dynamic/1 and encoding/1 directives only.
load_term((:- Directive), M, Count, Count) :- !,
    load_directive(Directive, M).
load_term(Fact, M, Count0, Count) :-
    check_fact(Fact),
    check_kind(Fact),
    assertz(M:Fact),
    Count is Count0 + 1.

load_directive(encoding(_), _) :- !.
load_directive(dynamic(Spec), M) :- !,
    forall(spec_pi(Spec, PI), check_declared(PI)),
    dynamic(M:Spec).
load_directive(D, _) :-
    throw(error(permission_error(execute, directive, D), _)).

check_declared(PI) :-
    (   PI = N/A, atom(N), integer(A), A >= 0
    ->  functor(Head, N, A),
        check_kind(Head)
    ;   throw(error(type_error(predicate_indicator, PI), _))
    ).

spec_pi(Spec, _) :-
    var(Spec), !,
    throw(error(instantiation_error, _)).
spec_pi((A, B), PI) :- !,
    (   spec_pi(A, PI) ;   spec_pi(B, PI) ).
spec_pi(List, PI) :-
    is_list(List), !,
    member(S, List),
    spec_pi(S, PI).
spec_pi(PI, PI).

%! kb_write_snapshot(+Module, +File) is det.
%
%  Write every dynamic clause of Module to File, readable by plain swipl
%  after kb/world.pl and by kb_load_snapshot/2.
kb_write_snapshot(M, File) :-
    kb_write_snapshot(M, File, _).

%! kb_write_snapshot(+Module, +File, -Count) is det.
%
%  As kb_write_snapshot/2; Count is how many facts were written (store.py
%  puts it in the trailer, see kb/snapshot.py).
kb_write_snapshot(M, File, Count) :-
    setup_call_cleanup(
        open(File, write, Out, [encoding(utf8)]),
        write_snapshot(Out, M, Count),
        close(Out)).

write_snapshot(Out, M, Count) :-
    format(Out, ':- encoding(utf8).~n', []),
    format(Out, '%  semmap world snapshot, format 2 (ends with a semmap-end line: do not cut it)~n', []),
    format(Out, '%  semmap world snapshot; load with: swipl kb/world.pl world.pl (semmap save first)~n~n', []),
    findall(N/A, world_predicate(M, N, A), PIs0),
    sort(PIs0, PIs),
    forall(member(PI, PIs), format(Out, ':- dynamic ~q.~n', [PI])),
    nl(Out),
    forall(member(N/A, PIs),
           ( functor(H, N, A),
             forall(clause(M:H, true),
                    write_term(Out, H, [ quoted(true), ignore_ops(false),
                                         spacing(next_argument), fullstop(true),
                                         nl(true), quote_non_ascii(true) ]))
           )),
    aggregate_all(count, (member(N/A, PIs), functor(H, N, A), clause(M:H, true)), Count).

world_predicate(_, N, A) :-
    world:schema_predicate(N, A, _).
world_predicate(M, N, A) :-
    predicate_property(M:H, dynamic),
    \+ predicate_property(M:H, imported_from(_)),
    functor(H, N, A).

%! kb_solve(+Module, +GoalText, -Bindings, -Texts) is nondet.
%
%  Run the goal of GoalText (a user-typed query) in Module, unsandboxed.
%  Bindings is a list Name=Value of its named variables, Texts the same
%  values written as the toplevel writes them.
kb_solve(M, GoalText, Bindings, Texts) :-
    kb_solve(M, GoalText, [], Bindings, Texts, _).

%! kb_solve(+Module, +GoalText, +Options, -Bindings, -Texts, -Changes) is nondet.
%
%  As kb_solve/4; Changes is the text of the world changes the goal made
%  until this answer (kb_take_changes/2), for store.py to journal before
%  the answer is shown.  Options: safe(true) checks the goal with library(sandbox)
%  first (kb_check_goal/2); token(T) lets kb_interrupt/2 stop this goal;
%  max_chars(N) refuses (kb_answer_too_large(N)) an answer whose text would
%  be longer than N characters, before it is built.  Variables whose name
%  starts with `_` are left out of Bindings and Texts.
kb_solve(M, GoalText, Options, Bindings, Texts, Changes) :-
    read_one_term(GoalText, Goal, [variable_names(Names)]),
    option(token(Token), Options, none),
    b_setval(kb_running, Token),
    (   option(safe(true), Options)
    ->  kb_check_goal(M, Goal)
    ;   refuse_halt(Goal)
    ),
    exclude(hidden_name, Names, Bindings),
    M:Goal,
    (   acyclic_term(Bindings)
    ->  true
    ;   throw(error(representation_error(acyclic_term),
                    context(_, 'an answer is a cyclic term, such as X = f(X), which cannot be shown: ask for a part of it')))
    ),
    option(max_chars(Max), Options, inf),
    toplevel_bindings(Names, Shown),
    answer_texts(Shown, Max, Texts),
    (   pending_change(M, _)
    ->  kb_take_changes(M, Changes)
    ;   Changes = "[]"
    ).

hidden_name(Name=_) :-
    sub_atom(Name, 0, 1, _, '_').

%  toplevel_bindings(+Names, -Shown): the bindings the toplevel shows, on a
%  copy: a variable still free is named by the last query variable bound to it
%  (X = Y shows as such, a lone free variable not at all; `_Z` names its
%  variable but is never shown), free variables that are no query variable's
%  show as `_` (once) or `_A`, `_B`, ... (shared).
toplevel_bindings(Names, Shown) :-
    copy_term(Names, Copy),
    reverse(Copy, Reversed),
    name_free(Reversed, Named),
    exclude(hidden_name, Copy, Visible),
    exclude(names_itself(Named), Visible, Shown),
    term_singletons(Shown, Singletons),
    maplist(=('$VAR'('_')), Singletons),
    term_variables(Shown, Shared),
    name_shared(Shared, 0).

name_free([], []).
name_free([Name=Value|Bindings], [Name|Named]) :-
    var(Value), !,
    Value = '$VAR'(Name),
    name_free(Bindings, Named).
name_free([_|Bindings], Named) :-
    name_free(Bindings, Named).

names_itself(Named, Name=Value) :-
    Value == '$VAR'(Name),
    memberchk(Name, Named).

name_shared([], _).
name_shared(['$VAR'(Name)|Vars], I) :-
    Letter is 0'A + I mod 26,
    (   I < 26
    ->  format(atom(Name), '_~c', [Letter])
    ;   N is I // 26,
        format(atom(Name), '_~c~d', [Letter, N])
    ),
    I1 is I + 1,
    name_shared(Vars, I1).

answer_texts([], _, []).
answer_texts([Name=Value|Bindings], Left, [Name=Text|Texts]) :-
    Options = [quoted(true), portray(true), numbervars(true), spacing(next_argument)],
    (   Left == inf
    ->  true
    ;   Limit is max(0, Left),
        write_length(Value, _, [max_length(Limit)|Options])
    ->  true
    ;   throw(kb_answer_too_large(Left))
    ),
    format(string(Text), '~W', [Value, Options]),
    (   Left == inf
    ->  Left1 = inf
    ;   string_length(Text, Length),
        Left1 is Left - Length
    ),
    answer_texts(Bindings, Left1, Texts).

%! kb_interrupt(+Token, +Reason) is det.
%
%  Run by thread_signal/2 in the thread of a goal (store.py's watchdog, on a
%  time limit or Ctrl-C): throw Reason if the goal started with token(Token)
%  is still running there, else nothing (the signal came too late).
kb_interrupt(Token, Reason) :-
    (   nb_current(kb_running, Running),
        Running == Token
    ->  throw(Reason)
    ;   true
    ).

%  halt/0,1 would end the process that holds the world instead of answering;
%  the goal positions of the control constructs are looked into too.
refuse_halt(G) :-
    var(G), !.
refuse_halt(G) :-
    (   G = halt ; G = halt(_) ), !,
    functor(G, _, A),
    throw(error(permission_error(call, procedure, halt/A),
                context(_, 'halt would end semmap rather than answer: leave it out (halt. on a line of its own leaves the REPL)'))).
refuse_halt(G) :-
    subgoals(G, Gs), !,
    maplist(refuse_halt, Gs).
refuse_halt(_).

subgoals((A, B), [A, B]).
subgoals((A ; B), [A, B]).
subgoals((A -> B), [A, B]).
subgoals((A *-> B), [A, B]).
subgoals(\+ A, [A]).
subgoals(call(A), [A]).
subgoals(once(A), [A]).
subgoals(ignore(A), [A]).
subgoals(forall(A, B), [A, B]).
subgoals(findall(_, A, _), [A]).
subgoals(catch(A, _, B), [A, B]).
subgoals(_^A, [A]).

%! read_one_term(+Text, -Term, +Options) is det.
%
%  Term is the one term of Text (a final full stop optional), read with
%  term_string/3 and Options.  term_string/3 alone reads the first term and
%  ignores the rest, so "area(x). area(y)" would read as area(x) and
%  "area(X). halt" as area(X): anything but layout or a comment after the
%  term is a syntax error here.
read_one_term(Text, Term, Options) :-
    term_string(Term, Text, [subterm_positions(Pos)|Options]),
    (   Term == end_of_file                       % empty text: no position
    ->  true
    ;   arg(2, Pos, To),
        sub_string(Text, To, _, 0, After0),
        split_string(After0, "", " \t\r\n", [After1]),
        (   sub_string(After1, 0, 1, _, ".")
        ->  sub_string(After1, 1, _, 0, After)
        ;   After = After1
        ),
        (   catch(term_string(Rest, After), _, fail),
            Rest == end_of_file
        ->  true
        ;   throw(error(syntax_error('one term only: remove what follows it'), string(Text, To)))
        )
    ).

%! kb_message(+Error, -Text) is det.
%
%  The text Prolog prints for Error, on one line.
kb_message(kb_refused(Text), Text) :- !.
kb_message(kb_answer_too_large(N), Text) :- !,
    format(string(Text), 'an answer is longer than the ~D characters allowed: ask for a part of it', [N]).
kb_message(kb_time_limit(S), Text) :- !,
    format(string(Text), 'the goal ran longer than its time limit of ~w s', [S]).
kb_message(kb_interrupted, "interrupted") :- !.
kb_message(E, Text) :-
    catch(message_to_codes(E, Codes), _, fail), !,
    atom_codes(A, Codes),
    split_string(A, "\n", " \t", Parts0),
    exclude(==(""), Parts0, Parts),
    atomic_list_concat(Parts, ' ', Text).
kb_message(E, Text) :-
    format(string(Text), '~q', [E]).

message_to_codes(E, Codes) :-
    '$messages':translate_message(E, Lines, []),
    with_output_to(codes(Codes),
                   print_message_lines(current_output, '', Lines)).

%! kb_read_term(+Text, -Term) is det.
%
%  Parse Text as one term, its variables bound to '$VAR'(Name) so that the
%  Python side sees their names (anonymous ones as '$VAR'('_')).
kb_read_term(Text, Term) :-
    read_one_term(Text, Term, [variable_names(Names)]),
    maplist(bind_var_name, Names),
    term_variables(Term, Rest),
    maplist(=('$VAR'('_')), Rest).

bind_var_name(Name='$VAR'(Name)).

%! kb_completions(+Module, +Prefix, -Words) is det.
%
%  Predicate names and atoms of Module's facts that start with Prefix.
kb_completions(M, Prefix, Words) :-
    findall(W,
            ( (   current_predicate(M:W/_)
              ;   current_predicate(world:W/_), predicate_property(world:H, exported), functor(H, W, _)
              ;   world:schema_predicate(W, _, _)
              ;   world_atom(M, W)
              ),
              atom(W),
              sub_atom(W, 0, _, _, Prefix)
            ),
            Ws),
    sort(Ws, Words).

world_atom(M, A) :-
    world:schema_predicate(N, Ar, _),
    Ar > 0,
    functor(H, N, Ar),
    M:H,
    sub_term(A, H),
    atom(A).

%! kb_assertable(+Head, -Why) is semidet.
%
%  Facts with Head's name and arity may NOT be asserted, for reason Why.
kb_assertable(Head, Why) :-
    catch(check_fact_kind(Head), error(E, _), (message_text(E, Why))).

check_fact_kind(Head) :-
    (   predicate_property(world:Head, exported)
    ->  throw(error(derived, _))
    ;   predicate_property(system:Head, defined)
    ->  throw(error(builtin, _))
    ;   ( Head = (_ :- _) ; Head = (_ --> _) )
    ->  throw(error(rule, _))
    ;   ( Head = (:- _) ; Head = (?- _) )
    ->  throw(error(directive, _))
    ;   Head == end_of_file
    ->  throw(error(end_of_file, _))
    ;   fail
    ).

message_text(derived, 'it is a rule of the schema (kb/world.pl), derived from the facts').
message_text(builtin, 'it is a Prolog built-in').
message_text(rule, 'only facts may be asserted, not rules').
message_text(directive, 'it is a directive, not a fact: the snapshot would run it when loaded').
message_text(end_of_file, 'a fact end_of_file would end the snapshot there when it is loaded').
