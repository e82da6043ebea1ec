:- begin_tests(motions).
:- use_module(motions).

test(context_parts, [true(A-P == 'above-left'-'U3')]) :-
    motions:context_parts("Grasp the box with the left hand from above-left at position U3", A, P).

test(context_parts_other_text, [fail]) :-
    motions:context_parts("Set the table for breakfast", _, _).

test(no_demonstrations_in_an_empty_memory, [fail]) :-
    grasp_demonstration(_, _, _, _).

:- end_tests(motions).
