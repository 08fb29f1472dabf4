# Running acceleration ratios (AR) of each body to the seat, over a sliding
# window of the most recent model time. Dimensionless. Body order as in
# OccupantState (HEAD=0 ... ABDOMEN=5).

std_msgs/Header header

string definition             # how the ratios are computed, e.g. "sliding_window_abs_accel"
float64 window_s              # window length over which peak and rms are taken, s

float64[6] peak               # max|a_body| / max|a_seat| over the window (the paper's AR)
float64[6] rms                # rms(a_body) / rms(a_seat) over the window

float64 seat_peak             # max|a_seat| over the window, m/s^2
float64 seat_rms              # rms(a_seat) over the window, m/s^2

uint32 sample_count           # model substeps inside the window
