:- module(run_parse,
          [ prepared/4,                 % +Text, +Mode, -Planned, -Pub
            kb_forget_plans/0
          ]).
/** <module> The goal of a user query: parsed, proven safe, planned, remembered

A query text holds exactly one goal (with or without its full stop; a
second clause is a syntax error). prepared/4 parses it, proves it safe
when the query is sandboxed (query_sandbox.pl), plans it (plan.pl) and
keeps the result per text and mode, so that a question asked again skips
all three, until kb_forget_plans/0 (the engine calls it whenever it loads
other facts: plans follow the facts' statistics). run.pl runs the goal.
*/

:- use_module(library(lists)).
:- use_module(library(apply)).
:- use_module(plan, [kb_plan/2]).
:- use_module(query_sandbox, [kb_safe_goal/1]).

%!  prepared(+Text, +Mode, -Planned, -Pub) is det.
%
%   The goal in Text parsed, proven
%   safe (Mode `sandboxed`), planned, and its public variables (Name=Var).
%   Remembered per text and mode until kb_forget_plans/0 (the engine calls
%   it whenever it loads other facts: plans follow the facts' statistics);
%   a question asked again skips parsing, the sandbox and the planner.
:- dynamic prepared_query/5.            % Hash, Text, Mode, Planned, Pub
:- dynamic prepared_count/1.
prepared_count(0).

prepared(Text, Mode, Planned, Pub) :-
    term_hash(Text-Mode, H),
    (   prepared_query(H, Text, Mode, Planned0, Pub0)
    ->  Planned = Planned0, Pub = Pub0
    ;   parse_goal(Text, Goal, VN),
        ( Mode == sandboxed -> kb_safe_goal(Goal) ; true ),
        kb_plan(Goal, Planned),
        public_vars(VN, Pub),
        with_mutex(kb_prepared, remember(H, Text, Mode, Planned, Pub))
    ).

remember(H, Text, Mode, Planned, Pub) :-
    retract(prepared_count(N)),
    (   N >= 512
    ->  retractall(prepared_query(_, _, _, _, _)), N1 = 1
    ;   N1 is N + 1
    ),
    assertz(prepared_count(N1)),
    assertz(prepared_query(H, Text, Mode, Planned, Pub)).

%!  kb_forget_plans is det.
%
%   Forget the remembered plans (the facts changed).
kb_forget_plans :-
    with_mutex(kb_prepared,
               ( retractall(prepared_query(_, _, _, _, _)),
                 retractall(prepared_count(_)),
                 assertz(prepared_count(0)) )).

%   parse_goal(+Text, -Goal, -VarNames): Text holds exactly one goal, with
%   or without its closing full stop. Text after the first clause (`true.
%   halt.`) is a syntax error, not ignored.
parse_goal(Text, Goal, VN) :-
    split_string(Text, "", " \t\r\n", [T0]),
    (   read_one_goal(T0, Goal0, VN0)   % the text closes its clause itself
    ->  true
    ;   string_concat(T0, "\n.", T1),  % on a line of its own: after a % comment too
        read_one_goal(T1, Goal0, VN0)
    ->  true
    ;   syntax_error(end_of_file)
    ),
    Goal = Goal0, VN = VN0,
    (   var(Goal)
    ->  instantiation_error(Goal)
    ;   callable(Goal)
    ->  true
    ;   type_error(callable, Goal)
    ).

%   read_one_goal(+Text, -Goal, -VarNames): fails if Text ends before its
%   first clause does; throws a syntax error if anything but layout follows it.
read_one_goal(Text, Goal, VN) :-
    setup_call_cleanup(
        open_string(Text, S),
        ( catch(read_term(S, Goal, [variable_names(VN), syntax_errors(error)]),
                error(syntax_error(Why), Where), syntax_error_in(Why, Where, Text)),
          (   Goal == end_of_file
          ->  syntax_error(kb_no_goal)
          ;   true
          ),
          character_count(S, End),
          catch(read_term(S, Next, [syntax_errors(error)]), error(syntax_error(_), _), Next = more)
        ),
        close(S)),
    (   Next == end_of_file
    ->  true
    ;   sub_string(Text, End, _, 0, Rest0),
        split_string(Rest0, "", " \t\r\n", [Rest1]),
        string_length(Rest1, RL), PL is min(RL, 60),
        sub_string(Rest1, 0, PL, _, Rest),
        syntax_error(kb_one_goal(Rest))
    ).

%   syntax_error_in(+Why, +Where, +Text): fail at the end of the text (the
%   clause is not closed yet); otherwise rethrow with the position in Text,
%   as term_string/3 reports it.
syntax_error_in(end_of_file, _, _) :- !, fail.
syntax_error_in(Why, stream(_, _, _, CharNo), Text) :- !,
    throw(error(syntax_error(Why), string(Text, CharNo))).
syntax_error_in(Why, Where, _) :-
    throw(error(syntax_error(Why), Where)).

%   Variables whose name starts with "_" are not reported (as the toplevel).
public_vars(VN, Pub) :-
    include([Name=_]>>(\+ sub_atom(Name, 0, 1, _, '_')), VN, Pub).
