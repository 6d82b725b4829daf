"""Errors of the grasp layer; each carries a one-line message fit for a user.

All derive from :class:`kg.errors.TogError`, so the CLI turns them into one ``Error: ...`` line.
"""
from __future__ import annotations

from kg.errors import TogError


class GraspError(TogError):
    """Base class of everything the grasp layer raises on bad input."""


class CloudError(GraspError, ValueError):
    """A point cloud that cannot be used: wrong shape, empty, NaNs, too few points, all planar."""


class CloudFileError(GraspError, OSError):
    """A cloud or grasp file that is missing, unreadable or of an unknown format."""


class NoGraspsError(GraspError):
    """The sampler found no collision-free antipodal grasp on the cloud."""


class RenderError(GraspError):
    """A picture could not be produced with the requested backend."""


class UnknownObjectError(GraspError, KeyError):
    """An unknown synthetic object kind."""

    def __str__(self) -> str:  # KeyError would add quotes
        return self.args[0]
