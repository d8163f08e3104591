"""vlcloc: camera-based visible light positioning.

Ceiling LED lamps blink (PWM) faster than the eye sees; a rolling-shutter camera
sees each lamp as an ellipse crossed by stripes. The stripes identify the lamp,
the ellipse geometry plus the phone's angle sensor give the camera pose.

Everything is implemented in C++ (module ``vlcloc._core``); this package
re-exports it. Conventions (docs/conventions.md, docs/python.md):

* SI units and radians; degrees only in files.
* Vectors and matrices are numpy float64 arrays; quaternions are numpy
  ``[w, x, y, z]``.
* Poses are camera-to-map (``R`` = R_map_cam, ``t`` = optical centre).
* Images are numpy ``H x W`` or ``H x W x C`` (BGR/BGRA), uint8 or uint16;
  decoding reads them in place (no copy) whenever each row's pixels are packed.
* Per-frame outcomes are values with a :class:`Reason` and a ``why`` string;
  broken configuration raises (:class:`DatasetError`, ``ValueError``).
* Heavy calls (decode, render, localize, replay, refine) release the GIL.
"""

from . import _core
from ._core import *  # noqa: F401,F403
from ._core import DatasetError, Reason, __version__  # noqa: F401

__all__ = [name for name in dir(_core) if not name.startswith("_")] + ["__version__"]
