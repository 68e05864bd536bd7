"""A parts library: ISO metric threads, hexagon bolts and nuts, and helical springs.

Threads and springs are screw motions: one section carried by frames that turn and advance
together, which dual quaternions express directly.
"""

from dqcad.parts.iso import ThreadSpec, thread_spec
from dqcad.parts.springs import spring
from dqcad.parts.threads import bolt, nut, thread, thread_section

__all__ = ["ThreadSpec", "bolt", "nut", "spring", "thread", "thread_section", "thread_spec"]
