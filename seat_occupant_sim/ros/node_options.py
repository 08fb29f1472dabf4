"""The occupant node's own parameters (besides the model's ``model.*``/``integration.*``).

One table, so declaration, validation, documentation and tests all read the same
names, defaults and ranges. ``runtime`` options take effect at once; the others
are read at start-up (``startup``) or at the next ``~/reset`` (``reset``).
"""

from dataclasses import dataclass

from seat_occupant_sim import contract as c
from seat_occupant_sim.model import Option
from seat_occupant_sim.visual.marker_geometry import DEFAULT_RATE_HZ, DEFAULT_SCALE, MOTIONS

SOURCES = ('sinusoid', 'sweep', 'random', 'topic')
MAX_PUBLISH_RATE_HZ = 2000.0


@dataclass(frozen=True)
class NodeOption:
    """An Option plus when a change to it takes effect."""

    option: Option
    applies: str = 'runtime'  # 'runtime' | 'reset' | 'startup'


def _opt(name, default, description, applies='runtime', **limits) -> NodeOption:
    return NodeOption(Option(name=name, default=default, type=type(default),
                             description=description, **limits), applies)


NODE_OPTIONS: tuple[NodeOption, ...] = (
    _opt('publish_rate_hz', 200.0, 'Rate of the stepping loop and of occupant/state (unless '
         'state.rate_hz), Hz.', minimum=1.0, maximum=MAX_PUBLISH_RATE_HZ),
    _opt('state.rate_hz', 0.0, 'Publish rate of occupant/state in model time, Hz: 0 every tick; '
         'else a rate that divides publish_rate_hz (a state every publish_rate_hz / '
         'state.rate_hz ticks), which saves the node most of a tick\'s cost at high stepping '
         'rates.', minimum=0.0, maximum=2000.0),
    _opt('frame_id', 'seat', 'frame_id stamped on the outputs.', applies='startup'),
    _opt('state_qos_depth', 10, 'History depth of the reliable occupant/state publisher (with '
         'recording.enabled at least a second of states at the fastest publish_rate_hz, so a '
         'recorder held up that long loses none).',
         applies='startup', minimum=1, maximum=10000),
    _opt('stepping.max_catchup_s', 0.05,
         'Most model time one tick may advance; a longer backlog is dropped and counted, so a '
         'stalled machine never spirals into unbounded catch-up, s.',
         minimum=0.001, maximum=1.0),
    _opt('stepping.wake_rate_hz', 0.0, 'Rate at which the stepping thread wakes, Hz: 0 for '
         'every tick; else a rate that divides publish_rate_hz, each wake-up running the '
         'publish_rate_hz / stepping.wake_rate_hz ticks due since the last one back to back. '
         'The ticks, states and outputs are the same; they leave in a burst, up to a wake '
         'period late. A wake-up costs more than a tick on a machine where a sleep leaves the '
         'tick\'s code and data cold (docs/performance.md), so a node whose outputs need no '
         'lower latency takes less CPU. The burst must fit state_qos_depth.',
         minimum=0.0, maximum=2000.0),
    _opt('stepping.realtime_priority', 0, 'SCHED_FIFO priority of the stepping thread (1-98), '
         'so that no thread of normal priority (a comfort prediction, a busy process) delays a '
         'tick; 0 leaves it to the normal scheduler. Needs CAP_SYS_NICE or an rtprio limit '
         '(ulimit -r); when refused the node steps at normal priority, warns and says so in '
         '/diagnostics. Not under use_sim_time (the ticks then run on a ROS timer).',
         applies='startup', minimum=0, maximum=98),
    # Seat motion.
    _opt('excitation.source', 'sinusoid', 'Seat motion: internal sinusoid, sweep or random, '
         'or samples from input.topic.', applies='reset', choices=SOURCES),
    _opt('excitation.frequency_hz', 5.0, 'Sinusoid frequency, Hz.', minimum=0.1, maximum=100.0),
    _opt('excitation.amplitude_g', 1.0, 'Peak seat acceleration of sinusoid and sweep, in g '
         '(9.80665 m/s^2).', minimum=0.0, maximum=10.0),
    _opt('excitation.sweep.mode', 'stepped', 'stepped: the paper\'s frequency steps, each held '
         'for dwell_s; chirp: continuous logarithmic sweep over duration_s.',
         choices=('stepped', 'chirp')),
    _opt('excitation.sweep.start_hz', 1.0, 'First sweep frequency, Hz.', minimum=0.1,
         maximum=100.0),
    _opt('excitation.sweep.stop_hz', 30.0, 'Last sweep frequency, Hz.', minimum=0.1,
         maximum=100.0),
    _opt('excitation.sweep.step_hz', 1.0, 'Stepped sweep increment, Hz.', minimum=0.01,
         maximum=100.0),
    _opt('excitation.sweep.dwell_s', 10.0, 'Time at each stepped-sweep frequency, s.',
         minimum=0.1, maximum=3600.0),
    _opt('excitation.sweep.duration_s', 60.0, 'Chirp duration from start to stop, s.',
         minimum=0.1, maximum=36000.0),
    _opt('excitation.random.rms_m_s2', 1.0, 'RMS of the random ride acceleration, m/s^2.',
         minimum=0.0, maximum=50.0),
    _opt('excitation.random.band_low_hz', 0.5, 'Lower edge of the random ride band, Hz.',
         minimum=0.01, maximum=200.0),
    _opt('excitation.random.band_high_hz', 20.0, 'Upper edge of the random ride band, Hz.',
         minimum=0.02, maximum=500.0),
    _opt('excitation.random.seed', 0, 'Seed of the random ride (same seed, same ride).',
         minimum=0, maximum=2**31 - 1),
    _opt('excitation.publish_seat_input', True, 'Publish the internal seat motion on '
         'occupant/seat_input as sensor_msgs/Imu (z reads +g at rest, REP 145), a sample '
         'every publish period of model time (a tick that caught up after a stall included), '
         'so recordings hold the input and replay like any logged drive.', applies='startup'),
    # Seat motion from a topic.
    _opt('input.topic', c.INPUT_TOPIC, 'Seat motion topic when excitation.source is topic.',
         applies='startup'),
    _opt('input.type', 'imu', 'Message type on input.topic: sensor_msgs/Imu, '
         'geometry_msgs/AccelStamped or geometry_msgs/AccelWithCovarianceStamped.',
         applies='startup', choices=('imu', 'accel', 'accel_cov')),
    _opt('input.qos_depth', 100, 'History depth of the best-effort (sensor data) input '
         'subscription: room for the samples arriving between two ticks, and while the node is '
         'held up (beyond it the oldest are dropped, which DDS does not report: the seat '
         'input\'s diagnostics count them as gaps in the stamps).', applies='startup',
         minimum=1, maximum=100000),
    _opt('input.axis', c.DEFAULT_VERTICAL_AXIS, 'The seat\'s vertical in sensor axes: auto '
         '(the gravity direction the accelerometer reads in its first steady '
         f'{c.GRAVITY_STEADY_WINDOWS * c.GRAVITY_WINDOW_S:g} s, searched for as long as it '
         'takes, the samples before it left out; any mounting) or a signed axis (-z: upside '
         'down). Applies from the next sample.', choices=c.VERTICAL_AXES),
    _opt('input.forward_axis', c.DEFAULT_FORWARD_AXIS, 'Sensor axis that, levelled, is the '
         'seat\'s fore-aft (seat_x comfort); lateral completes a right-handed frame. Applies '
         'from the next sample.', choices=c.SIGNED_AXES),
    _opt('input.remove_gravity', c.DEFAULT_REMOVE_GRAVITY, 'Subtract gravity_m_s2 from the '
         'vertical: accelerometers read +g at rest (REP 145); false for gravity-free input '
         '(auto then means z). Applies from the next sample.'),
    _opt('input.gravity_m_s2', c.GRAVITY_M_S2, 'Gravity subtracted when remove_gravity, m/s^2.',
         applies='reset', minimum=0.0, maximum=20.0),
    _opt('input.seat_position_m', c.DEFAULT_SEAT_POSITION_M, 'The seat pan centre [x, y, z] in '
         'the sensor\'s frame, m: the seat moves with the rigid body, f(r) = f(0) + alpha x r '
         '+ omega x (omega x r), omega from an Imu (alpha its derivative, one sample later) or '
         'alpha from an Accel; [0, 0, 0]: the sensor is at the seat (no transform). Its length '
         f'is at most {c.MAX_SEAT_DISTANCE_M:g} m.', applies='reset',
         maximum=c.MAX_SEAT_DISTANCE_M),
    _opt('input.frame_id', '', 'Accept only samples with this frame_id; empty accepts any.'),
    _opt('input.delay_s', c.DELAY_S, 'The model runs this far behind the clock so that samples on '
         'both sides of each substep have arrived and are interpolated, s.',
         minimum=0.0, maximum=1.0),
    _opt('input.timeout_s', c.STALE_TIMEOUT_S, 'Input is stale when its newest sample is older than this, s.',
         minimum=0.001, maximum=60.0),
    _opt('input.stale_policy', c.DEFAULT_STALE_POLICY, 'Seat acceleration while the input is stale: zero (seat '
         'at rest, the occupant settles) or hold (keep the last sample).',
         choices=c.STALE_POLICIES),
    _opt('input.max_abs_accel_m_s2', c.MAX_ABS_ACCEL_M_S2, 'Samples with an axis of the raw '
         'reading beyond this |acceleration| are rejected as impossible, m/s^2.', minimum=1.0, maximum=1.0e4),
    _opt('input.max_future_s', c.MAX_FUTURE_S, 'Samples stamped further ahead of the clock are '
         'rejected, s.', minimum=0.0, maximum=60.0),
    _opt('input.max_rate_hz', c.MAX_RATE_HZ, 'Samples arriving faster than this are rejected '
         '(flood protection), Hz.', minimum=1.0, maximum=1.0e6),
    # Outputs.
    _opt('ratios.window_s', c.RATIOS_WINDOW_S, 'Sliding window of the running acceleration ratios, s.',
         minimum=0.05, maximum=600.0),
    _opt('ratios.rate_hz', c.RATIOS_RATE_HZ, 'Publish rate of occupant/acceleration_ratios, Hz.',
         minimum=0.1, maximum=100.0),
    _opt('comfort.rate_hz', c.COMFORT_RATE_HZ, 'Publish rate of occupant/ride_comfort, Hz.',
         minimum=0.1, maximum=10.0),
    _opt('comfort.weighting', c.DEFAULT_WEIGHTING, 'ISO 2631 frequency weighting of the '
         'vertical comfort figures (seat, head, torso; seat_x/seat_y use Wd).',
         applies='reset', choices=c.VERTICAL_WEIGHTINGS),
    _opt('diagnostics.rate_hz', 1.0, 'Publish rate of /diagnostics, Hz.',
         minimum=0.1, maximum=10.0),
    _opt('markers.rate_hz', DEFAULT_RATE_HZ, 'Publish rate of occupant/markers (built only while '
         'someone subscribes), Hz.', minimum=0.1, maximum=100.0),
    _opt('markers.scale', DEFAULT_SCALE, 'Body displacements are drawn this many times their size '
         '(they are millimetres).', minimum=0.0, maximum=1000.0),
    _opt('markers.motion', MOTIONS[0], 'relative: the seat stays put and the bodies move by '
         'their displacement relative to it; absolute: seat and bodies move by their own.',
         choices=MOTIONS),
    _opt('log.ratios_period_s', 5.0, 'Period of the log line with the current ratios; '
         '0 turns it off, s.', minimum=0.0, maximum=3600.0),
    # Recording.
    _opt('prediction.warm_up', False, 'Start the ~/predict_comfort worker process at start-up '
         'and load its compiled kernel, so the first request does not pay for it; the worker '
         'holds numba\'s JIT (docs/performance.md), so off by default: a node nobody '
         'asks has no worker.',
         applies='startup'),
    _opt('prediction.nice', 19, 'How much higher the prediction worker\'s nice value is than '
         'the node\'s (Linux caps it at 19): 19 lets every thread of normal priority (the '
         'node\'s ticks, other nodes) go first; 0 answers faster, and costs the ticks nothing '
         'only when stepping.realtime_priority is granted.', applies='startup', minimum=0,
         maximum=19),
    _opt('recording.enabled', False, 'Record the seat input and the outputs to MCAP, in a '
         'recorder process of its own.', applies='startup'),
    _opt('recording.path', '', 'Where to record: a path ending in "/" (or an existing '
         'directory) is a rosbag2 bag directory of split files NAME_0.mcap, NAME_1.mcap, ... '
         'and metadata.yaml, whose recorder is restarted if it dies; another path is one MCAP '
         'file; empty: the bag directory recordings/occupant_<UTC time>/.', applies='startup'),
    _opt('recording.max_file_size_mb', 0.0, 'Bag directory: start the next split file once the '
         'open one holds this many MB (10^6 bytes) on disk; 0: no limit.', applies='startup',
         minimum=0.0, maximum=1e6),
    _opt('recording.max_file_duration_s', 0.0, 'Bag directory: start the next split file before '
         'a message more than this many seconds after the open file\'s first; 0: no limit.',
         applies='startup', minimum=0.0, maximum=604800.0),
    _opt('recording.topics', list(c.OUTPUT_TYPES),
         'Output topics to record (the seat input topic is added when source is topic).',
         applies='startup'),
    _opt('recording.chunk_size', 65536, 'MCAP chunk size, bytes (small chunks: short flush '
         'stalls, little lost on a crash).', applies='startup', minimum=1024,
         maximum=64 * 1024 * 1024),
    _opt('recording.compression', 'zstd', 'MCAP chunk compression.', applies='startup',
         choices=('zstd', 'lz4', 'none')),
)
