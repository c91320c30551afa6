"""The values that follow from a validated case, derived rather than typed (docs/model.md section 6):
the influence radius from the weight and the collision distance from the spacing (`[numerics]`'s
`re` and `collision`), a channel's inflow depth from its discharge (`depth_in`), and each block's
slip-filter time from the water over it and the sound speed."""

from __future__ import annotations

from .case import Case
from .case_blocks import BlockSection
from .case_models import SLIP_FILTER


def water_depth(case: Case, block: BlockSection) -> float:
    """H, the depth of the water column where `block` stands at the start, m: the top of the
    initial water over the block's centroid (in a tank x, in a channel s along the bed) above the
    tank's bottom or the bed there; in a channel with no initial water there, the inflow's depth;
    0 where there is no water."""
    at = block.centroid[0]
    channel = case.geometry.channel
    floor = channel.bed_at(at) if channel is not None else case.geometry.tank.y[0]
    tops = []
    for w in case.geometry.water:
        if w.x[0] <= at <= w.x[1]:
            # A level surface in a channel is horizontal through (x[1], y[1]): over the bed, which
            # falls by the slope downstream, it stands lower upstream of x[1].
            level = channel is not None and w.level_surface
            tops.append(w.y[1] - (channel.slope * (w.x[1] - at) if level else 0.0))
    if tops:
        return max(0.0, max(tops) - floor)
    return channel.depth_in(case.gravity) if channel is not None else 0.0


def slip_filter_time(case: Case, block: BlockSection) -> float:
    """τ of `block`'s slip filter (docs/model.md eq. 7c), s: as the case sets it; else, with a model
    that filters, 2 H / c, the sound's round trip over the depth H of the water column where the
    block stands (:func:`water_depth`), the period of the column's acoustic ringing; at most 1 s;
    else 0 (the paper's)."""
    if block.slip_filter_time is not None:
        return block.slip_filter_time
    if not SLIP_FILTER[case.numerics.model]:
        return 0.0
    return min(1.0, 2.0 * water_depth(case, block) / case.fluid.sound_speed)
