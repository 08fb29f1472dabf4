# Ride-comfort figures after ISO 2631-1:1997 for one location and weighting,
# accumulated since start or the last reset. Accelerations in m/s^2,
# VDV in m/s^1.75.

std_msgs/Header header

string location               # "seat", "head", "torso" (vertical weighting; the model is
                              # vertical), "floor" (the input under a seat, with
                              # input.mounting floor; "seat" is then the seat surface), "seat_x", "seat_y" (fore-aft, lateral seat, Wd),
                              # "seat_total" (point vibration total value, ISO 2631-1 8.2)
string weighting              # frequency weighting applied: "Wk", "Wb", "Wd", ...

float64 a_w                   # weighted RMS acceleration since start, m/s^2
float64 running_rms           # latest running RMS (linear integration, tau = 1 s), m/s^2
float64 mtvv                  # maximum transient vibration value (max running RMS), m/s^2
float64 vdv                   # vibration dose value (integral a_w^4 dt)^(1/4), m/s^1.75
float64 crest_factor          # peak |a_w| / a_w of the weighted signal
float64 mtvv_ratio            # mtvv / a_w (basic method insufficient above 1.5)
float64 vdv_ratio             # vdv / (a_w * duration^(1/4)) (insufficient above 1.75)
string comfort                # ISO 2631-1 Annex C reaction(s), e.g. "fairly uncomfortable"

float64 duration_s            # length of the signal these figures cover, s
float64 seat_percent          # SEAT value (ISO 10326-1), on "seat" with input.mounting floor:
                              # a_w of the seat surface / a_w of the floor x 100 %, this
                              # weighting; 0 (undefined) on the other locations, with
                              # input.mounting seat and while the floor is at rest
