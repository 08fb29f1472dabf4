# A car seat's foam cushion under the pelvis (input.mounting: floor). SI units; the original
# units are noted where a source gives them.
#
# Sources:
# - pelvis mass: de Leva P. (1996), "Adjustments to Zatsiorsky-Seluyanov's segment inertia
#   parameters", J. Biomechanics 29(9):1223-1230, Table 4 (male): lower trunk (pelvis)
#   11.17 % and thigh 14.16 % of a 73.0 kg body; the pelvis and half of each thigh rest on
#   the cushion: (0.1117 + 0.1416) x 73.0 kg = 18.5 kg. Muksian & Nash's six bodies are the
#   upper body above it.
# - cushion: car seats with a seated person resonate at about 4 Hz with a transmissibility
#   near 2 (Wei L. & Griffin M.J. (1998), "The prediction of seat transmissibility from
#   measures of seat impedance", J. Sound Vib. 214(1):121-137; van Niekerk J.L. et al.
#   (2003), J. Sound Vib. 260:867-888, 16 car seats). K1 and C1 are not read from a table:
#   they are chosen so that this model's floor-to-seat transmissibility, linearised, with the
#   Muksian & Nash occupant on the cushion, peaks at 4.0 Hz with a magnitude of 2.1
#   (test/test_seat_mounting.py holds the peak to 4.0 Hz +/- 10 %).
# - K3: foam stiffens as it compresses (Tufano S. & Griffin M.J. (2013), Vehicle System
#   Dynamics 51(1):122-138: the cushion's dynamic stiffness rises with load); chosen so that
#   the stiffness rises by a fifth at 20 mm from rest (3 K3 d^2 = 0.2 K1).
name: car_cushion
description: car seat foam cushion, about 4 Hz with the occupant on it (no suspension)
pelvis_mass_kg: 18.5      # de Leva 1996, see above
cushion:
  k1: 62000.0             # N/m, chosen: 4.0 Hz peak with the occupant (see above)
  k3: 10300000.0            # N/m^3, chosen: +20 % stiffness at 20 mm
  c1: 600.0               # N s/m, chosen: peak transmissibility 2.1 (see above)
  c3: 0.0                 # N s^3/m^3
suspension: null          # the cushion sits on the floor
