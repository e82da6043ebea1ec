/** <test> Tests of ranking.pl */

:- begin_tests(ranking).
:- use_module(ranking).

test(rank_names_by_frequency, true(Cs == [candidate(top, 0.75, demonstrations(4)),
                                          candidate(front, 0.25, demonstrations(4))])) :-
    rank_names([top, front, top, top], Cs).
test(rank_names_empty, true(Cs == [])) :-
    rank_names([], Cs).
%   Cells of 0.1 m: a in (0,0) and b in (1,0) are neighbours, c in
%   (10,10) is alone: a and b count 2 of 3, c 1 of 3; ties keep the order.
test(rank_poses_by_density, true(Cs == [candidate([0.01, 0.01], S2, a), candidate([0.12, 0.01], S2, b),
                                        candidate([1.05, 1.05], S1, c)])) :-
    S2 is 2/3, S1 is 1/3,
    rank_poses([[0.01, 0.01]-a, [1.05, 1.05]-c, [0.12, 0.01]-b], Cs).
test(rank_poses_empty, true(Cs == [])) :-
    rank_poses([], Cs).
%   Blocked bases go last with half their score.
test(rank_checked_bases, true(Cs == [candidate([2.0, 2.0], 1, b), candidate([1.0, 1.0], 0.5, a)])) :-
    rank_checked_bases([([1.0, 1.0]-a)-false, ([2.0, 2.0]-b)-true], Cs).
test(first_n_prefix, true(Ys == [a, b])) :-
    first_n(2, [a, b, c], Ys).
test(first_n_short, true(Ys == [a])) :-
    first_n(5, [a], Ys).

:- end_tests(ranking).
