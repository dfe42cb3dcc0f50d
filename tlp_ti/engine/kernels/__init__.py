"""The Taichi kernels: every case of a batch advanced together, many time steps per launch.

They see only arrays. One *row* is one case run with one model; rows are independent, so the
row loop is the only parallel loop and each row's time steps and tether nodes run serially
inside it.

Scheme (per row, time level n, staggered velocities v^{n-1/2}):

* tether interior nodes: central differences in space and time (leapfrog). The drag
  ``c |v| v`` is evaluated at the mid-step velocity ``w = (v^{n+1/2} + v^{n-1/2}) / 2``, which
  makes it implicit; ``w + b |w| w = r`` has the closed-form root ``w = 2 r / (1 + sqrt(1 + 4 b |r|))``,
  and the drag can only remove energy, whatever the step.
* top boundary: the tether's last half cell (mass ``m dz / 2``, drag ``c dz / 2``) moves with the
  platform. This is the second-order top slope
  ``y_z(L) = (Y - y_{N-1}) / dz + dz / (2 T) (m Y'' + c |Y'| Y')`` written into the platform equation.
* platform: the same leapfrog; the Morison drag on the relative velocity is linearised about the
  extrapolated mid-step velocity (one Newton step, second order, unconditionally stable).
* tether loads (rows with tether.loading): the drag acts on the velocity relative to the flow s
  (current, plus the wave velocity above the cut-off), ``q = w - s`` solves
  ``q + b |q| q = r - s`` by the same root; the wave inertia adds to r; the top half cell's drag
  and inertia enter the platform equation and the top slope; the straight model takes the flow's
  load moment about the anchor quasi-statically. Set-down rows recompute the tension from the
  offset at every step. Both are compile-time switches of the kernels: batches without them run
  the paper's model alone, bit for bit.
* splash zone (rows with platform.splash_zone): the hull's drag constants follow the elevation at
  each element (the columns' strips to the instantaneous surface, Wheeler's 1 + eta/d); a
  compile-time switch as well.

The modules name the parts, in the order they build on each other: :mod:`.settings` (compile-time
settings), :mod:`.waves`, :mod:`.windows` (host <-> field copies), :mod:`.tether`,
:mod:`.tether_loads`, :mod:`.hull` (the platform), :mod:`.cycles` (rainflow counting) and
:mod:`.step` (a row's step and the launches). The array layout (columns and their meaning) is in
:mod:`tlp_ti.engine.layout`.
"""

from ..layout import SWEEP_LANES
from .cycles import TRACK_EMPTY, count_cycles, read_cycles
from .settings import LaunchConfig
from .step import advance, initialise
from .windows import load_node_window, load_wave_window, read_samples

__all__ = [
    "SWEEP_LANES",
    "TRACK_EMPTY",
    "LaunchConfig",
    "advance",
    "count_cycles",
    "initialise",
    "load_node_window",
    "load_wave_window",
    "read_cycles",
    "read_samples",
]
