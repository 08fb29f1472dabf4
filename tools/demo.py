"""`make demo`: run occupant_node ~10 s on config/occupant.yaml and print its running ratios.

The node runs in its own process exactly as `ros2 run` would start it; this
script listens like any other ROS node, then stops the node with SIGINT.
"""

import signal
import subprocess
import sys
import time
from pathlib import Path

import rclpy
from seat_occupant_msgs.msg import AccelerationRatios, RideComfort

from seat_occupant_sim.model import BODY_NAMES

ROOT = Path(__file__).resolve().parents[1]
NODE = ROOT / 'install' / 'seat_occupant_sim' / 'lib' / 'seat_occupant_sim' / 'occupant_node'
DURATION_S = 10.0


def main() -> int:
    """Start the node, print ratios once a second, stop it; the node's exit status."""
    recording = ROOT / 'recordings' / 'demo.mcap'
    recording.parent.mkdir(exist_ok=True)
    recording.unlink(missing_ok=True)  # the recorder refuses to overwrite a file
    node_cmd = [str(NODE), '--ros-args', '--params-file', str(ROOT / 'config' / 'occupant.yaml'),
                '-p', 'recording.enabled:=true', '-p', f'recording.path:={recording}']
    process = subprocess.Popen(node_cmd)
    rclpy.init()
    listener = rclpy.create_node('demo_listener')
    latest: dict = {}
    listener.create_subscription(AccelerationRatios, 'occupant/acceleration_ratios',
                                 lambda m: latest.__setitem__('ratios', m), 10)
    listener.create_subscription(RideComfort, 'occupant/ride_comfort',
                                 lambda m: latest.__setitem__(m.location, m), 10)
    print('time  ' + ' '.join(f'{name:>9}' for name in BODY_NAMES) + '   (peak AR, running)')
    deadline = time.monotonic() + 60.0  # start-up (compiled code loads) counts apart
    try:
        while 'ratios' not in latest and time.monotonic() < deadline and process.poll() is None:
            rclpy.spin_once(listener, timeout_sec=0.05)
        start = time.monotonic()
        next_print = start
        while time.monotonic() - start < DURATION_S and process.poll() is None:
            rclpy.spin_once(listener, timeout_sec=0.05)
            if time.monotonic() >= next_print and 'ratios' in latest:
                next_print = time.monotonic() + 1.0
                peaks = ' '.join(f'{r:9.3f}' for r in latest['ratios'].peak)
                print(f'{time.monotonic() - start:4.0f}s ' + peaks, flush=True)
    finally:
        process.send_signal(signal.SIGINT)
        status = process.wait(timeout=30)
        listener.destroy_node()
        rclpy.try_shutdown()
    for location in ('seat', 'head', 'torso'):
        if location in latest:
            c = latest[location]
            print(f'{location:>5}: a_w {c.a_w:.3f} m/s^2 ({c.weighting}), VDV {c.vdv:.3f} '
                  f'm/s^1.75, crest factor {c.crest_factor:.2f}: {c.comfort}')
    if recording.exists():
        print(f'recorded to {recording} ({recording.stat().st_size / 1e6:.1f} MB)')
    print(f'occupant_node exited with status {status}')
    return status


if __name__ == '__main__':
    sys.exit(main())
