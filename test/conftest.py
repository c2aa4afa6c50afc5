"""The house settings of every test: hypothesis without a per-example deadline.

A property's examples run as fast as the machine lets them; hypothesis's default 200 ms
deadline would make a loaded machine turn a slow example into a failure.
"""

from __future__ import annotations

from hypothesis import settings

settings.register_profile("wolfhunt", deadline=None)
settings.load_profile("wolfhunt")
