# A driver's suspension seat (truck, bus driver, tractor): a cushion on a suspended frame
# with end stops (input.mounting: floor). SI units; original units noted where given.
#
# Sources:
# - pelvis mass and cushion: as car_cushion.yaml (de Leva 1996; Wei & Griffin 1998).
# - suspension: ISO 7096:2020 (earth-moving machinery, laboratory evaluation of operator seat
#   vibration) tests suspension seats loaded by a person of 52-55 kg and 98-103 kg and limits
#   the transmissibility at the suspension's resonance (about 1.5-2 Hz for these seats) to
#   about 2; ISO 10326-1:2016 defines the SEAT value. Qiu Y. (2017), "Dynamic
#   characteristics of a suspension seat determined in laboratory study", J. Ergonomics 7(6),
#   measured a motor grader's suspension seat to ISO 7096. K1 and C1 are not read from a
#   table: they are chosen so that the linearised suspension, with this occupant, resonates
#   at 1.5 Hz with a transmissibility of 1.7 at the seat surface.
# - frame mass: the suspended parts (top frame, cushion, backrest) of such seats, about
#   15 kg (an estimate of the order of a seat's weight, not a measured value).
# - free travel and end stops: suspension seats have a stroke of 80-100 mm (ISO 7096 tests
#   the seat at mid-ride height); +/- 40 mm free travel from mid-ride; the rubber buffers'
#   stiffness and damping are estimates (stiff against the suspension: 18 x K1).
name: suspension_seat
description: driver's suspension seat (1.5 Hz suspension, +/- 40 mm free travel, end stops)
pelvis_mass_kg: 18.5      # de Leva 1996
cushion:
  k1: 62000.0             # N/m, as car_cushion
  k3: 10300000.0            # N/m^3, as car_cushion
  c1: 600.0               # N s/m, as car_cushion
  c3: 0.0                 # N s^3/m^3
suspension:
  frame_mass_kg: 15.0     # estimate, see above
  k1: 11000.0             # N/m, chosen: 1.5 Hz with the occupant (see above)
  k3: 0.0                 # N/m^3
  c1: 900.0               # N s/m, chosen: transmissibility 1.7 at resonance
  c3: 0.0                 # N s^3/m^3
  free_travel_m: 0.04     # m, half of an 80 mm stroke
  end_stop:
    k1: 200000.0          # N/m, estimate: rubber buffer
    c1: 1000.0            # N s/m, estimate, while engaged
