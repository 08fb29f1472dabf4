# State of the seated-occupant model (Muksian & Nash 1974) at one instant.
# SI units (REP 103): m, m/s, m/s^2. One vertical axis, upward positive.
# Displacements are measured from static equilibrium, so gravity is absent
# from every field (the seat acceleration too).

# Index of each body in the float64[6] arrays below.
uint8 HEAD=0
uint8 BACK=1
uint8 TORSO=2
uint8 THORAX=3
uint8 DIAPHRAGM=4
uint8 ABDOMEN=5
uint8 NUM_BODIES=6

std_msgs/Header header        # stamp: the time this state is for; frame_id: the seat frame

float64 sim_time              # model time since start or the last reset, s

float64 seat_displacement     # seat (= pelvis) displacement, m
float64 seat_velocity         # seat velocity, m/s
float64 seat_acceleration     # seat acceleration driving the model, m/s^2

float64[6] displacement       # absolute displacement of each body, m
float64[6] velocity           # absolute velocity of each body, m/s
float64[6] acceleration       # absolute acceleration of each body, m/s^2
float64[6] relative_displacement  # body displacement minus seat displacement, m
