"""Browser-side animation of the planar quadcopter (needs ipywidgets and anywidget).

* :func:`animate` and :class:`QuadAnimation` - a trajectory played in the
  browser with its own controls and strip chart; it keeps working in a static
  page built from an executed notebook.  A batch of N vehicles is drawn as a
  cloud of faded vehicles around a highlighted one, thinned for the page.
* :func:`animate_race` - several runs racing through a track's gates in the
  same player: gates, racers in the book's colours, gates passed, lap timer.
* :class:`Explorer` - sliders for u1, u2 and the duration that re-simulate in a
  live kernel and update the animation.

``import quad2d`` does not import this subpackage; import it explicitly::

    from quad2d.widgets import animate
"""

from .animation import QuadAnimation, animate
from .explorer import Explorer
from .racing import animate_race

__all__ = ["QuadAnimation", "animate", "animate_race", "Explorer"]
