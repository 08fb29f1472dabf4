"""The one contract of the live node and the offline tools: limits, defaults and output rules.

Both drivers (ros/ and offline/) read these names, so a replayed log is judged, rated and
written by the same rules the node applies live; ros/node_options.py takes its defaults
from here. No ROS import, and nothing heavier than the standard library (bag/ reads it too).
"""

GRAVITY_M_S2 = 9.80665                 # standard gravity: what a level accelerometer reads at rest

# Seat input: which way is up, and what is let through.
SIGNED_AXES = ('x', 'y', 'z', '-x', '-y', '-z')
VERTICAL_AXES = ('auto',) + SIGNED_AXES
DEFAULT_VERTICAL_AXIS = 'auto'         # gravity direction found from the accelerometer itself
DEFAULT_FORWARD_AXIS = 'x'             # the sensor axis whose level projection is fore-aft
DEFAULT_REMOVE_GRAVITY = True
GRAVITY_WINDOW_S = 1.0                 # auto: the windows searched for a steady gravity
GRAVITY_TOLERANCE = 0.15               # auto: |mean| within this fraction of g, else not steady
GRAVITY_STEADY_DEG = 3.0               # auto: the window's halves agree within this, else not
GRAVITY_STEADY_WINDOWS = 2             # auto: this many steady windows in a row, agreeing
GRAVITY_RUN_DEG = 6.0                  # auto: ... within this of the run's mean
GRAVITY_REORIENT_DEG = 30.0            # auto: steady windows this far off: the sensor turned
MAX_ABS_ACCEL_M_S2 = 200.0             # any axis of the raw reading (20 g): beyond any seat
MAX_FUTURE_S = 0.5
MAX_AGE_S = 1.0
MAX_RATE_HZ = 5000.0
BURST_S = 0.1
DELAY_S = 0.02
STALE_TIMEOUT_S = 0.5
STALE_POLICIES = ('zero', 'hold')
DEFAULT_STALE_POLICY = 'zero'
GAP_RESET_S = 10.0                     # offline: a longer gap restarts the model at rest
GAP_PERIODS = 3.0                      # an interval of stamps this many sample periods long
GAP_NOMINAL_INTERVALS = 16             # ... the period: the median of the first intervals
GAP_WARN_S = 10.0                      # live: WARN while the newest gap is this recent
# The integration step integration.dt = 0 (auto) stands for, in the node and offline alike
# (model/step.py): nothing of a driver (its tick, a log's rate) enters it, so both step the
# same model on the same grid.
AUTO_STEP_S = 1e-4                     # where the friction law allows it
AUTO_STEP_MARGIN = 0.9                 # else a whole fraction of AUTO_STEP_S within this of
                                       # the law's limit: any period of whole 0.1 ms (1 kHz,
                                       # 200 Hz, ...) is still whole steps
# Where the seat is: its pan centre in the sensor's frame (seat_motion/seat_position.py).
DEFAULT_SEAT_POSITION_M = (0.0, 0.0, 0.0)   # the sensor is at the seat: no transform
MAX_SEAT_DISTANCE_M = 10.0             # farther is no seat of the vehicle (a unit mistake)

# Topics: names as the node declares them (relative: they follow its namespace; a log written
# offline holds them under '/'), and their message types, for the node, its recorder and replay.
INPUT_TOPIC = 'seat/imu'               # input.topic's default
SEAT_INPUT_TOPIC = 'occupant/seat_input'   # the seat motion the model sees, republished
STATE_TOPIC = 'occupant/state'
RATIOS_TOPIC = 'occupant/acceleration_ratios'
COMFORT_TOPIC = 'occupant/ride_comfort'
HEALTH_TOPIC = 'occupant/health_exposure'
MARKERS_TOPIC = 'occupant/markers'
DIAGNOSTICS_TOPIC = '/diagnostics'
IMU_TYPE = 'sensor_msgs/msg/Imu'
INPUT_TYPES = {'imu': IMU_TYPE, 'accel': 'geometry_msgs/msg/AccelStamped',
               'accel_cov': 'geometry_msgs/msg/AccelWithCovarianceStamped'}
OUTPUT_TYPES = {
    STATE_TOPIC: 'seat_occupant_msgs/msg/OccupantState',
    RATIOS_TOPIC: 'seat_occupant_msgs/msg/AccelerationRatios',
    COMFORT_TOPIC: 'seat_occupant_msgs/msg/RideComfort',
    HEALTH_TOPIC: 'seat_occupant_msgs/msg/HealthExposure',
    DIAGNOSTICS_TOPIC: 'diagnostic_msgs/msg/DiagnosticArray',
}
MARKERS_TYPE = 'visualization_msgs/msg/MarkerArray'


def in_log(topic: str) -> str:
    """A topic's name in a log written offline (no namespace: under '/')."""
    return topic if topic.startswith('/') else '/' + topic


# Outputs.
RATIOS_DEFINITION = 'sliding_window_abs_accel'
RATIOS_WINDOW_S = 2.0
RATIOS_RATE_HZ = 10.0
COMFORT_RATE_HZ = 1.0
VERTICAL_WEIGHTINGS = ('Wk', 'Wb')
DEFAULT_WEIGHTING = 'Wk'
HORIZONTAL_WEIGHTING = 'Wd'
COMFORT_ANALYSIS_RATE_HZ = 1000.0      # comfort is rated from model substeps decimated to this
COMFORT_SITUATION = 'seat_comfort'     # comfort/axes.py: the k factors of seat_total
# Where comfort is rated: (location, what it is). 'seat' is the vertical seat motion the model
# sees; seat_x/seat_y the levelled fore-aft and lateral seat motion; bodies by BODY_NAMES.
VERTICAL_LOCATIONS = ('seat', 'head', 'torso')
# With a seat under the pelvis (input.mounting floor) 'seat' is the seat surface (the pelvis)
# and 'floor' the input, rated beside it (vertical weighting), and SEAT_KEY their SEAT value
# (ISO 10326-1: a_w of the seat surface over the floor's, %); with input.mounting seat neither.
FLOOR_LOCATION = 'floor'
SEAT_KEY = 'SEAT_percent'
SEAT_FIELD = 'seat_percent'            # RideComfort's field of it (on the 'seat' location)
HORIZONTAL_LOCATIONS = ('seat_x', 'seat_y')
ROTATION_LOCATIONS = ('seat_rx', 'seat_ry', 'seat_rz')   # roll, pitch, yaw of the seat
ROTATION_WEIGHTING = 'We'
ROTATION_SITUATION = 'seat_rotation_comfort'   # comfort/axes.py: their k in seat_total (m/rad)
TOTAL_LOCATION = 'seat_total'
COMFORT_BODY_NAMES = VERTICAL_LOCATIONS[1:]       # model bodies rated (model.BODY_NAMES)
COMFORT_FIELDS = ('a_w', 'running_rms', 'mtvv', 'vdv', 'crest_factor', 'mtvv_ratio',
                  'vdv_ratio', 'duration_s')
STATE_FIELDS = ('sim_time', 'seat_displacement', 'seat_velocity', 'seat_acceleration',
                'displacement', 'velocity', 'acceleration', 'relative_displacement')
BODY_ARRAY_FIELDS = STATE_FIELDS[4:]   # one value per body (6); the others are scalars
UNDEFINED_OUT = 0.0                    # an undefined figure (NaN) goes out in messages as this

# Comfort prediction of candidate seat motions (the node's ~/predict_comfort, `seat-occupant
# predict`): what a request may hold. Its comfort follows the output rules above: the model's
# substeps at COMFORT_ANALYSIS_RATE_HZ (comfort/substep_comfort.py), seat, head and torso.
PREDICTION_WEIGHTINGS = VERTICAL_WEIGHTINGS + ('Wf',)  # Wf: motion sickness
PREDICTION_MIN_RATE_HZ = 1.0           # the fastest: two samples per substep, 0.5 / dt
PREDICTION_MIN_DURATION_S = 0.1
PREDICTION_MAX_DURATION_S = 120.0
PREDICTION_MAX_CANDIDATES = 256
# Model time of one request's candidates together (candidates x duration): it bounds the
# compute time; 32 candidates of 10 s are the benchmark's case, twice that is allowed.
PREDICTION_MAX_CANDIDATE_S = 640.0


def published(value: float) -> float:
    """A figure as messages carry it: NaN/inf (undefined, e.g. a ratio at rest) as 0.0."""
    value = float(value)
    return value if value == value and abs(value) != float('inf') else UNDEFINED_OUT


def period_ns(rate_hz: float) -> int:
    """The output cadence: a message every this many ns of the driver's clock."""
    return round(1e9 / rate_hz)
