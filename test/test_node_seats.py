"""Two seats in one graph: an occupant_node per seat in its own namespace, each with its own
parameters and recording, told apart by node names, parameters, diagnostics and files."""

import numpy as np
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.srv import GetParameters
from rclpy.parameter import parameter_value_to_python
from rosbags.highlevel import AnyReader

from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import OccupantState

SEATS = {  # fully qualified node name: (remapping, seat frequency Hz)
    '/driver/occupant_node': (('__ns:=/driver',), 4.0),
    '/passenger/occupant_rear': (('__ns:=/passenger', '__node:=occupant_rear'), 7.0),
}


def get_parameter(probe, node: str, name: str):
    request = GetParameters.Request(names=[name])
    return parameter_value_to_python(
        probe.call(GetParameters, f'{node}/get_parameters', request).values[0])


def seat_frequency(path, topic: str) -> float:
    """Zero crossings of the recorded seat acceleration, as a frequency (Hz)."""
    with AnyReader([path]) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        seat = np.array([reader.deserialize(raw, c.msgtype).seat_acceleration
                         for c, _, raw in reader.messages(connections=connections)])
        times = [reader.deserialize(raw, c.msgtype).sim_time
                 for c, _, raw in reader.messages(connections=connections)]
    crossings = np.count_nonzero(np.diff(np.signbit(seat)))
    return crossings / (2.0 * (times[-1] - times[0]))


def recorded_topics(path) -> set[str]:
    with AnyReader([path]) as reader:
        return {c.topic for c in reader.connections if c.msgcount}


def test_two_seats_each_with_its_own_name_parameters_diagnostics_and_file(tmp_path, probe):
    paths = {fqn: tmp_path / f'{fqn.split("/")[1]}.mcap' for fqn in SEATS}
    params = {fqn: {'ros__parameters': {
        'excitation': {'frequency_hz': frequency},
        'log': {'ratios_period_s': 0.0},
        'recording': {'enabled': True, 'path': str(paths[fqn]),
                      'topics': ['occupant/state', '/diagnostics']}}}
        for fqn, (_, frequency) in SEATS.items()}
    params_file = tmp_path / 'seats.yaml'
    params_file.write_text(yaml.safe_dump(params))
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    states = {fqn: probe.listen(OccupantState, f'{fqn.rsplit("/", 1)[0]}/occupant/state')
              for fqn in SEATS}
    nodes = {fqn: NodeProcess(tmp_path, params_file, remap=remap, log_name=fqn.split('/')[1])
             for fqn, (remap, _) in SEATS.items()}
    try:
        probe.wait_for(lambda: all(len(s) > 400 for s in states.values()), 90,
                       '2 s of states from both seats')
        # each seat and its recorder under its own name, once the probe's graph has them all
        # (discovery of a recorder can trail its seat's states)
        wanted = {pair for fqn in SEATS for name, namespace in [fqn.rsplit('/', 1)[::-1]]
                  for pair in ((name, namespace), (f'{name}_recorder', namespace))}
        probe.wait_for(lambda: wanted <= set(probe.node.get_node_names_and_namespaces()), 60,
                       'both seats and their recorders in the graph')
        graph = probe.node.get_node_names_and_namespaces()
        assert len(graph) == len(set(graph)), f'duplicate node names: {graph}'
        for fqn in SEATS:
            assert get_parameter(probe, fqn, 'excitation.frequency_hz') == SEATS[fqn][1]
            assert get_parameter(probe, f'{fqn}_recorder', 'path') == str(paths[fqn])
        expected = {name for fqn in SEATS for name in (f'{fqn}: stepping',
                                                      f'{fqn}: recorder process',
                                                      f'{fqn}_recorder')}
        probe.wait_for(lambda: expected <= {s.name for a in diagnostics for s in a.status},
                       60, 'stepping and recorder statuses of both seats')
        statuses = {s.name: s for a in diagnostics for s in a.status}
        hardware = {fqn: statuses[f'{fqn}: stepping'].hardware_id for fqn in SEATS}
        assert len(set(hardware.values())) == 2 and all(fqn in hardware[fqn] for fqn in SEATS)
    finally:
        codes = {fqn: node.stop() for fqn, node in nodes.items()}
    assert codes == {fqn: 0 for fqn in SEATS}, {f: n.output()[-2000:] for f, n in nodes.items()}
    for fqn, (_, frequency) in SEATS.items():
        namespace = fqn.rsplit('/', 1)[0]
        assert recorded_topics(paths[fqn]) == {f'{namespace}/occupant/seat_input',
                                               f'{namespace}/occupant/state', '/diagnostics'}
        assert abs(seat_frequency(paths[fqn], f'{namespace}/occupant/state') - frequency) < 0.3
