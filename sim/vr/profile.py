"""What varies between demonstrations: the ranges the simulated person's choices are drawn from.

:class:`DemonstratorProfile` holds every random range of :mod:`sim.vr.demonstrator` in
one place, with where it comes from. Ranges are ``(low, high)`` for
``numpy.random.Generator.uniform`` (``late_ticks``: ``integers``, high excluded); angle
spreads are half-widths in degrees (drawn as ``uniform(-1, 1)`` times the spread).
Lengths are metres, durations seconds. The demonstrator draws them in a fixed order, so a
seed and a profile give the same episode; :data:`PROFILE` is the one the batches use.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["DemonstratorProfile", "PROFILE", "Range"]

#: A ``(low, high)`` range.
Range = tuple[float, float]


@dataclass(frozen=True)
class DemonstratorProfile:
    """The ranges of one simulated population of people setting a breakfast table."""

    # -- the person ----------------------------------------------------------------------
    #: Eye (head camera) height, m: standing adults' eye heights.
    eye_height: Range = (1.55, 1.80)
    #: Walking speed, m/s: a relaxed indoor pace around 1 m/s.
    walk_speed: Range = (1.05, 1.3)
    #: Share of episodes with the legacy logger's late grasp events (≈30 % of the real logs).
    late_logger_rate: float = 0.3
    #: Share of trips made with the other hand than the dominant one (≈10 %).
    other_hand_rate: float = 0.1
    #: Phases (rad) and relative frequencies of the free hands' slow tremor.
    tremor_phase: Range = (0.0, 2 * math.pi)
    tremor_frequency: Range = (0.7, 1.4)
    #: Phases (rad) of the head's slow sway along x, y, z.
    head_sway_phase: Range = (0.0, 2 * math.pi)
    #: Gaps between the logger's ticks are jittered by this much, s (a 60 Hz game loop).
    clock_jitter: Range = (-0.0015, 0.0015)
    #: Ticks after the object left the counter at which a late logger opens the grasp (1-5).
    late_ticks: tuple[int, int] = (1, 6)

    # -- the items on the sink counter ---------------------------------------------------
    #: Objects stand with +x away from the person, turned by up to this much, degrees.
    item_yaw_spread: float = 25.0

    # -- the table setting, in the seated person's frame ----------------------------------
    #: Bowl centre in from the seat-side edge, and sideways, m.
    bowl_in: Range = (0.20, 0.25)
    bowl_sideways: Range = (-0.05, 0.05)
    #: Cup beyond the bowl and to the person's (dominant) side of it, m.
    cup_beyond: Range = (0.17, 0.22)
    cup_aside: Range = (0.15, 0.20)
    #: Spoon beside the bowl on the dominant side, and along the view, m.
    spoon_aside: Range = (0.13, 0.17)
    spoon_along: Range = (-0.02, 0.02)
    #: Bowl and cup are put down turned by up to this much, the spoon (aligned with care) by less, degrees.
    placed_yaw_spread: float = 25.0
    spoon_yaw_spread: float = 5.0

    # -- the start -----------------------------------------------------------------------
    #: Where the person appears: this far in front of the sink counter, m ...
    start_distance: Range = (0.6, 0.85)
    #: ... this far along it (times its half width, at most 1 m), m ...
    start_along: Range = (-0.3, 0.3)
    #: ... turned from facing it by this much, rad; then they look at the bowl this long, s.
    start_yaw: Range = (-0.5, 0.5)
    start_pause: Range = (0.2, 0.5)

    # -- fetching an item ------------------------------------------------------------------
    #: Standing this far in front of the counter (and of the seat side when delivering), m:
    #: an arm's reach.
    stand_distance: Range = (0.30, 0.55)
    #: The object this far toward the grasping hand from where they stand, m, plus jitter along the counter.
    stand_toward_hand: Range = (0.0, 0.15)
    stand_jitter: Range = (-0.05, 0.05)
    #: Facing the counter (or the table) within this much, degrees.
    stand_yaw_spread: float = 5.0
    #: A short pause after walking, s.
    pause_before_reach: Range = (0.05, 0.2)
    #: Reaching to 9 cm before the grasp pose, then the last approach, s.
    reach: Range = (0.4, 0.6)
    approach: Range = (0.2, 0.35)
    #: Closing the hand, s.
    close: Range = (0.08, 0.2)
    #: Lifting the object this high, m, in this time, s.
    lift_height: Range = (0.10, 0.15)
    lift: Range = (0.3, 0.45)

    # -- the wrist at grasp, in the object frame -------------------------------------------
    #: Top grasps: the wrist above the centre within this much, m, at this height, m
    #: (cutlery: anywhere along its length within ``top_grasp_cutlery``).
    top_grasp_xy: Range = (-0.02, 0.02)
    top_grasp_height: Range = (0.085, 0.12)
    top_grasp_cutlery: Range = (-0.04, 0.04)
    #: Side grasps: the wrist this far out from the face, m, off its middle and above it by ...
    side_grasp_distance: Range = (0.05, 0.08)
    side_grasp_across: Range = (-0.02, 0.02)
    side_grasp_height: Range = (0.0, 0.03)
    #: ... and on the cup's handle within this much of its middle, m.
    handle_along: Range = (-0.01, 0.01)

    # -- delivering it ----------------------------------------------------------------------
    #: The target this far toward the carrying hand from where they stand at the seat side, m.
    seat_toward_hand: Range = (0.0, 0.12)
    #: A short pause after walking, s.
    pause_before_place: Range = (0.05, 0.15)
    #: Hovering this high above the put-down pose, m, reached in this time, s; then descending, s.
    hover_height: Range = (0.07, 0.1)
    hover: Range = (0.35, 0.5)
    descend: Range = (0.25, 0.4)
    #: Opening the hand, s; pulling it back, s.
    release: Range = (0.08, 0.18)
    retreat: Range = (0.2, 0.3)
    #: Looking at the finished setting before the log ends, s.
    final_pause: Range = (1.2, 1.5)


#: The profile of every batch.
PROFILE = DemonstratorProfile()
