"""The frame O on the Earth, for the maps: `rtraj_cli.vehicle.geography`'s names.

The conversions live in the vehicle layer (the range's areas are placed in the frame by the
campaigns and `rtraj run`, below this layer); the maps' modules import them from here.
"""

from rtraj_cli.vehicle.geography import (  # noqa: F401 - re-exported
    SiteFrame,
    east_north_to_frame,
    ellipse_outline,
    frame_to_east_north,
    site_frame,
    to_frame,
    to_geodetic,
)
