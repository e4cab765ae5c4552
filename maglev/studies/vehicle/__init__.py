"""The whole car (:mod:`maglev.models.vehicle`): its modes, its transfer functions from the rail seen by every
magnet, and its ride at the front, centre and rear of the body.

- :mod:`.modes`: the linearised modes, each named by the body, module, magnet or beam that carries most of
  its kinetic energy;
- :mod:`.linear`: the responses per unit rail displacement, every magnet meeting the same rail ``x_k / v``
  earlier or later than the body's centre, and per newton of periodic lift;
- :mod:`.ride_quality`: the ride indices by the spectral method (the magnets' inputs are one rail delayed: their
  cross-spectral matrix ``S(Omega) e^(j omega (x_k - x_l) / v)`` has rank one) and by Monte Carlo (seeded
  samples of the rail through the linearised car in the time domain), with every magnet's margins;
- :mod:`.lift`: the linearised response to the periodic lift with its pitch moment;
- :mod:`.travel`: the passage over the multi-span guideway, every magnet on the span under it.
"""

from .lift import VehicleLiftResponse, frequency_response, lift_response
from .linear import POSITIONS, VehicleLinear
from .modes import linear_modes
from .results import VehicleModes, VehicleRide
from .ride_quality import montecarlo_ride, ride, spectral_ride, speed_curve
from .travel import VehicleTravel, travel

__all__ = ["VehicleLiftResponse", "frequency_response", "lift_response", "VehicleTravel", "travel", "POSITIONS",
           "VehicleLinear", "linear_modes", "VehicleModes", "VehicleRide", "montecarlo_ride", "ride", "spectral_ride",
           "speed_curve"]
