:- module(parameters,
          [ parameter/1,                        % ?Parameter
            parameter/4                         % ?Parameter, ?Phase, ?NeedsRobot, ?Summary
          ]).
/** <module> The seven motion parameters, read from parameters.json

The one list of the parameters of a transporting action, in the order
the action needs them. parameters.json beside this file holds it for
Prolog, for Python (queries/params.py) and for the CLI: each entry has
the parameter's `name`, the `phase` of the action that needs it
(`search`, `fetch` or `deliver`), whether the question takes a `robot`
(the base locations) and a one-line `summary`. The file is read when
this module loads; the facts are static.
*/

:- use_module(library(lists)).
:- use_module(library(error)).
:- use_module(library(http/json)).

%!  parameter(?Parameter) is nondet.
%
%   Parameter is one of the seven, in their order.

%!  parameter(?Parameter, ?Phase, ?NeedsRobot, ?Summary) is nondet.
%
%   Phase is `search`, `fetch` or `deliver`; NeedsRobot is `true` for the
%   base locations (their predicates take the robot); Summary is a string.
%   Both are facts made from parameters.json when this file loads.
term_expansion(parameter_table, Clauses) :-
    prolog_load_context(directory, Dir),
    directory_file_path(Dir, 'parameters.json', File),
    setup_call_cleanup(open(File, read, In, [encoding(utf8)]),
                       json_read_dict(In, Rows),
                       close(In)),
    findall(parameter(Name, Phase, Robot, Summary),
            ( member(Row, Rows),
              atom_string(Name, Row.name),
              atom_string(Phase, Row.phase),
              Robot = Row.robot,
              Summary = Row.summary,
              must_be(oneof([search, fetch, deliver]), Phase),
              must_be(boolean, Robot),
              must_be(string, Summary) ),
            Clauses4),
    findall(parameter(Name), member(parameter(Name, _, _, _), Clauses4), Clauses1),
    append(Clauses1, Clauses4, Clauses).
parameter_table.
