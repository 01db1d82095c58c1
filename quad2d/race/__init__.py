"""Racing through gates in the vertical plane (imported on use; the baseline needs SciPy).

Modules, one job each:

* :mod:`~quad2d.race.tracks` - a track as data (:class:`Gate`, :class:`Track`,
  :func:`make_track`, :func:`load_track`, the built-in tracks);
* :mod:`~quad2d.race.course` - the capstones' course of four vertical-plane gates and
  the times a flight passes them (:func:`gate_course`, :func:`plane_gate_times`);
* :mod:`~quad2d.race.gates` - gate geometry over a batch of vehicles: passing a
  gate, touching a post, crashing (:func:`race_step`, :func:`follow`);
* :mod:`~quad2d.race.path` - a flat-output path through the gates, continuous
  up to snap (:class:`GatePath`), a reference for the flatness tracker;
* :mod:`~quad2d.race.optimal` - the model-based baseline: the fastest lap among
  smooth upright flat-output paths under the rotor limits (:func:`time_optimal`, SciPy);
* :mod:`~quad2d.race.transcription` - the time-optimal lap of the full planar
  model by direct transcription, inverted flight allowed
  (:func:`time_optimal_transcribed`, CasADi and IPOPT);
* :mod:`~quad2d.race.pipeline` - that lap flown closed loop by the flatness
  tracker, and the time-scaling margin it needs (:func:`fly_tracked`,
  :func:`required_margin`);
* :mod:`~quad2d.race.mpcc` - model predictive contouring control: a racer that
  maximises its progress along a path through the gates on the full model
  (:class:`ContouringPath`, :class:`ContouringMPC`, CasADi and IPOPT).

Examples
--------
>>> from quad2d.race import builtin_track
>>> track = builtin_track("loop")
>>> [g.center for g in track.gates]
[(0.0, 1.2), (3.0, 3.0), (0.0, 4.8), (-3.0, 3.0)]
"""

from .course import GateCourse, gate_course, plane_gate_times
from .gates import RaceLog, crossings, follow, post_contacts, race_step, rotor_tips
from .mpcc import ContouringMPC, ContouringPath
from .optimal import OptimalLap, flat_thrusts, time_optimal
from .path import GatePath, hermite9
from .pipeline import MarginResult, fly_tracked, mass_errors, required_margin, steady_pushes
from .tracks import BUILTIN, DEFAULT_POST_RADIUS, Gate, Track, builtin_track, load_track, make_track
from .transcription import SolveRun, TranscribedLap, time_optimal_transcribed

__all__ = [
    "Gate",
    "Track",
    "make_track",
    "load_track",
    "builtin_track",
    "BUILTIN",
    "DEFAULT_POST_RADIUS",
    "GateCourse",
    "gate_course",
    "plane_gate_times",
    "rotor_tips",
    "crossings",
    "post_contacts",
    "race_step",
    "follow",
    "RaceLog",
    "GatePath",
    "hermite9",
    "OptimalLap",
    "time_optimal",
    "flat_thrusts",
    "time_optimal_transcribed",
    "TranscribedLap",
    "SolveRun",
    "ContouringPath",
    "ContouringMPC",
    "steady_pushes",
    "mass_errors",
    "fly_tracked",
    "required_margin",
    "MarginResult",
]
