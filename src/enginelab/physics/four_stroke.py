"""The four-stroke cycle: each cylinder works once every two crankshaft revolutions, so a cycle is
4π of crank angle and ω/(4π) cycles pass per second (Kiencke & Nielsen section 2.2.4, the factor
1/2 of eq. 2.76; Arifin et al. eq. 14, 24, 85 and 95-98 with n_R = 2)."""

import math

#: crankshaft revolutions per working cycle of a four-stroke engine (n_R)
REVOLUTIONS_PER_CYCLE = 2
#: crank angle of one four-stroke cycle: 2π n_R = 4π
CYCLE_ANGLE_RAD = 2.0 * math.pi * REVOLUTIONS_PER_CYCLE
