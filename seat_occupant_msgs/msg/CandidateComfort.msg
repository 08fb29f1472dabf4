# Predicted response of the occupant to one candidate seat motion (see srv/PredictComfort).
# Bodies in the order of OccupantState's constants (HEAD = 0 ... ABDOMEN = 5).

float64[6] peak_ratio         # peak |a_body| / peak |a_seat| over every model substep;
                              # NaN when the candidate's seat is still (peak 0)
float64[6] rms_ratio          # rms(a_body) / rms(a_seat) over every model substep; NaN likewise
float64 seat_peak             # peak |a_seat| of the candidate (interpolated at the substeps), m/s^2
float64 seat_rms              # rms(a_seat) of the candidate, m/s^2

# ISO 2631-1 figures of the candidate's window (weighting filters at rest at its first
# sample), from the model's substeps at analysis_rate_hz; location "seat", "head", "torso".
RideComfort seat
RideComfort head
RideComfort torso
