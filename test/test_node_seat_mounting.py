"""occupant_node with a seat under the pelvis: input.mounting and seat.preset are structural
(validated together, a refusal with the reason, applied at ~/reset), and then the node rates
the seat surface as `seat` and the input as `floor`, publishes the SEAT value on the seat's
RideComfort and counts the suspension's end-stop contacts in its diagnostics."""

import math

from diagnostic_msgs.msg import DiagnosticArray
from std_srvs.srv import Trigger

from helpers.comfort_rounds import last_whole_round
from helpers.graph import newest_values
from helpers.node_process import NodeProcess
from seat_occupant_msgs.msg import OccupantState, RideComfort
from visualization_msgs.msg import MarkerArray


def test_a_seat_applies_at_reset_and_the_node_rates_floor_and_seat_surface(tmp_path, probe):
    comfort = probe.listen(RideComfort, 'occupant/ride_comfort')
    states = probe.listen(OccupantState, 'occupant/state')
    diagnostics = probe.listen(DiagnosticArray, '/diagnostics')
    markers = probe.listen(MarkerArray, 'occupant/markers')
    # 2 Hz, 1 g at the floor: 62 mm of floor travel near the suspension's 1.5 Hz resonance,
    # so its frame runs beyond the +-40 mm free travel onto the end stops
    with NodeProcess(tmp_path, excitation__frequency_hz=2.0) as node:
        probe.wait_for(lambda: any(m.location == 'torso' for m in comfort), 60, 'comfort')
        assert {m.location for m in comfort} == {'seat', 'head', 'torso'}
        assert all(m.seat_percent == 0.0 for m in comfort)     # undefined: no floor
        refused = probe.set_parameters('occupant_node', seat__preset='car_cushion')[0]
        assert not refused.successful
        assert 'needs input.mounting floor' in refused.reason, refused.reason
        unknown = probe.set_parameters('occupant_node', input__mounting='ceiling')[0]
        assert not unknown.successful and 'one of seat, floor' in unknown.reason
        results = probe.set_parameters('occupant_node', input__mounting='floor',
                                       seat__preset='suspension_seat')
        assert all(r.successful for r in results), [r.reason for r in results]
        response = probe.call(Trigger, '/occupant_node/reset', Trigger.Request())
        assert response.success
        assert 'input.mounting' in response.message and 'seat.preset' in response.message
        count, state_count, marker_count = len(comfort), len(states), len(markers)
        probe.wait_for(lambda: any(m.location == 'floor' and m.duration_s > 5.0
                                   for m in comfort[count:]), 90, '5 s of floor comfort')
        # the round's messages come one by one (seat, head, torso, floor): floor is its last
        reports = len(diagnostics)
        probe.wait_for(lambda: len(diagnostics) > reports, 30, 'diagnostics after the seat')
        assert node.alive()
    assert 'tick failed' not in node.output(), node.output()
    assert len(states) > state_count + 100
    assert all(math.isfinite(v) for m in states[state_count:]
               for v in (m.seat_acceleration, *m.displacement, *m.velocity))
    after = comfort[count:]
    assert {m.location for m in after} == {'seat', 'head', 'torso', 'floor'}
    # one round (the newest received whole: the node may stop between its messages): the SEAT
    # value is the seat surface's a_w over the floor's, on 'seat' alone
    last = last_whole_round(after)
    assert last['seat'].seat_percent == 100.0 * last['seat'].a_w / last['floor'].a_w
    assert math.isfinite(last['seat'].seat_percent) and last['seat'].seat_percent > 0.0
    assert all(last[name].seat_percent == 0.0 for name in ('head', 'torso', 'floor'))
    model = newest_values(diagnostics, 'model')
    assert model['mounting'] == 'floor' and model['seat_preset'] == 'suspension_seat'
    assert int(model['seat_end_stop_contacts']) >= 1, model
    assert float(model['seat_max_travel_m']) > float(model['seat_free_travel_m']), model
    assert 'end-stop contacts' in model['_message'], model
    # the markers draw the seat: its floor moving against the seat surface by the travel
    drawn = [{m.ns: m for m in array.markers} for array in markers[marker_count:]]
    seat_drawn = [d for d in drawn if 'suspension' in d]
    assert len(seat_drawn) > 10 and all('cushion' in d and 'seat_frame' in d for d in seat_drawn)
    floor_z = [d['floor'].pose.position.z for d in seat_drawn]
    assert max(floor_z) - min(floor_z) > 0.1        # centimetres of travel, drawn x20
