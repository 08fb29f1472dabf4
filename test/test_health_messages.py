"""HealthExposure, one message from two drivers: the replay's CDR rows (bag/fixed_cdr.py) are
the bytes mcap_ros2 makes of the node's message (ros/messages.fill_health) and what rclpy
reads back as that message; the health messages of a replay's OUT, read back by rosbags, end
on the summary's health block."""

import json

import numpy as np
import pytest
from mcap_ros2._dynamic import serialize_dynamic
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader

from seat_occupant_msgs.msg import HealthExposure
from seat_occupant_sim.bag.definitions import DefinitionSource
from seat_occupant_sim.bag.fixed_cdr import HEALTH_STRINGS, HeaderedLayout, health_exposure_fields
from seat_occupant_sim.cli import main as cli
from seat_occupant_sim.comfort import health
from seat_occupant_sim.ros.messages import fill_health
from test_bag_fixtures import GRAVITY, T0_NS, imu, write_foreign

NAME = 'seat_occupant_msgs/msg/HealthExposure'
STAMP_NS = 1_700_000_000_123_456_789


@pytest.mark.parametrize('axes, exposure_s, zone', [
    ({'z': (2.0, 9.0)}, 1800.0, 'within'), ({'x': (0.5, 4.0), 'y': (0.1, 1.0),
                                              'z': (0.3, 5.0)}, 30.0, ''),
    ({'x': (0.05, 0.5), 'z': (0.2, 2.0)}, 5 * 3600.0, 'below')])
def test_replay_rows_are_the_bytes_of_the_nodes_message(axes, exposure_s, zone):
    fields = health.message_fields(health.assess(axes, exposure_s))
    assert fields['zone'] == zone
    layout = HeaderedLayout('seat', health_exposure_fields(*(fields[s] for s in HEALTH_STRINGS)))
    numbers = {k: v for k, v in fields.items() if k not in HEALTH_STRINGS}
    row = layout.encode([STAMP_NS], **{k: [v] for k, v in numbers.items()})[0].tobytes()
    assert layout.message(STAMP_NS, **numbers) == row            # one at a time, struct
    msg = HealthExposure()
    msg.header.frame_id = 'seat'
    fill_health(msg, STAMP_NS, fields)
    assert deserialize_message(row, HealthExposure) == msg   # rclpy leaves padding unset,
    # so its bytes differ there; mcap_ros2 zeroes it, as the rows do
    encode = serialize_dynamic(NAME, DefinitionSource().get(NAME).text)[NAME]
    assert row == bytes(encode({'header': {'stamp': dict(zip(('sec', 'nanosec'),
                                                            divmod(STAMP_NS, 10**9))),
                                           'frame_id': 'seat'}, **fields}))


def test_replay_out_holds_the_running_exposure_ending_on_the_summary(tmp_path, capsys):
    n = 12000
    k = np.arange(n)
    z = 1.5 * np.sin(2 * np.pi * 4.0 * k * 1e-3) + GRAVITY
    log = write_foreign(tmp_path / 'ride', {'/seat/imu': [
        (T0_NS + int(i) * 10**6, imu(T0_NS + int(i) * 10**6, float(v))) for i, v in zip(k, z)]})
    out = tmp_path / 'out.mcap'
    assert cli(['replay', str(log.parent), '--json', '--no-progress', '--out', str(out)]) == 0
    summary = json.loads(capsys.readouterr().out)['comfort']['health']
    with AnyReader([out]) as reader:
        connections = [c for c in reader.connections if c.topic == '/occupant/health_exposure']
        assert [c.msgtype for c in connections] == [NAME]
        messages = [reader.deserialize(raw, c.msgtype)
                    for c, _, raw in reader.messages(connections=connections)]
    assert len(messages) >= 10                          # one a second, as comfort
    exposure = [m.exposure_s for m in messages]
    assert exposure == sorted(exposure)
    last = messages[-1]
    assert last.exposure_s == summary['exposure_s']
    assert last.a8 == pytest.approx(summary['a8_m_s2'], rel=1e-12)
    assert last.vdv == pytest.approx(summary['vdv_exposure_m_s1_75'], rel=1e-12)
    assert last.dominant_axis == summary['dominant_axis']
    assert list(last.a_w) == [summary['axes'][a]['a_w'] for a in 'xyz']
    assert list(last.k) == [1.4, 1.4, 1.0] and last.axes == 'xyz'
